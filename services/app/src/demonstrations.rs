//! Synthetic demonstration sessions: the agent crate's scripted demonstrator (kind
//! `synthetic`) played on the embedded simulator and recorded until an instance target, the
//! stand-in for human play in the first-run demo, the paper's experiments and benchmarks.

use crate::error::AppError;
use crate::record::{begin, play_session, SessionPlan};
use std::sync::atomic::AtomicBool;
use tokio::runtime::Handle;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::runner::PerceptionPath;
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::FlawConfig;
use touchline_store::schema::SessionKind;
use touchline_store::{RecorderConfig, SessionId, SessionMeta, Store};

/// What the synthetic demonstrations are.
#[derive(Debug, Clone, PartialEq)]
pub struct DemonstrationPlan {
    /// Stop once this many instances (cycles with an action) are recorded.
    pub target_instances: u64,
    /// Scenarios, one session each in turn.
    pub scenarios: Vec<ScenarioKind>,
    /// Trials per trial-scenario session (matches are one episode).
    pub trials_per_session: u32,
    /// Seed of the first session.
    pub first_seed: u64,
}

impl Default for DemonstrationPlan {
    fn default() -> Self {
        DemonstrationPlan {
            target_instances: 25_000,
            scenarios: vec![
                ScenarioKind::Match,
                ScenarioKind::DribbleStatic,
                ScenarioKind::FindBall,
            ],
            trials_per_session: 5,
            first_seed: 1001,
        }
    }
}

/// What recording the demonstrations produced.
#[derive(Debug, Clone, PartialEq)]
pub struct DemonstrationSummary {
    /// The sessions.
    pub sessions: Vec<SessionId>,
    /// Cycles recorded.
    pub cycles: u64,
}

/// Records synthetic demonstration sessions until the plan's instance target (blocking).
pub fn record_demonstrations(
    store: &Store,
    handle: &Handle,
    plan: &DemonstrationPlan,
) -> Result<DemonstrationSummary, AppError> {
    record_demonstrations_with_progress(store, handle, plan, &|_| {})
}

/// [`record_demonstrations`], calling `progress(cycles)` after each session with the cycles
/// recorded so far (the target is `plan.target_instances`).
pub fn record_demonstrations_with_progress(
    store: &Store,
    handle: &Handle,
    plan: &DemonstrationPlan,
    progress: &(dyn Fn(u64) + Send + Sync),
) -> Result<DemonstrationSummary, AppError> {
    let stop = AtomicBool::new(false);
    let mut sessions = Vec::new();
    let mut cycles = 0u64;
    let mut k = 0u64;
    while cycles < plan.target_instances {
        let scenario = plan.scenarios[(k as usize) % plan.scenarios.len().max(1)];
        let seed = plan.first_seed + k;
        k += 1;
        let mut demo = Demonstrator::new(DemonstratorConfig {
            seed,
            ..DemonstratorConfig::default()
        });
        let mut meta = SessionMeta::new(SessionKind::Synthetic, scenario.name(), seed);
        meta.policy = Some("demonstrator".into());
        meta.tags = vec!["demo".into()];
        let config = RecorderConfig {
            fsync_on_flush: false,
            ..RecorderConfig::default()
        };
        let recorder = handle.block_on(begin(store, meta, config))?;
        let session_plan = SessionPlan {
            scenario,
            first_seed: seed,
            episodes: if scenario.is_trial() {
                plan.trials_per_session
            } else {
                1
            },
            perception: PerceptionPath::Text,
        };
        let played = play_session(
            handle,
            Some(recorder),
            None,
            &session_plan,
            &mut demo,
            None,
            &stop,
            &FlawConfig::default(),
        )?;
        cycles += played.cycles;
        if let Some(s) = played.session {
            sessions.push(s.id);
        }
        progress(cycles);
    }
    Ok(DemonstrationSummary { sessions, cycles })
}
