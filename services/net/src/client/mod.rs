//! The player client: connects to an rcssserver-protocol server, follows its dedicated port,
//! and plays a `touchline-agent` policy from the `see` / `sense_body` it receives, in
//! real-time mode (decide when the cycle's see arrived, or shortly after `sense_body`) and in
//! synch mode (decide on `(think)`, answer `(done)`), detected from the messages themselves.
//!
//! With an [`EpisodePlan`] it also connects a trainer that places ball and players at the
//! start of each episode (the agent crate's scenario placement).
//!
//! Bad input from the server is logged once per kind with its text and skipped; silence for
//! [`AgentConfig::silence_timeout`] ends the agent with [`ClientError::Silent`].

mod against;
mod link;
mod team;
mod trainer;

pub use against::{run_agent_against, Opponents};
pub use team::{
    run_team, truth_of, TeamClient, TeamConfig, TeamPerception, TeamPlayer, TeamSummary,
};

use crate::datagram::{show, text_of};
use link::Link;
use std::collections::HashSet;
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use touchline_agent::action::{to_command, Command};
use touchline_agent::geometry::Side;
use touchline_agent::policy::{Decision, Policy};
use touchline_agent::runner::{EpisodeOutcome, EpisodeResult};
use touchline_agent::scenario::{place, OwnTeam, Placement, ScenarioKind};
use touchline_agent::sense::{BodySense, Sight};
use touchline_agent::wire::{body_from_sense_body, sight_from_see, to_player_command};
use touchline_agent::world::{Percept, WorldConfig, WorldModel};
use touchline_protocol as proto;
use trainer::TrainerLink;

/// Why the agent stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// A socket operation failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The server said nothing for too long.
    #[error("no message from {what} for {secs:.1} s: is the server running?")]
    Silent {
        /// Which server port.
        what: String,
        /// The silence timeout.
        secs: f64,
    },
    /// What the server does (or does not send) leaves the client unable to play as asked: a
    /// side or number other than asked, no full state for a team.
    #[error("{what}: {why}")]
    Unplayable {
        /// What was asked.
        what: String,
        /// Why it cannot be.
        why: String,
    },
    /// The server refused a request.
    #[error("{what} refused: the server answered `{reply}`")]
    Refused {
        /// The request.
        what: String,
        /// The server's reply.
        reply: String,
    },
}

/// Episodes placed by a trainer.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodePlan {
    /// The server's trainer port (6001 on a real server).
    pub trainer: SocketAddr,
    /// Whose placement (`find-ball`, `dribble-static`, `match`).
    pub scenario: ScenarioKind,
    /// Seed of the first episode's placement; episode `k` uses `first_seed + k`.
    pub first_seed: u64,
    /// Cycles per episode; `None` takes the scenario's budget.
    pub episode_cycles: Option<u32>,
    /// Episodes to play: the agent leaves after the last one ends. `None`: until
    /// `max_cycles` or the server stops.
    pub episodes: Option<u32>,
}

/// How the agent connects and plays.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentConfig {
    /// The server's player port.
    pub server: SocketAddr,
    /// Team name (1-15 of `[-+_a-zA-Z0-9]`).
    pub team: proto::TeamName,
    /// Protocol version sent at init (15 or 19).
    pub version: proto::ProtocolVersion,
    /// Connect as the goalie.
    pub goalie: bool,
    /// Stop after this many decisions (one per cycle); `None` plays until the server stops.
    pub max_cycles: Option<u32>,
    /// With no message for this long the server is taken for dead (5 s).
    pub silence_timeout: Duration,
    /// Real-time mode: how long after `sense_body` to wait for the same cycle's `see` before
    /// deciding without it.
    pub see_wait: Duration,
    /// Trainer-placed episodes, if any.
    pub episodes: Option<EpisodePlan>,
}

impl AgentConfig {
    /// A config with the defaults: protocol 19, no goalie, no cycle limit, 5 s silence
    /// timeout, 20 ms see wait, no trainer.
    pub fn new(server: SocketAddr, team: proto::TeamName) -> Self {
        Self {
            server,
            team,
            version: proto::ProtocolVersion::V19,
            goalie: false,
            max_cycles: None,
            silence_timeout: Duration::from_secs(5),
            see_wait: Duration::from_millis(20),
            episodes: None,
        }
    }
}

