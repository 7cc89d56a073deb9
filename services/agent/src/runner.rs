//! The episode runner over the embedded simulator (`touchline-sim`): the trainer places
//! everything, then every cycle each controlled player gets its `sense_body` (and `see` when
//! the server would send one), its world model and policy choose an action, the team policies
//! choose from ground truth, the commands are applied and the world steps.
//!
//! The default perception path is the real server's: the simulator's vision prints the exact
//! `see` / `sense_body` text, the agent reads it back ([`PerceptionPath::Text`]), so the agent
//! behaves the same on the embedded and on a real server. [`PerceptionPath::Structured`] skips
//! printing and parsing and converts the simulator's typed view directly (same values).
//!
//! A [`CycleObserver`] receives each cycle's ground truth, the percept (raw text and
//! attributes), the action, and the rule that fired: the recorder and flaw detectors hook in
//! there.

use crate::action::{to_command, Command};
use crate::geometry::{Side, Vec2};
use crate::policy::{Decision, Policy};
use crate::scenario::{place, OwnTeam, Placement, ScenarioKind, OPPONENT_TEAM, STRIKER_TEAM};
use crate::sense::{BodySense, SeenKind, SeenObject, Sight};
use crate::team::{FieldTruth, PlayerTruth, TeamPolicy};
use crate::wire::{parse_see_into, parse_sense_body, WireError};
use crate::world::{Percept, WorldConfig, WorldModel};
use std::fmt;
use touchline_sim as sim;
use touchline_sim::rng::SimRng;
use touchline_sim::vision::{self, body, schedule, text as see_text};

/// How a controlled player's messages reach its world model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PerceptionPath {
    /// Print the server's text, parse it back: the real server's path.
    #[default]
    Text,
    /// Convert the simulator's typed view directly (no text; faster).
    Structured,
}

/// What one episode is.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSpec {
    /// The scenario.
    pub scenario: ScenarioKind,
    /// Seed of the placement, the simulator's noise and the vision draws.
    pub seed: u64,
    /// Cycle budget; `None` takes the scenario's.
    pub max_cycles: Option<u32>,
    /// Text (default) or structured perception.
    pub perception: PerceptionPath,
    /// Protocol of the controlled players (v19 by default).
    pub protocol: vision::Protocol,
    /// Seed of the simulator's noise and the vision draws when it is not `seed` (`None`):
    /// the same placement under other noise, as `touchline sim serve --seed K` gives it.
    pub noise_seed: Option<u64>,
}

impl EpisodeSpec {
    /// The scenario's defaults with this seed.
    pub fn new(scenario: ScenarioKind, seed: u64) -> Self {
        Self {
            scenario,
            seed,
            max_cycles: None,
            perception: PerceptionPath::Text,
            protocol: vision::Protocol::V19,
            noise_seed: None,
        }
    }
}

/// Who plays the controlled (left) side.
pub enum Controller<'a> {
    /// One striker played by a percept-driven policy.
    Agent(&'a mut dyn Policy),
    /// A team (as large as the opponents, mirrored) played from ground truth.
    Team(&'a mut dyn TeamPolicy),
}

impl Controller<'_> {
    fn name(&self) -> String {
        match self {
            Controller::Agent(p) => p.name(),
            Controller::Team(t) => t.name(),
        }
    }
}

/// What kind of session an episode makes, as the recorder files it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SessionKind {
    /// Scripted play (demonstrator, static, zone, idle): synthetic demonstrations, never human.
    Synthetic,
    /// A learned rule set playing.
    Agent,
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpisodeResult {
    /// Trial: the controlled side scored.
    Goal,
    /// Trial: the other side scored (or an own goal).
    Conceded,
    /// Trial: the ball went over a line without a goal.
    Out,
    /// Trial: the cycle budget ran out.
    Timeout,
    /// Match: both halves were played.
    FullTime,
}

