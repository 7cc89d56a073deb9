//! The escape mechanism the paper leaves for future work (§4.1: "a mechanism ... on top of
//! the rules, that realizes when the agent has got into such states and do some random
//! actions until it gets out"), and the harness that measures it.
//!
//! [`EscapePolicy`] wraps any policy. It runs the detectors on what the agent itself knows
//! (its percept and its own decisions, no ground truth); when a stretch crosses a threshold it
//! plays a few seeded random actions, then hands control back. [`compare_escape`] plays the
//! same seeds with and without the wrapper, judging both with ground-truth detectors.

use crate::config::FlawConfig;
use crate::detect::{Flaw, FlawKind, LiveDetectors};
use crate::input::{from_percept, from_runner};
use touchline_agent::action::Action;
use touchline_agent::geometry::Side;
use touchline_agent::policy::{Decision, Explanation, Policy};
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord, EpisodeOutcome, EpisodeResult,
    EpisodeSpec, RunError,
};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::{TeamKind, TeamPolicy};
use touchline_agent::world::Percept;
use touchline_sim::rng::SimRng;

/// How the escape behaves.
#[derive(Debug, Clone, PartialEq)]
pub struct EscapeConfig {
    /// Random actions played after each detection.
    pub random_cycles: u32,
    /// Seed of the random actions.
    pub seed: u64,
    /// Thresholds of the agent-side detectors.
    pub detectors: FlawConfig,
}

impl Default for EscapeConfig {
    /// Five random actions (half a second: enough for a turn of up to 50° or a few dashes
    /// out of a contact), default thresholds, seed 1.
    fn default() -> Self {
        EscapeConfig {
            random_cycles: 5,
            seed: 1,
            detectors: FlawConfig::default(),
        }
    }
}

/// The six actions the random escape draws from (never `none`: doing nothing escapes nothing).
const ESCAPE_ACTIONS: [Action; 6] = [
    Action::Kick60,
    Action::Kick99,
    Action::Dash60,
    Action::Dash99,
    Action::Turn10,
    Action::TurnMinus10,
];

/// A policy with the escape mechanism on top.
pub struct EscapePolicy<P> {
    inner: P,
    config: EscapeConfig,
    detectors: LiveDetectors,
    rng: SimRng,
    random_left: u32,
    escapes: u32,
}

impl<P: Policy> EscapePolicy<P> {
    /// `inner` with the escape configured by `config`.
    pub fn new(inner: P, config: EscapeConfig) -> Self {
        EscapePolicy {
            inner,
            detectors: LiveDetectors::new(config.detectors.clone()),
            rng: SimRng::new(config.seed),
            config,
            random_left: 0,
            escapes: 0,
        }
    }

    /// Escapes started since the policy was made.
    pub fn escapes(&self) -> u32 {
        self.escapes
    }

    /// The wrapped policy.
    pub fn inner(&self) -> &P {
        &self.inner
    }
}

impl<P: Policy> Policy for EscapePolicy<P> {
    fn name(&self) -> String {
        format!("escape({})", self.inner.name())
    }

    fn decide(&mut self, percept: &Percept) -> Decision {
        // The inner policy always sees every percept, so its own state stays consistent.
        let planned = self.inner.decide(percept);
        let decision = if self.random_left > 0 {
            self.random_left -= 1;
            let pick = self.rng.below(ESCAPE_ACTIONS.len() as u64) as usize;
            Decision {
                action: ESCAPE_ACTIONS[pick.min(ESCAPE_ACTIONS.len() - 1)],
                explanation: Some(Explanation {
                    rule_index: None,
                    text: "escape: random action".to_string(),
                }),
            }
        } else {
            planned
        };
        let input = from_percept(percept, &decision, 0);
        self.detectors.push(&input);
        if self.random_left == 0 && !self.detectors.detected().is_empty() {
            self.random_left = self.config.random_cycles;
            self.escapes += 1;
            // The stretch is being dealt with; start afresh after the escape.
            self.detectors.finish();
        }
        decision
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.detectors.finish();
        self.random_left = 0;
    }
}

/// An observer that runs ground-truth detectors over every cycle of the controlled agent.
pub struct FlawObserver {
    detectors: LiveDetectors,
    rule_set_version: u32,
    flaws: Vec<Flaw>,
    cycles: u64,
}

impl FlawObserver {
    /// Detectors with `config`; fired rules are labelled with `rule_set_version`.
    pub fn new(config: FlawConfig, rule_set_version: u32) -> Self {
        FlawObserver {
            detectors: LiveDetectors::new(config),
            rule_set_version,
            flaws: Vec::new(),
            cycles: 0,
        }
    }

    /// Takes the flaws found so far.
    pub fn take_flaws(&mut self) -> Vec<Flaw> {
        std::mem::take(&mut self.flaws)
    }

    /// Agent cycles observed so far.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }
}

impl CycleObserver for FlawObserver {
    fn cycle(&mut self, record: &CycleRecord<'_>) {
        if let Some(input) = from_runner(record, self.rule_set_version) {
            self.cycles += 1;
            let found = self.detectors.push(&input);
            self.flaws.extend(found);
        }
    }

    fn episode_end(&mut self, _outcome: &EpisodeOutcome) {
        let found = self.detectors.finish();
        self.flaws.extend(found);
    }
}