/// One decided cycle, for recorders.
#[derive(Debug, Clone, Copy)]
pub struct ClientCycle<'a> {
    /// Decisions made so far, this one included (1-based; the session's cycle numbering).
    pub index: u32,
    /// Server time of the `sense_body` decided on.
    pub time: u32,
    /// Episode number (0-based; 0 without trainer).
    pub episode: u32,
    /// The raw messages received since the previous decision, as received (without NUL).
    pub messages: &'a [String],
    /// Referee messages heard since the previous decision (`play_on`, `goal_l_1`, ...).
    pub referee: &'a [String],
    /// The percept the policy decided on.
    pub percept: &'a Percept,
    /// The decision.
    pub decision: &'a Decision,
    /// The command sent, if any.
    pub command: Option<&'a Command>,
}

/// Whether the trainer may place the next episode now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gate {
    /// Place it at this decision.
    Open,
    /// Not yet: answer the cycle and ask again at the next one (the opponents are still
    /// connecting, say).
    Closed,
    /// Never: the agent leaves (what it waited for failed).
    Abandon,
}

impl Gate {
    /// Both gates at once: open when both are, abandoned when either is.
    pub fn and(self, other: Gate) -> Gate {
        match (self, other) {
            (Gate::Abandon, _) | (_, Gate::Abandon) => Gate::Abandon,
            (Gate::Open, Gate::Open) => Gate::Open,
            _ => Gate::Closed,
        }
    }
}

/// Receives what the agent does.
pub trait ClientObserver {
    /// The server accepted the player.
    fn connected(&mut self, _side: Side, _unum: u8) {}
    /// Asked at each decision before an episode is placed.
    fn gate(&mut self) -> Gate {
        Gate::Open
    }
    /// An episode was placed by the trainer.
    fn episode_start(&mut self, _episode: u32, _placement: &Placement) {}
    /// One decided cycle.
    fn cycle(&mut self, _cycle: &ClientCycle<'_>) {}
    /// An episode ended: how, after how many decided cycles, and the goals each side scored
    /// in it (counted from the referee's `goal_l_N` / `goal_r_N`; a match that reached its
    /// budget ends `full-time`).
    fn episode_end(&mut self, _episode: u32, _outcome: &EpisodeOutcome) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoClientObserver;

impl ClientObserver for NoClientObserver {}

/// What a finished agent did.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSummary {
    /// The side the server gave.
    pub side: Side,
    /// The number the server gave.
    pub unum: u8,
    /// Decisions made.
    pub cycles: u32,
    /// Commands sent (decisions with an action).
    pub commands: u32,
    /// Whether the server ran in synch mode (a `(think)` arrived).
    pub synch: bool,
    /// Sees received.
    pub sees: u32,
    /// Server messages that could not be parsed, or were not understood, and were skipped.
    pub skipped: u32,
    /// `(error ...)` / `(warning ...)` replies received.
    pub server_errors: u32,
    /// Ended episodes and how.
    pub episodes: Vec<EpisodeResult>,
    /// The latest server time.
    pub last_time: u32,
    /// The latest own-pose estimate (server frame: x, y, body direction), once localised.
    pub pose: Option<(f64, f64, f64)>,
}

/// Logs each kind of bad input once with its text, then only counts.
#[derive(Default)]
struct OnceLog {
    seen: HashSet<String>,
}

impl OnceLog {
    fn warn(&mut self, kind: &str, text: &str, why: &str) {
        if self.seen.insert(kind.to_string()) {
            tracing::warn!(
                kind,
                text,
                why,
                "skipped a server message (logged once per kind)"
            );
        } else {
            tracing::debug!(kind, text, why, "skipped a server message");
        }
    }
}

/// The head word of a datagram's text, for grouping bad input.
fn head_word(text: &str) -> String {
    text.trim_start_matches('(')
        .split(|c: char| c.is_whitespace() || c == '(' || c == ')')
        .next()
        .filter(|w| !w.is_empty())
        .unwrap_or("malformed")
        .to_string()
}

/// The state of the cycle being decided.
struct Pending {
    body: BodySense,
    time: u32,
    deadline: Instant,
}

struct Agent<'a> {
    cfg: &'a AgentConfig,
    link: Link,
    trainer: Option<TrainerLink>,
    policy: &'a mut dyn Policy,
    observer: &'a mut dyn ClientObserver,
    model: WorldModel,
    side: Side,
    unum: proto::Unum,
    summary: AgentSummary,
    bad: OnceLog,
    pending: Option<Pending>,
    sight: Option<Sight>,
    messages: Vec<String>,
    referee: Vec<String>,
    /// Whether the current cycle's decision was already sent (synch mode: only `(done)` left).
    decided: bool,
    episode: u32,
    episode_cycles: u32,
    /// Goals for and against in the current episode.
    episode_goals: (u32, u32),
    /// The trainer must place the next episode at the next decision.
    place_next: bool,
    /// Half time was called in a match: the trainer starts the second half.
    start_half: bool,
    finished: bool,
}