impl EpisodeResult {
    /// The word printed for it.
    pub fn name(self) -> &'static str {
        match self {
            EpisodeResult::Goal => "goal",
            EpisodeResult::Conceded => "conceded",
            EpisodeResult::Out => "out",
            EpisodeResult::Timeout => "timeout",
            EpisodeResult::FullTime => "full-time",
        }
    }
}

impl fmt::Display for EpisodeResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The result of one episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeOutcome {
    /// How it ended.
    pub result: EpisodeResult,
    /// Simulation steps run (including stopped cycles after goals).
    pub cycles: u32,
    /// Goals of the controlled side.
    pub goals_for: u32,
    /// Goals of the other side.
    pub goals_against: u32,
}

/// What the observer learns when an episode starts.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeInfo {
    /// The episode.
    pub spec: EpisodeSpec,
    /// The controlled side's policy name.
    pub policy: String,
    /// The opponents' policy name, if any.
    pub opponents: Option<String>,
    /// Synthetic or agent.
    pub kind: SessionKind,
    /// The trainer's placement.
    pub placement: Placement,
}

/// One controlled player's cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentCycle {
    /// Its side.
    pub side: Side,
    /// Its uniform number.
    pub unum: u8,
    /// The `sense_body` text (text path only).
    pub sense_body_text: Option<String>,
    /// The `see` text, in cycles with a see (text path only).
    pub see_text: Option<String>,
    /// The percept the policy decided on.
    pub percept: Percept,
    /// The decision, with the rule that fired for rule sets.
    pub decision: Decision,
    /// The command sent.
    pub command: Option<Command>,
}

/// Everything about one cycle, for recorders and flaw detectors.
#[derive(Debug, Clone, Copy)]
pub struct CycleRecord<'a> {
    /// Steps run so far in this episode.
    pub step: u32,
    /// The server time.
    pub time: u32,
    /// The play mode.
    pub play_mode: sim::PlayMode,
    /// Goals of the controlled side so far.
    pub goals_for: u32,
    /// Goals of the other side so far.
    pub goals_against: u32,
    /// Ground truth after the latest step (what the percept describes).
    pub truth: &'a FieldTruth,
    /// The controlled player's cycle (when an agent policy plays).
    pub agent: Option<&'a AgentCycle>,
    /// Commands of the ground-truth team players this cycle, `(side, unum, command)`.
    pub team_commands: &'a [(Side, u8, Command)],
}

