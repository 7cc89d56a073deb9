//! Playing and recording a session on any rcssserver-protocol server over UDP (a real
//! rcssserver or `touchline sim serve`): the agent's decided cycles become the store's
//! records through the same conversions as an embedded session's, and the flaw detectors
//! judge what was recorded.

use crate::convert::{outcome_of, store_side};
use crate::error::AppError;
use crate::record::{empty_record, fill_decision};
use crate::rescan::StoredCycleDetector;
use touchline_agent::geometry::Side as AgentSide;
use touchline_agent::policy::Policy;
use touchline_agent::runner::EpisodeOutcome;
use touchline_flaws::FlawConfig;
use touchline_net::{
    run_agent_against, AgentConfig, AgentSummary, ClientCycle, ClientObserver, Gate, Opponents,
    TeamSummary,
};
use touchline_store::blocking::{Recorder, Store};
use touchline_store::schema::{ControlledPlayer, Outcome, PlayEvent, PlayEventKind};
use touchline_store::{EpisodeSummary, SessionMeta, SessionRow, StoreError};

/// Runs the default flaw detectors over a recorded session's stored cycles (with no ground
/// truth over UDP they judge by the percept and the commands) and stores what they find;
/// the number of flaws stored.
pub fn judge_recorded(store: &Store, row: &SessionRow) -> Result<u64, AppError> {
    let mut detector = StoredCycleDetector::new(FlawConfig::default())
        .map_err(|e| AppError::Internal(format!("the default flaw thresholds: {e}")))?;
    let report = store.block_on(store.inner().rescan_session(row.id, &mut detector))?;
    Ok(report.inserted)
}

/// Plays `cfg` with `policy`, recording into `store` when given (the session is finished
/// `aborted` when the agent fails).
pub fn play_and_record(
    cfg: &AgentConfig,
    policy: &mut dyn Policy,
    store: Option<&Store>,
    meta: SessionMeta,
) -> Result<(AgentSummary, Option<SessionRow>), AppError> {
    play_and_record_with(
        cfg,
        policy,
        None,
        store,
        meta,
        &mut touchline_net::NoClientObserver,
    )
    .map(|(summary, _, row)| (summary, row))
}

/// [`play_and_record`] against `opponents` connected as a team of their own
/// (`touchline_net::run_agent_against`), telling `also` everything the agent does.
pub fn play_and_record_with(
    cfg: &AgentConfig,
    policy: &mut dyn Policy,
    opponents: Option<Opponents<'_>>,
    store: Option<&Store>,
    meta: SessionMeta,
    also: &mut dyn ClientObserver,
) -> Result<(AgentSummary, Option<TeamSummary>, Option<SessionRow>), AppError> {
    let mut observer = StoreObserver {
        store,
        meta,
        recorder: None,
        failed: None,
        trainer: cfg.episodes.is_some(),
    };
    let result = run_agent_against(
        cfg,
        policy,
        opponents,
        &mut Both {
            first: &mut observer,
            second: also,
        },
    );
    let outcome = match &result {
        Ok(_) => None,
        Err(_) => Some(Outcome::Aborted),
    };
    let recorded = match observer.recorder.take() {
        Some(rec) => Some(rec.finish(outcome)?),
        None => None,
    };
    if let Some(e) = observer.failed.take() {
        return Err(e);
    }
    let (summary, team) = result.map_err(|e| AppError::Unavailable(format!("the agent: {e}")))?;
    Ok((summary, team, recorded))
}

/// Tells two observers everything, the first first.
struct Both<'a, 'b> {
    first: &'a mut dyn ClientObserver,
    second: &'b mut dyn ClientObserver,
}

impl ClientObserver for Both<'_, '_> {
    fn connected(&mut self, side: AgentSide, unum: u8) {
        self.first.connected(side, unum);
        self.second.connected(side, unum);
    }
    fn gate(&mut self) -> Gate {
        self.first.gate().and(self.second.gate())
    }
    fn episode_start(&mut self, episode: u32, placement: &touchline_agent::scenario::Placement) {
        self.first.episode_start(episode, placement);
        self.second.episode_start(episode, placement);
    }
    fn cycle(&mut self, cycle: &ClientCycle<'_>) {
        self.first.cycle(cycle);
        self.second.cycle(cycle);
    }
    fn episode_end(&mut self, episode: u32, outcome: &EpisodeOutcome) {
        self.first.episode_end(episode, outcome);
        self.second.episode_end(episode, outcome);
    }
}

/// Records every decided cycle; the session begins once the server has assigned the player.
struct StoreObserver<'a> {
    store: Option<&'a Store>,
    meta: SessionMeta,
    recorder: Option<Recorder>,
    failed: Option<AppError>,
    trainer: bool,
}

impl StoreObserver<'_> {
    fn fail(&mut self, what: &str, e: StoreError) {
        if self.failed.is_none() {
            tracing::error!(error = %e, "recording stopped: {what}");
            self.failed = Some(AppError::Store(e));
        }
    }
}

impl ClientObserver for StoreObserver<'_> {
    fn connected(&mut self, side: AgentSide, unum: u8) {
        let Some(store) = self.store else { return };
        self.meta.controlled = ControlledPlayer {
            side: store_side(side),
            unum,
        };
        match store.begin_session(self.meta.clone()) {
            Ok(r) => self.recorder = Some(r),
            Err(e) => self.fail("beginning the session", e),
        }
    }

    fn cycle(&mut self, c: &ClientCycle<'_>) {
        let Some(rec) = self.recorder.as_mut() else {
            return;
        };
        let cycle = c.index;
        let mut record = empty_record();
        record.cycle = cycle;
        fill_decision(
            &mut record,
            cycle,
            c.messages.iter(),
            &c.percept.attributes.values(),
            c.decision,
            c.command,
            self.meta.rule_set_version,
        );
        record.events = c
            .referee
            .iter()
            .map(|text| PlayEvent {
                cycle,
                kind: PlayEventKind::Referee,
                text: text.clone(),
            })
            .collect();
        if let Err(e) = rec.record_cycle(&record) {
            self.recorder = None;
            self.fail(&format!("recording cycle {cycle}"), e);
        }
    }

    fn episode_end(&mut self, _episode: u32, outcome: &EpisodeOutcome) {
        if !self.trainer {
            return;
        }
        let Some(rec) = self.recorder.as_mut() else {
            return;
        };
        // The same conversion as every embedded session's (a match at full time is a win, a
        // draw or a loss by its score).
        if let Err(e) = rec.end_episode(EpisodeSummary {
            outcome: outcome_of(outcome),
            goals_for: outcome.goals_for,
            goals_against: outcome.goals_against,
        }) {
            self.recorder = None;
            self.fail("ending an episode", e);
        }
    }
}