/// Connects to `cfg.server`, plays `policy` until `cfg.max_cycles` decisions (or forever),
/// and says `(bye)`.
pub fn run_agent(
    cfg: &AgentConfig,
    policy: &mut dyn Policy,
    observer: &mut dyn ClientObserver,
) -> Result<AgentSummary, ClientError> {
    let mut link = Link::open(cfg.server)?;
    let init = proto::PlayerCommand::Init(proto::PlayerInit {
        team: cfg.team,
        version: Some(cfg.version),
        goalie: cfg.goalie,
    });
    let (side, unum) = handshake(
        &mut link,
        &init.to_string(),
        cfg.server,
        cfg.silence_timeout,
    )?;
    tracing::info!(server = %cfg.server, dedicated = %link.target(), side = ?side, unum = unum.get(), "player connected");
    observer.connected(side, unum.get());
    let trainer = match &cfg.episodes {
        Some(plan) => Some(TrainerLink::connect(
            plan.trainer,
            cfg.version,
            cfg.silence_timeout,
        )?),
        None => None,
    };
    policy.reset();
    let mut agent = Agent {
        cfg,
        link,
        place_next: trainer.is_some(),
        start_half: false,
        trainer,
        policy,
        observer,
        model: WorldModel::new(WorldConfig::new(side, cfg.team.as_str())),
        side,
        unum,
        summary: AgentSummary {
            side,
            unum: unum.get(),
            cycles: 0,
            commands: 0,
            synch: false,
            sees: 0,
            skipped: 0,
            server_errors: 0,
            episodes: Vec::new(),
            last_time: 0,
            pose: None,
        },
        bad: OnceLog::default(),
        pending: None,
        sight: None,
        messages: Vec::new(),
        referee: Vec::new(),
        decided: false,
        episode: 0,
        episode_cycles: 0,
        episode_goals: (0, 0),
        finished: false,
    };
    let result = agent.play();
    let _ = agent.link.send(&proto::PlayerCommand::Bye.to_string());
    if let Some(t) = &agent.trainer {
        t.bye();
    }
    result?;
    if agent.trainer.is_some() && agent.episode_cycles > 0 {
        // Cut short (the server stopped, or the cycle limit): a timeout, whatever the scenario.
        let outcome = agent.outcome(EpisodeResult::Timeout);
        agent.summary.episodes.push(EpisodeResult::Timeout);
        agent.observer.episode_end(agent.episode, &outcome);
    }
    agent.summary.pose = agent.model.localised().then(|| {
        let p = agent.model.pos_server();
        (p.x, p.y, agent.model.body_server_deg())
    });
    Ok(agent.summary)
}

/// Sends the init (again every second while unanswered) until the server assigns a player.
fn handshake(
    link: &mut Link,
    init: &str,
    server: SocketAddr,
    silence_timeout: Duration,
) -> Result<(Side, proto::Unum), ClientError> {
    const RESEND: Duration = Duration::from_secs(1);
    let start = Instant::now();
    loop {
        link.send(init)?;
        let resend_at = Instant::now() + RESEND;
        while Instant::now() < resend_at {
            if start.elapsed() >= silence_timeout {
                return Err(ClientError::Silent {
                    what: format!("the server at {server} (no answer to `{init}`)"),
                    secs: silence_timeout.as_secs_f64(),
                });
            }
            let left = resend_at
                .saturating_duration_since(Instant::now())
                .min(silence_timeout.saturating_sub(start.elapsed()));
            let Some(bytes) = link.recv(left)? else {
                continue;
            };
            match proto::ServerMessage::parse(text_of(&bytes)) {
                Ok(proto::ServerMessage::Init { side, unum, .. }) => {
                    return Ok((crate::datagram::sim_side(side), unum));
                }
                Ok(proto::ServerMessage::Error(e)) => {
                    return Err(ClientError::Refused {
                        what: format!("`{init}`"),
                        reply: format!("(error {e})"),
                    })
                }
                _ => tracing::debug!(text = %show(&bytes), "before init reply: skipped"),
            }
        }
    }
}