/// Receives every cycle of every episode.
pub trait CycleObserver {
    /// An episode starts (after the placement, before the first cycle).
    fn episode_start(&mut self, _info: &EpisodeInfo) {}
    /// One cycle, after the decisions and before the step.
    fn cycle(&mut self, _record: &CycleRecord<'_>) {}
    /// The episode ended.
    fn episode_end(&mut self, _outcome: &EpisodeOutcome) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl CycleObserver for NoObserver {}

/// Why an episode could not run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulator refused a player or command.
    #[error("simulator: {0}")]
    Sim(#[from] sim::WorldError),
    /// A message printed by the simulator could not be read back.
    #[error("reading the simulator's message back: {0}")]
    Wire(#[from] WireError),
    /// A placement named an impossible player.
    #[error("placement: no player {side:?} {unum}")]
    BadPlayer {
        /// Side of the player.
        side: Side,
        /// Its uniform number.
        unum: u8,
    },
}

fn sim_command(c: &Command) -> sim::Command {
    match *c {
        Command::Turn { moment_deg } => sim::Command::Turn { moment_deg },
        Command::Dash { power } => sim::Command::Dash {
            power,
            dir_deg: 0.0,
        },
        Command::Kick { power, dir_deg } => sim::Command::Kick { power, dir_deg },
    }
}

/// Ground truth of `world` in the agent's types.
pub fn field_truth(world: &sim::World) -> FieldTruth {
    let mut t = FieldTruth::default();
    fill_truth(world, &mut t);
    t
}

fn fill_truth(world: &sim::World, t: &mut FieldTruth) {
    t.time = world.time();
    t.ball_pos = world.ball().pos;
    t.ball_vel = world.ball().vel;
    t.players.clear();
    t.players
        .extend(world.players().iter().map(|p| PlayerTruth {
            side: p.id.side,
            unum: p.id.unum.get(),
            goalie: p.is_goalie(),
            pos: p.pos,
            vel: p.vel,
            body_deg: p.body_dir_deg,
            neck_deg: p.neck_dir_deg,
            stamina: p.stamina,
        }));
}

fn body_sense_from_state(b: &body::BodyState) -> BodySense {
    BodySense {
        time: b.time,
        // As printed and read back (a multiple of 0.01).
        speed_per_cycle: (b.speed() * 100.0).round() / 100.0,
        speed_dir_deg: f64::from(b.speed_dir_deg()),
        head_angle_deg: f64::from(b.head_angle_deg()),
        stamina: b.stamina,
        kick_count: b.counts.kick,
        dash_count: b.counts.dash,
        turn_count: b.counts.turn,
        collided: b.collision.ball || b.collision.player || b.collision.post,
    }
}

/// The simulator's typed view converted to the world model's input, with the same values the
/// text would carry.
pub fn sight_from_view(view: &vision::Percept, names: &see_text::TeamNames<'_>) -> Sight {
    let mut objects = Vec::with_capacity(view.object_count());
    // Distances are multiples of 0.1 printed with at most 6 digits: rounding the computed
    // value gives exactly the f64 that reading the text back gives.
    let tenth = |d: Option<f64>| d.map(|d| (d * 10.0).round() / 10.0);
    let change = |c: &Option<vision::Change>| match c {
        Some(c) => (Some(c.dist_chg_m), Some(c.dir_chg_deg)),
        None => (None, None),
    };
    for f in &view.flags {
        let kind = match f.name {
            vision::FlagName::Known(id) => {
                let lm = id.landmark();
                let goal = match lm.kind {
                    sim::landmarks::LandmarkKind::Goal if lm.x_m < 0.0 => Some(Side::Left),
                    sim::landmarks::LandmarkKind::Goal => Some(Side::Right),
                    _ => None,
                };
                SeenKind::Landmark {
                    pos_server: Vec2::new(lm.x_m, lm.y_m),
                    goal,
                }
            }
            vision::FlagName::CloseFlag | vision::FlagName::CloseGoal => SeenKind::UnnamedLandmark,
        };
        let (dist_chg, dir_chg_deg) = change(&f.change);
        objects.push(SeenObject {
            kind,
            dist_m: tenth(f.dist_m),
            dir_deg: f64::from(f.dir_deg),
            dist_chg,
            dir_chg_deg,
            body_dir_deg: None,
            head_dir_deg: None,
        });
    }
    if let Some(b) = &view.ball {
        let (dist_chg, dir_chg_deg) = change(&b.change);
        objects.push(SeenObject {
            kind: SeenKind::Ball,
            dist_m: tenth(b.dist_m),
            dir_deg: f64::from(b.dir_deg),
            dist_chg,
            dir_chg_deg,
            body_dir_deg: None,
            head_dir_deg: None,
        });
    }
    let team = |s: sim::Side| match s {
        sim::Side::Left => names.left.to_string(),
        sim::Side::Right => names.right.to_string(),
    };
    for p in &view.players {
        let kind = match p.identity {
            vision::PlayerIdentity::Close | vision::PlayerIdentity::Unknown => SeenKind::Player {
                team: None,
                unum: None,
                goalie: false,
            },
            vision::PlayerIdentity::Team(s) => SeenKind::Player {
                team: Some(team(s)),
                unum: None,
                goalie: false,
            },
            vision::PlayerIdentity::Full { side, unum, goalie } => SeenKind::Player {
                team: Some(team(side)),
                unum: Some(unum),
                goalie,
            },
        };
        let (dist_chg, dir_chg_deg) = change(&p.change);
        objects.push(SeenObject {
            kind,
            dist_m: tenth(p.dist_m),
            dir_deg: f64::from(p.dir_deg),
            dist_chg,
            dir_chg_deg,
            body_dir_deg: p.body_dir_deg.map(f64::from),
            head_dir_deg: p.head_dir_deg.map(f64::from),
        });
    }
    for l in &view.lines {
        let letter = l.line.name().chars().nth(3).unwrap_or('l');
        objects.push(SeenObject {
            kind: SeenKind::Line(letter),
            dist_m: l.dist_m,
            dir_deg: f64::from(l.dir_deg),
            dist_chg: None,
            dir_chg_deg: None,
            body_dir_deg: None,
            head_dir_deg: None,
        });
    }
    Sight {
        time: view.time,
        objects,
    }
}

/// One controlled player's perception state.
struct AgentSlot {
    side: Side,
    unum: u8,
    id: sim::PlayerId,
    model: WorldModel,
    clock: schedule::SeeClock,
    view: vision::Percept,
    scene_players: Vec<vision::PlayerView>,
    /// The text path's parse buffers, reused every cycle.
    see_message: touchline_protocol::See,
    sight: crate::sense::Sight,
    /// Its vision noise, as `sim serve` draws it for the same player.
    draws: SimRng,
}

const TEAM_NAMES: see_text::TeamNames<'static> = see_text::TeamNames {
    left: STRIKER_TEAM,
    right: OPPONENT_TEAM,
};

/// The messages of `slot`'s player for the current cycle, read into the world model.
fn perceive(
    world: &sim::World,
    vision_sys: &vision::Vision,
    slot: &mut AgentSlot,
    spec: &EpisodeSpec,
    step: u32,
) -> Result<(Option<String>, Option<String>), RunError> {
    let bad = || RunError::BadPlayer {
        side: slot.side,
        unum: slot.unum,
    };
    let p = world.player(slot.id).ok_or_else(bad)?;
    let body_state = vision::glue::body_state(world, slot.id, spec.protocol).ok_or_else(bad)?;
    let slots = slot
        .clock
        .advance(u64::from(step), spec.protocol, p.view_width, p.view_quality);
    // v<18 sees that arrive after `(think)` are taken in the same cycle (a simplification).
    let sees_now = !slots.is_empty();
    if sees_now {
        let obs = vision::glue::observer(world, slot.id, spec.protocol).ok_or_else(bad)?;
        vision::glue::fill_players(world, &mut slot.scene_players);
        let scene = vision::Scene {
            ball: Some(vision::glue::ball_view(world)),
            players: &slot.scene_players,
        };
        let mut draws = vision::Draws::Random(&mut slot.draws);
        vision_sys.see(
            &obs,
            &scene,
            vision::Detail::Full,
            &mut draws,
            &mut slot.view,
        );
    }
    match spec.perception {
        PerceptionPath::Text => {
            let mut body_text = String::with_capacity(512);
            body::write_sense_body(&mut body_text, &body_state);
            let body = parse_sense_body(&body_text)?;
            let mut see = None;
            if sees_now {
                let mut t = String::with_capacity(1024);
                see_text::write_see(&mut t, &slot.view, &TEAM_NAMES);
                parse_see_into(&t, &mut slot.see_message, &mut slot.sight)?;
                see = Some(t);
            }
            slot.model
                .update(&body, see.is_some().then_some(&slot.sight));
            Ok((Some(body_text), see))
        }
        PerceptionPath::Structured => {
            let body = body_sense_from_state(&body_state);
            let sight = sees_now.then(|| sight_from_view(&slot.view, &TEAM_NAMES));
            slot.model.update(&body, sight.as_ref());
            Ok((None, None))
        }
    }
}

fn add_and_place(
    world: &mut sim::World,
    placed: &crate::scenario::PlacedPlayer,
) -> Result<sim::PlayerId, RunError> {
    let id = sim::PlayerId::new(placed.side, placed.unum).ok_or(RunError::BadPlayer {
        side: placed.side,
        unum: placed.unum,
    })?;
    let role = if placed.goalie {
        sim::Role::Goalie
    } else {
        sim::Role::FieldPlayer
    };
    world.add_player(id, role)?;
    world.trainer_move_player(
        id,
        placed.pos_server,
        Some(placed.body_server_deg),
        Some(sim::Vec2::ZERO),
    )?;
    Ok(id)
}

/// The session kind of an episode played by `policy_name`.
pub fn session_kind(policy_name: &str) -> SessionKind {
    if policy_name.starts_with("rules:") {
        SessionKind::Agent
    } else {
        SessionKind::Synthetic
    }
}

/// Runs one episode to its end.
pub fn run_episode(
    spec: &EpisodeSpec,
    mut own: Controller<'_>,
    mut opponents: Option<&mut dyn TeamPolicy>,
    observer: &mut dyn CycleObserver,
) -> Result<EpisodeOutcome, RunError> {
    let own_team = match own {
        Controller::Agent(_) => OwnTeam::Striker,
        Controller::Team(_) => OwnTeam::Mirrored,
    };
    let placement = place(spec.scenario, spec.seed, own_team);
    let noise_seed = spec.noise_seed.unwrap_or(spec.seed);
    let mut world = sim::World::new(sim::WorldConfig {
        seed: noise_seed,
        referee: sim::RefereeMode::On,
        ..sim::WorldConfig::default()
    });
    if !placement.kick_off {
        world.trainer_change_mode(sim::PlayMode::PlayOn);
    }
    let mut agents = Vec::new();
    for placed in &placement.own {
        let id = add_and_place(&mut world, placed)?;
        if matches!(own, Controller::Agent(_)) {
            agents.push(AgentSlot {
                side: placed.side,
                unum: placed.unum,
                id,
                model: WorldModel::new(WorldConfig::new(placed.side, STRIKER_TEAM)),
                clock: schedule::SeeClock::new(&schedule::SeeSchedule::new(
                    spec.protocol,
                    sim::ViewWidth::Normal,
                    sim::ViewQuality::High,
                )),
                view: vision::Percept::default(),
                scene_players: Vec::new(),
                see_message: touchline_protocol::See::default(),
                sight: crate::sense::Sight::default(),
                draws: vision::draws_rng(noise_seed, placed.side, placed.unum),
            });
        }
    }
    if opponents.is_some() {
        for placed in &placement.opponents {
            add_and_place(&mut world, placed)?;
        }
    }
    world.trainer_move_ball(placement.ball_server, sim::Vec2::ZERO);
    if placement.kick_off {
        world.trainer_start();
    }
    // On a server the trainer's placement takes a cycle: it is made in one cycle's think
    // window, and the players first perceive it after the step that follows (time 1 for a
    // trial, as rcssserver's first percept is). Nobody acts in it, and nothing moves, so it
    // draws no noise.
    world.step();
    if let Controller::Agent(p) = &mut own {
        p.reset();
    }
    observer.episode_start(&EpisodeInfo {
        spec: spec.clone(),
        policy: own.name(),
        opponents: opponents.as_ref().map(|o| o.name()),
        kind: session_kind(&own.name()),
        placement: placement.clone(),
    });

    let max_cycles = spec.max_cycles.unwrap_or(spec.scenario.max_cycles());
    // A match also runs the stopped cycles after goals; this bounds a pathological game.
    let max_steps = if spec.scenario.is_trial() {
        max_cycles
    } else {
        max_cycles.saturating_mul(2)
    };
    let vision_sys = vision::Vision::new(vision::VisionParams::from_server_params(world.params()));
    let mut truth = FieldTruth::default();
    let mut team_commands: Vec<(Side, u8, Command)> = Vec::new();
    let mut step: u32 = 0;
    let mut pending_start = false;
    let result = loop {
        // A budget of N cycles is N decisions, as a network client counts them.
        if step >= max_steps {
            break if spec.scenario.is_trial() {
                EpisodeResult::Timeout
            } else {
                EpisodeResult::FullTime
            };
        }
        fill_truth(&world, &mut truth);
        let mut agent_cycle = None;
        if let (Controller::Agent(policy), Some(slot)) = (&mut own, agents.first_mut()) {
            let (sense_body_text, see_text) = perceive(&world, &vision_sys, slot, spec, step)?;
            let percept = slot.model.percept();
            let decision = policy.decide(&percept);
            let command = to_command(decision.action, &percept.action_context);
            slot.model.note_command(command.as_ref());
            agent_cycle = Some(AgentCycle {
                side: slot.side,
                unum: slot.unum,
                sense_body_text,
                see_text,
                percept,
                decision,
                command,
            });
        }
        team_commands.clear();
        if let Controller::Team(team) = &mut own {
            let side = team.side();
            team_commands.extend(team.decide(&truth).into_iter().map(|(u, c)| (side, u, c)));
        }
        if let Some(team) = opponents.as_deref_mut() {
            let side = team.side();
            team_commands.extend(team.decide(&truth).into_iter().map(|(u, c)| (side, u, c)));
        }
        let score = world.score();
        observer.cycle(&CycleRecord {
            step,
            time: world.time(),
            play_mode: world.play_mode(),
            goals_for: score.left,
            goals_against: score.right,
            truth: &truth,
            agent: agent_cycle.as_ref(),
            team_commands: &team_commands,
        });
        // The second half's `(start)` comes from a trainer in this cycle's think window, as
        // on a server: after everyone perceived the half-time state and decided.
        if pending_start && world.trainer_start() {
            pending_start = false;
        }
        if let (Some(a), Some(slot)) = (&agent_cycle, agents.first()) {
            if let Some(c) = &a.command {
                world.apply_command(slot.id, &sim_command(c))?;
            }
        }
        for (side, unum, c) in &team_commands {
            if let Some(id) = world.find(*side, *unum) {
                world.apply_command(id, &sim_command(c))?;
            }
        }
        world.step();
        step += 1;
        let mut ended = None;
        for e in world.events() {
            match *e {
                sim::RefereeEvent::Goal { side, .. } if spec.scenario.is_trial() => {
                    ended = Some(if side == sim::Side::Left {
                        EpisodeResult::Goal
                    } else {
                        EpisodeResult::Conceded
                    });
                }
                sim::RefereeEvent::Mode(
                    sim::PlayMode::KickIn(_)
                    | sim::PlayMode::CornerKick(_)
                    | sim::PlayMode::GoalKick(_),
                ) if spec.scenario.is_trial() => {
                    ended = ended.or(Some(EpisodeResult::Out));
                }
                sim::RefereeEvent::HalfTime => pending_start = true,
                // A match is the normal halves: a draw ends at full time, as over UDP
                // (rcssserver's extra halves are not part of the paper's protocol).
                sim::RefereeEvent::TimeUp | sim::RefereeEvent::TimeExtended => {
                    ended = Some(EpisodeResult::FullTime)
                }
                _ => {}
            }
        }
        if let Some(r) = ended {
            break r;
        }
        if world.play_mode() == sim::PlayMode::TimeOver {
            break EpisodeResult::FullTime;
        }
    };
    let score = world.score();
    let outcome = EpisodeOutcome {
        result,
        cycles: step,
        goals_for: score.left,
        goals_against: score.right,
    };
    observer.episode_end(&outcome);
    Ok(outcome)
}
