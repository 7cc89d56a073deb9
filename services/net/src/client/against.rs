//! A striker and its opponents as clients of one server, started in the order that makes the
//! run the embedded runner's: the striker first (it gets the left side, as embedded), then the
//! opponents (the right side), and the first episode placed once they can decide.

use super::{run_agent, AgentConfig, AgentSummary, ClientCycle, ClientError, ClientObserver, Gate};
use super::{TeamClient, TeamConfig, TeamSummary};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;
use touchline_agent::geometry::Side;
use touchline_agent::policy::Policy;
use touchline_agent::runner::EpisodeOutcome;
use touchline_agent::scenario::Placement;
use touchline_agent::team::TeamPolicy;

/// The opponents of [`run_agent_against`]: who connects and what decides for them.
pub struct Opponents<'a> {
    /// How the team connects (its `side` must be `None` or right: the striker is left).
    pub config: TeamConfig,
    /// The team's policy for the side the server gives it.
    pub make: &'a (dyn Fn(Side) -> Box<dyn TeamPolicy> + Sync),
}

/// What the two threads tell each other.
#[derive(Default)]
struct Shared {
    /// The striker has its side and number.
    striker_connected: AtomicBool,
    /// The team's "ready to decide" flag, once the team is connected.
    team_ready: OnceLock<Arc<AtomicBool>>,
    /// The team stopped (failed, or left).
    team_over: AtomicBool,
    /// The striker is done: the team leaves.
    stop: AtomicBool,
}

/// Plays `policy` as in [`run_agent`] against `opponents` connected as a team of their own:
/// the striker connects first, the team once it has, and the trainer places the first
/// episode once the team can decide (its first full state, or every player's first
/// `sense_body` when it plays from its sights). The team leaves when the striker's episodes
/// are over. Without opponents this is [`run_agent`].
pub fn run_agent_against(
    cfg: &AgentConfig,
    policy: &mut dyn Policy,
    opponents: Option<Opponents<'_>>,
    observer: &mut dyn ClientObserver,
) -> Result<(AgentSummary, Option<TeamSummary>), ClientError> {
    let Some(opponents) = opponents else {
        return run_agent(cfg, policy, observer).map(|s| (s, None));
    };
    let shared = Shared::default();
    let (agent, team) = std::thread::scope(|scope| {
        let team = scope.spawn(|| {
            let played = play_team(&opponents, &shared);
            shared.team_over.store(true, Ordering::SeqCst);
            if let Err(e) = &played {
                // Said at once: a striker already playing goes on until its episodes end.
                tracing::error!(error = %e, "the opponents stopped");
            }
            played
        });
        let mut gated = Gated {
            inner: observer,
            shared: &shared,
        };
        let agent = run_agent(cfg, policy, &mut gated);
        shared.stop.store(true, Ordering::SeqCst);
        (agent, team.join())
    });
    let team = match team {
        Ok(t) => t,
        Err(_) => {
            return Err(ClientError::Unplayable {
                what: "the opponents".to_string(),
                why: "their thread panicked".to_string(),
            })
        }
    };
    let agent = agent?;
    let team = team?;
    if agent.episodes.is_empty() && agent.cycles == 0 {
        return Err(ClientError::Unplayable {
            what: "the striker".to_string(),
            why: "the opponents left before the first episode could be placed".to_string(),
        });
    }
    Ok((agent, Some(team)))
}

fn play_team(opponents: &Opponents<'_>, shared: &Shared) -> Result<TeamSummary, ClientError> {
    // The first team to connect plays left: the striker must be in before the team.
    while !shared.striker_connected.load(Ordering::SeqCst) {
        if shared.stop.load(Ordering::SeqCst) {
            return Err(ClientError::Unplayable {
                what: "the opponents".to_string(),
                why: "the striker never connected".to_string(),
            });
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let team = TeamClient::connect(&opponents.config)?;
    let _ = shared.team_ready.set(team.ready_flag());
    team.play((opponents.make)(team.side()), &shared.stop)
}

/// Passes everything on and holds the first placement until the team can decide.
struct Gated<'a, 'b> {
    inner: &'a mut dyn ClientObserver,
    shared: &'b Shared,
}

impl ClientObserver for Gated<'_, '_> {
    fn connected(&mut self, side: Side, unum: u8) {
        self.shared.striker_connected.store(true, Ordering::SeqCst);
        self.inner.connected(side, unum);
    }
    fn gate(&mut self) -> Gate {
        let ready = self
            .shared
            .team_ready
            .get()
            .is_some_and(|f| f.load(Ordering::SeqCst));
        let ours = if ready {
            Gate::Open
        } else if self.shared.team_over.load(Ordering::SeqCst) {
            Gate::Abandon
        } else {
            Gate::Closed
        };
        ours.and(self.inner.gate())
    }
    fn episode_start(&mut self, episode: u32, placement: &Placement) {
        self.inner.episode_start(episode, placement);
    }
    fn cycle(&mut self, cycle: &ClientCycle<'_>) {
        self.inner.cycle(cycle);
    }
    fn episode_end(&mut self, episode: u32, outcome: &EpisodeOutcome) {
        self.inner.episode_end(episode, outcome);
    }
}