impl Agent<'_> {
    fn play(&mut self) -> Result<(), ClientError> {
        let mut last_message = Instant::now();
        while !self.finished {
            let now = Instant::now();
            let silence_left = self
                .cfg
                .silence_timeout
                .saturating_sub(now.duration_since(last_message));
            if silence_left.is_zero() {
                return Err(ClientError::Silent {
                    what: format!("the server at {}", self.link.target()),
                    secs: self.cfg.silence_timeout.as_secs_f64(),
                });
            }
            let wait = match &self.pending {
                Some(p) if !self.decided && !self.summary.synch => {
                    p.deadline.saturating_duration_since(now).min(silence_left)
                }
                _ => silence_left,
            };
            match self.link.recv(wait)? {
                Some(bytes) => {
                    last_message = Instant::now();
                    self.on_datagram(&bytes)?;
                }
                None => {
                    let due = self.pending.as_ref().is_some_and(|p| {
                        !self.decided && !self.summary.synch && Instant::now() >= p.deadline
                    });
                    if due {
                        self.decide()?;
                    }
                }
            }
        }
        Ok(())
    }

    fn on_datagram(&mut self, bytes: &[u8]) -> Result<(), ClientError> {
        let text = show(bytes);
        let msg = match proto::ServerMessage::parse(text_of(bytes)) {
            Ok(m) => m,
            Err(e) => {
                self.summary.skipped += 1;
                self.bad.warn(&head_word(&text), &text, &e.to_string());
                return Ok(());
            }
        };
        match msg {
            proto::ServerMessage::SenseBody(sb) => {
                if self.pending.is_some() && !self.decided {
                    // Real time: the previous cycle was never decided (no see, and the
                    // deadline fell between two reads): decide it now, late but once.
                    self.decide()?;
                }
                self.messages.push(text);
                self.summary.last_time = sb.cycle;
                self.pending = Some(Pending {
                    body: body_from_sense_body(&sb),
                    time: sb.cycle,
                    deadline: Instant::now() + self.cfg.see_wait,
                });
                self.decided = false;
            }
            proto::ServerMessage::See(see) => {
                self.summary.sees += 1;
                self.messages.push(text);
                let same_cycle = self
                    .pending
                    .as_ref()
                    .is_some_and(|p| p.time == see.cycle && !self.decided);
                self.sight = Some(sight_from_see(&see));
                if same_cycle && !self.summary.synch {
                    self.decide()?;
                }
            }
            proto::ServerMessage::Think => {
                self.summary.synch = true;
                if self.pending.is_some() && !self.decided {
                    self.decide()?;
                }
                self.link.send(&proto::PlayerCommand::Done.to_string())?;
            }
            proto::ServerMessage::Hear(h) => {
                self.messages.push(text);
                if let (proto::Speaker::Referee, proto::Heard::Referee(r)) = (&h.sender, &h.message)
                {
                    self.referee.push(r.to_string());
                    self.on_referee(*r);
                }
            }
            proto::ServerMessage::Error(e) => {
                self.summary.server_errors += 1;
                self.bad.warn(
                    &format!("error {e}"),
                    &text,
                    "the server rejected a command",
                );
            }
            proto::ServerMessage::Warning(w) => {
                self.summary.server_errors += 1;
                self.bad
                    .warn(&format!("warning {w}"), &text, "the server warned");
            }
            // Parameters, the init reply repeated, (ok synch_see), player type changes,
            // score: nothing the world model uses (type 0 constants are built in).
            _ => {}
        }
        Ok(())
    }

    /// Ends the trainer's episode on the trial-ending referee messages (as the runner does).
    fn on_referee(&mut self, r: proto::RefereeMessage) {
        let Some(plan) = &self.cfg.episodes else {
            return;
        };
        if self.place_next {
            return;
        }
        let ours = crate::datagram::proto_side(self.side);
        if let proto::RefereeMessage::Goal { side, .. } = r {
            if side == ours {
                self.episode_goals.0 += 1;
            } else {
                self.episode_goals.1 += 1;
            }
        }
        if !plan.scenario.is_trial() {
            // rcssserver waits at half time for a kick-off (a trainer's `start`, or auto
            // mode): the trainer starts the second half as the embedded runner does.
            self.start_half |= matches!(r, proto::RefereeMessage::HalfTime);
            // Full time is the referee's, as in the embedded runner: `time_over`, or
            // `time_extended` when rcssserver (with its default `nr_extra_halfs` 2) sends a
            // drawn game into extra time: the paper's match is two halves.
            if matches!(
                r,
                proto::RefereeMessage::PlayMode(proto::PlayMode::TimeOver)
                    | proto::RefereeMessage::TimeExtended
            ) {
                self.end_episode(EpisodeResult::FullTime);
            }
            return;
        }
        let result = match r {
            proto::RefereeMessage::Goal { side, .. } if side == ours => EpisodeResult::Goal,
            proto::RefereeMessage::Goal { .. } => EpisodeResult::Conceded,
            proto::RefereeMessage::PlayMode(
                proto::PlayMode::KickIn(_)
                | proto::PlayMode::CornerKick(_)
                | proto::PlayMode::GoalKick(_),
            ) => EpisodeResult::Out,
            _ => return,
        };
        self.end_episode(result);
    }

    /// The current episode ending as `result`.
    fn outcome(&self, result: EpisodeResult) -> EpisodeOutcome {
        EpisodeOutcome {
            result,
            cycles: self.episode_cycles,
            goals_for: self.episode_goals.0,
            goals_against: self.episode_goals.1,
        }
    }

    fn end_episode(&mut self, result: EpisodeResult) {
        tracing::info!(episode = self.episode, result = %result, cycles = self.episode_cycles, "episode ended");
        let outcome = self.outcome(result);
        self.summary.episodes.push(result);
        self.observer.episode_end(self.episode, &outcome);
        self.episode += 1;
        self.episode_cycles = 0;
        self.episode_goals = (0, 0);
        self.place_next = true;
        if let Some(plan) = &self.cfg.episodes {
            if plan.episodes.is_some_and(|n| self.episode >= n) {
                self.finished = true;
            }
        }
    }

    fn decide(&mut self) -> Result<(), ClientError> {
        let Some(p) = self.pending.take() else {
            return Ok(());
        };
        self.decided = true;
        let sight = self.sight.take();
        self.model.update(&p.body, sight.as_ref());
        if self.place_next {
            match self.observer.gate() {
                Gate::Open => {}
                Gate::Closed => return Ok(()),
                Gate::Abandon => {
                    self.finished = true;
                    return Ok(());
                }
            }
            self.place_episode()?;
            self.messages.clear();
            self.referee.clear();
            return Ok(());
        }
        if std::mem::take(&mut self.start_half) {
            if let Some(trainer) = self.trainer.as_mut() {
                trainer.command(&proto::TrainerCommand::Start)?;
            }
        }
        let percept = self.model.percept();
        let decision = self.policy.decide(&percept);
        let command = to_command(decision.action, &percept.action_context);
        self.model.note_command(command.as_ref());
        if let Some(c) = &command {
            self.link.send(&to_player_command(c).to_string())?;
            self.summary.commands += 1;
        }
        self.summary.cycles += 1;
        self.episode_cycles += 1;
        self.observer.cycle(&ClientCycle {
            index: self.summary.cycles,
            time: p.time,
            episode: self.episode,
            messages: &self.messages,
            referee: &self.referee,
            percept: &percept,
            decision: &decision,
            command: command.as_ref(),
        });
        self.messages.clear();
        self.referee.clear();
        if self
            .cfg
            .max_cycles
            .is_some_and(|m| self.summary.cycles >= m)
        {
            self.finished = true;
            return Ok(());
        }
        if let Some(plan) = &self.cfg.episodes {
            let cycles = plan
                .episode_cycles
                .unwrap_or_else(|| plan.scenario.max_cycles());
            // A match also runs the stopped cycles (after goals, before kick-offs) and ends at
            // the referee's full time; its budget only bounds a game that never gets there,
            // at twice its cycles as in the embedded runner.
            let budget = if plan.scenario.is_trial() {
                cycles
            } else {
                cycles.saturating_mul(2)
            };
            if self.episode_cycles >= budget {
                // A match played to its length is over at full time; a trial ran out of time.
                self.end_episode(if plan.scenario.is_trial() {
                    EpisodeResult::Timeout
                } else {
                    EpisodeResult::FullTime
                });
            }
        }
        Ok(())
    }

    /// The trainer places the next episode; the world model and the policy start afresh.
    fn place_episode(&mut self) -> Result<(), ClientError> {
        let (Some(plan), Some(trainer)) = (&self.cfg.episodes, self.trainer.as_mut()) else {
            self.place_next = false;
            return Ok(());
        };
        let seed = plan.first_seed.wrapping_add(u64::from(self.episode));
        let placement = place(plan.scenario, seed, OwnTeam::Striker);
        trainer.place(&placement, self.cfg.team, self.side, self.unum)?;
        tracing::info!(episode = self.episode, seed, "episode placed");
        self.model.reset();
        self.policy.reset();
        self.place_next = false;
        self.observer.episode_start(self.episode, &placement);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_words_group_bad_input() {
        assert_eq!(head_word("(fullstate 3 (pmode play_on))"), "fullstate");
        assert_eq!(head_word("(see 3 ((b) x"), "see");
        assert_eq!(head_word("garbage"), "garbage");
        assert_eq!(head_word("(("), "malformed");
    }
}