/// The opponents a scenario plays against: none in `find-ball`, the static team in
/// `dribble-static`, the zone team in `match`.
pub fn scenario_opponents(scenario: ScenarioKind) -> Option<Box<dyn TeamPolicy>> {
    TeamKind::of_scenario(scenario).map(|k| k.policy(Side::Right))
}

/// One judged episode.
#[derive(Debug, Clone, PartialEq)]
pub struct JudgedEpisode {
    /// Its seed.
    pub seed: u64,
    /// How it ended.
    pub outcome: EpisodeOutcome,
    /// The flaws the ground-truth detectors found.
    pub flaws: Vec<Flaw>,
    /// Escapes the wrapper started (0 without it).
    pub escapes: u32,
}

/// Plays one episode of `policy` and judges it with ground-truth detectors.
pub fn judge_episode(
    spec: &EpisodeSpec,
    policy: &mut dyn Policy,
    config: &FlawConfig,
) -> Result<(EpisodeOutcome, Vec<Flaw>), RunError> {
    let mut observer = FlawObserver::new(config.clone(), 0);
    let outcome = match scenario_opponents(spec.scenario) {
        Some(mut team) => run_episode(
            spec,
            Controller::Agent(policy),
            Some(team.as_mut()),
            &mut observer,
        )?,
        None => run_episode(spec, Controller::Agent(policy), None, &mut observer)?,
    };
    Ok((outcome, observer.take_flaws()))
}

/// Totals of one variant (with or without the escape) over its episodes.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantSummary {
    /// Episodes played.
    pub episodes: u32,
    /// Episodes that ended with a goal for the agent.
    pub goals: u32,
    /// Episodes with at least one flaw.
    pub episodes_with_flaw: u32,
    /// Flaws found, by kind in [`FlawKind::ALL`] order.
    pub flaws_by_kind: [u32; 4],
    /// Cycles played.
    pub cycles: u64,
    /// Cycles inside flaw windows.
    pub flawed_cycles: u64,
    /// Escapes started.
    pub escapes: u32,
}

impl VariantSummary {
    /// Totals of `episodes`.
    pub fn of(episodes: &[JudgedEpisode]) -> Self {
        let mut s = VariantSummary {
            episodes: episodes.len() as u32,
            goals: 0,
            episodes_with_flaw: 0,
            flaws_by_kind: [0; 4],
            cycles: 0,
            flawed_cycles: 0,
            escapes: 0,
        };
        for e in episodes {
            s.goals += u32::from(e.outcome.result == EpisodeResult::Goal);
            s.episodes_with_flaw += u32::from(!e.flaws.is_empty());
            for f in &e.flaws {
                if let Some(i) = FlawKind::ALL.iter().position(|k| *k == f.kind) {
                    s.flaws_by_kind[i] += 1;
                }
                s.flawed_cycles += u64::from(f.last_cycle - f.first_cycle) + 1;
            }
            s.cycles += u64::from(e.outcome.cycles);
            s.escapes += e.escapes;
        }
        s
    }

    /// Every flaw found.
    pub fn flaws(&self) -> u32 {
        self.flaws_by_kind.iter().sum()
    }

    /// Flaws per 1,000 cycles played.
    pub fn flaws_per_1000_cycles(&self) -> f64 {
        if self.cycles == 0 {
            0.0
        } else {
            f64::from(self.flaws()) * 1000.0 / self.cycles as f64
        }
    }
}

/// Both variants over the same seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct EscapeComparison {
    /// The policy alone.
    pub without: Vec<JudgedEpisode>,
    /// The policy with the escape.
    pub with: Vec<JudgedEpisode>,
}

/// Plays `episodes` seeds from `first_seed` of `scenario`, once with the policy that
/// `make_policy` builds and once with it wrapped in [`EscapePolicy`] (its seed derived from
/// the episode's), and judges both with ground-truth detectors under `judge`.
pub fn compare_escape<P: Policy>(
    scenario: ScenarioKind,
    first_seed: u64,
    episodes: u32,
    make_policy: &mut dyn FnMut(u64) -> P,
    escape: &EscapeConfig,
    judge: &FlawConfig,
) -> Result<EscapeComparison, RunError> {
    let mut without = Vec::new();
    let mut with = Vec::new();
    for seed in (0..u64::from(episodes)).map(|i| first_seed.wrapping_add(i)) {
        let spec = EpisodeSpec::new(scenario, seed);
        let mut plain = make_policy(seed);
        let (outcome, flaws) = judge_episode(&spec, &mut plain, judge)?;
        without.push(JudgedEpisode {
            seed,
            outcome,
            flaws,
            escapes: 0,
        });
        let mut wrapped = EscapePolicy::new(
            make_policy(seed),
            EscapeConfig {
                seed: escape.seed ^ seed.wrapping_mul(0x9E37_79B9_7F4A_7C15),
                ..escape.clone()
            },
        );
        let (outcome, flaws) = judge_episode(&spec, &mut wrapped, judge)?;
        with.push(JudgedEpisode {
            seed,
            outcome,
            flaws,
            escapes: wrapped.escapes(),
        });
    }
    Ok(EscapeComparison { without, with })
}
