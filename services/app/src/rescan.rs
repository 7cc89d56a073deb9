//! The flaw detectors over stored cycles, for rescans: each recorded `CycleRecord` becomes the
//! detectors' [`CycleInput`] (ground truth when the session has it, the percept's Table 2
//! attributes otherwise), so a stored session is judged as it was while it played.

use crate::convert::{agent_action, sim_vec};
use crate::flawstore::new_flaw;
use touchline_flaws::{ConfigError, CycleInput, FlawConfig, LiveDetectors, RuleRef, Truth};
use touchline_store::flaws::{NewFlaw, SessionDetector};
use touchline_store::schema::{CycleRecord, SessionMetadata, Side};

/// The detectors over stored cycles: turns each `CycleRecord` into a [`CycleInput`].
pub struct StoredCycleDetector {
    detectors: LiveDetectors,
    hash: String,
    controlled: (Side, u8),
}

impl StoredCycleDetector {
    /// Detectors with `config` (validated).
    pub fn new(config: FlawConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(StoredCycleDetector {
            hash: config.content_hash(),
            detectors: LiveDetectors::new(config),
            controlled: (Side::Left, 1),
        })
    }
}

/// The detector input of one stored cycle of the player `controlled`.
pub fn stored_input(record: &CycleRecord, controlled: (Side, u8)) -> CycleInput<'_> {
    let truth = record.world.as_ref().and_then(|w| {
        let me = w
            .players
            .iter()
            .find(|p| p.side == controlled.0 && p.unum == controlled.1)?;
        Some(Truth::from_positions(
            sim_vec(me.pos_m),
            sim_vec(w.ball.pos_m),
            w.players
                .iter()
                .filter(|p| !(p.side == controlled.0 && p.unum == controlled.1))
                .map(|p| sim_vec(p.pos_m)),
        ))
    });
    CycleInput {
        cycle: record.cycle,
        play_on: record
            .world
            .as_ref()
            .is_none_or(|w| w.play_mode == "play_on"),
        action: agent_action(record.action.label),
        rule: record.rule.as_ref().map(|r| RuleRef {
            rule_set_version: r.rule_set_version.0,
            rule_index: r.rule_index,
        }),
        truth,
        percept: &record.percept.attributes,
    }
}

impl SessionDetector for StoredCycleDetector {
    fn begin(&mut self, metadata: &SessionMetadata) {
        self.controlled = (metadata.controlled.side, metadata.controlled.unum);
        self.detectors.finish();
    }

    fn cycle(&mut self, record: &CycleRecord) -> Vec<NewFlaw> {
        let input = stored_input(record, self.controlled);
        self.detectors.push(&input).iter().map(new_flaw).collect()
    }

    fn end_segment(&mut self) -> Vec<NewFlaw> {
        self.detectors.finish().iter().map(new_flaw).collect()
    }

    fn config_hash(&self) -> Option<String> {
        Some(self.hash.clone())
    }
}
