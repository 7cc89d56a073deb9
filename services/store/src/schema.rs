//! Rust mirrors of the recorded channels defined in `schema/` (the single source of truth).
//!
//! The JSON Schema texts are embedded byte for byte and written into every MCAP file; the
//! store's tests check that each type here produces exactly the fields its schema declares.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Version of the recorded format written in `/session`; bump when a field changes meaning.
pub const SCHEMA_VERSION: u32 = 1;

/// One recorded channel: its topic, its schema name and the embedded schema text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// `/session`: session metadata, once per file.
    Session,
    /// `/world`: ground truth each cycle.
    World,
    /// `/percept`: the controlled agent's percept each cycle.
    Percept,
    /// `/action`: the action each cycle.
    Action,
    /// `/rule`: the rule that fired.
    Rule,
    /// `/events`: referee and play-mode events.
    Events,
    /// `/episode`: end of an episode.
    Episode,
}

impl Channel {
    /// Every channel, in the order their channel records are written.
    pub const ALL: [Channel; 7] = [
        Channel::Session,
        Channel::World,
        Channel::Percept,
        Channel::Action,
        Channel::Rule,
        Channel::Events,
        Channel::Episode,
    ];

    /// The MCAP topic.
    pub fn topic(self) -> &'static str {
        match self {
            Channel::Session => "/session",
            Channel::World => "/world",
            Channel::Percept => "/percept",
            Channel::Action => "/action",
            Channel::Rule => "/rule",
            Channel::Events => "/events",
            Channel::Episode => "/episode",
        }
    }

    /// The schema name (the JSON Schema's `title`).
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Session => "touchline.SessionMetadata",
            Channel::World => "touchline.WorldState",
            Channel::Percept => "touchline.Percept",
            Channel::Action => "touchline.Action",
            Channel::Rule => "touchline.RuleFired",
            Channel::Events => "touchline.PlayEvent",
            Channel::Episode => "touchline.EpisodeEnd",
        }
    }

    /// The file in `schema/` that defines this channel.
    pub fn schema_file(self) -> &'static str {
        match self {
            Channel::Session => "session_metadata.schema.json",
            Channel::World => "world_state.schema.json",
            Channel::Percept => "percept.schema.json",
            Channel::Action => "action.schema.json",
            Channel::Rule => "rule_fired.schema.json",
            Channel::Events => "play_event.schema.json",
            Channel::Episode => "episode.schema.json",
        }
    }

    /// The JSON Schema text, exactly as in `schema/`.
    pub fn schema_text(self) -> &'static str {
        match self {
            Channel::Session => include_str!("../../../schema/session_metadata.schema.json"),
            Channel::World => include_str!("../../../schema/world_state.schema.json"),
            Channel::Percept => include_str!("../../../schema/percept.schema.json"),
            Channel::Action => include_str!("../../../schema/action.schema.json"),
            Channel::Rule => include_str!("../../../schema/rule_fired.schema.json"),
            Channel::Events => include_str!("../../../schema/play_event.schema.json"),
            Channel::Episode => include_str!("../../../schema/episode.schema.json"),
        }
    }

    /// The channel with this topic, if it is one of ours.
    pub fn from_topic(topic: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.topic() == topic)
    }
}

/// A team side as rcssserver names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The left team (`l`).
    #[serde(rename = "l")]
    Left,
    /// The right team (`r`).
    #[serde(rename = "r")]
    Right,
}

impl Side {
    /// `l` or `r`.
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }
}

/// A 2D vector in the field frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// x component (towards the right goal).
    pub x: f64,
    /// y component (towards the bottom touchline, as rcssserver's frame).
    pub y: f64,
}

/// The ball's ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BallState {
    /// Position, metres.
    pub pos_m: Vec2,
    /// Velocity, metres per cycle.
    pub vel_m_per_cycle: Vec2,
}

/// One player's ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlayerState {
    /// Team side.
    pub side: Side,
    /// Uniform number, 1 to 11.
    pub unum: u8,
    /// Whether this player is its team's goalie.
    pub goalie: bool,
    /// Position, metres.
    pub pos_m: Vec2,
    /// Velocity, metres per cycle.
    pub vel_m_per_cycle: Vec2,
    /// Body direction in the field frame, degrees.
    pub body_dir_deg: f64,
    /// Neck angle relative to the body, degrees.
    pub neck_dir_deg: f64,
    /// Stamina.
    pub stamina: f64,
}

/// Channel `/world`: the ground truth at the end of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    /// Server cycle.
    pub cycle: u32,
    /// Play mode as rcssserver names it (`play_on`, `kick_off_l`, ...).
    pub play_mode: String,
    /// Goals of the left team.
    pub score_left: u32,
    /// Goals of the right team.
    pub score_right: u32,
    /// The ball.
    pub ball: BallState,
    /// Every player on the field.
    pub players: Vec<PlayerState>,
}

/// Channel `/percept`: what the controlled agent received and derived in one cycle.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Percept {
    /// Server cycle.
    pub cycle: u32,
    /// Raw server messages received this cycle, exactly as received.
    pub messages: Vec<String>,
    /// Derived attributes of this cycle by name (Table 2 names and any others).
    pub attributes: BTreeMap<String, f64>,
    /// Memory attributes by name (values carried over from earlier cycles).
    pub memory: BTreeMap<String, f64>,
}

/// The discrete actions of the paper's interface, plus `none` when nothing was sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ActionLabel {
    /// Kick along the view line with power 60.
    #[serde(rename = "kick60")]
    Kick60,
    /// Kick towards the goal with power 99.
    #[serde(rename = "kick99")]
    Kick99,
    /// Dash with power 60.
    #[serde(rename = "dash60")]
    Dash60,
    /// Dash with power 99.
    #[serde(rename = "dash99")]
    Dash99,
    /// Turn by 10 degrees.
    #[serde(rename = "turn10")]
    Turn10,
    /// Turn by -10 degrees.
    #[serde(rename = "turnminus10")]
    TurnMinus10,
    /// No command this cycle.
    #[serde(rename = "none")]
    None,
}

impl ActionLabel {
    /// The six class values, in the order of the reference ARFF files' `action` attribute.
    pub const CLASSES: [ActionLabel; 6] = [
        ActionLabel::Kick60,
        ActionLabel::Kick99,
        ActionLabel::Dash60,
        ActionLabel::Dash99,
        ActionLabel::Turn10,
        ActionLabel::TurnMinus10,
    ];

    /// The label as written in schemas and ARFF files.
    pub fn as_str(self) -> &'static str {
        match self {
            ActionLabel::Kick60 => "kick60",
            ActionLabel::Kick99 => "kick99",
            ActionLabel::Dash60 => "dash60",
            ActionLabel::Dash99 => "dash99",
            ActionLabel::Turn10 => "turn10",
            ActionLabel::TurnMinus10 => "turnminus10",
            ActionLabel::None => "none",
        }
    }

    /// Parses a label as written in schemas and ARFF files.
    pub fn parse(text: &str) -> Option<ActionLabel> {
        [ActionLabel::None]
            .into_iter()
            .chain(ActionLabel::CLASSES)
            .find(|l| l.as_str() == text)
    }
}

/// Channel `/action`: the action chosen for one cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// Server cycle.
    pub cycle: u32,
    /// The discrete label.
    pub label: ActionLabel,
    /// The exact command text sent; empty when nothing was sent or it is not known.
    pub command: String,
}

/// Channel `/rule`: the rule that chose this cycle's action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleFired {
    /// Server cycle.
    pub cycle: u32,
    /// The rule set's version.
    pub rule_set_version: crate::RuleSetVersion,
    /// 0-based position of the rule in the ordered list.
    pub rule_index: u32,
    /// The rule as PART prints it.
    pub rule_text: String,
}

/// What a `/events` message reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlayEventKind {
    /// The play mode changed; the text is the new mode.
    PlayMode,
    /// The referee said something; the text is the message as heard.
    Referee,
    /// A client sent a command (a game served to several clients): the text is
    /// `WHO: COMMAND` as a text log writes it (`TeamA_3: (dash 100)`, `TeamA_Coach: (look)`).
    Command,
}

/// Channel `/events`: a referee message, a play-mode change or a client's command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlayEvent {
    /// Server cycle.
    pub cycle: u32,
    /// What happened.
    pub kind: PlayEventKind,
    /// The new play mode or the referee's message.
    pub text: String,
}

/// How an episode or session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// A match won.
    Win,
    /// A match drawn.
    Draw,
    /// A match lost.
    Loss,
    /// A trial that ended with a goal for the controlled agent.
    Goal,
    /// A trial that ended with the ball lost (taken, out of play).
    BallLost,
    /// A trial or match that ran out of cycles.
    Timeout,
    /// Stopped by the operator or an error.
    Aborted,
}

impl Outcome {
    /// The name as stored in the catalogue and schemas.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Win => "win",
            Outcome::Draw => "draw",
            Outcome::Loss => "loss",
            Outcome::Goal => "goal",
            Outcome::BallLost => "ball_lost",
            Outcome::Timeout => "timeout",
            Outcome::Aborted => "aborted",
        }
    }

    /// Parses a stored name.
    pub fn parse(text: &str) -> Option<Outcome> {
        [
            Outcome::Win,
            Outcome::Draw,
            Outcome::Loss,
            Outcome::Goal,
            Outcome::BallLost,
            Outcome::Timeout,
            Outcome::Aborted,
        ]
        .into_iter()
        .find(|o| o.as_str() == text)
    }
}

/// Channel `/episode`: an episode's summary, written when it ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct EpisodeEnd {
    /// 0-based episode number within the session.
    pub index: u32,
    /// First server cycle of the episode.
    pub first_cycle: u32,
    /// Last server cycle of the episode.
    pub last_cycle: u32,
    /// How it ended.
    pub outcome: Outcome,
    /// Goals scored by the controlled side.
    pub goals_for: u32,
    /// Goals conceded.
    pub goals_against: u32,
}

/// Who made a session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionKind {
    /// A person played through the interface.
    Human,
    /// A rule-set agent played.
    Agent,
    /// Generated for tests and demonstrations; not real play.
    Synthetic,
    /// A game played elsewhere, imported from its rcssserver game log (`.rcg`, with the
    /// commands of its `.rcl` when given).
    Imported,
}

impl SessionKind {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            SessionKind::Human => "human",
            SessionKind::Agent => "agent",
            SessionKind::Synthetic => "synthetic",
            SessionKind::Imported => "imported",
        }
    }

    /// Parses a stored or command-line name.
    pub fn parse(text: &str) -> Result<SessionKind, crate::StoreError> {
        match text {
            "human" => Ok(SessionKind::Human),
            "agent" => Ok(SessionKind::Agent),
            "synthetic" => Ok(SessionKind::Synthetic),
            "imported" => Ok(SessionKind::Imported),
            _ => Err(crate::StoreError::BadName {
                what: "session kind",
                value: text.to_string(),
                expected: "human, agent, synthetic, imported",
            }),
        }
    }
}

/// Whether the simulator ran inside Touchline or as a separate rcssserver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ServerMode {
    /// Touchline's embedded simulator.
    Embedded,
    /// An external rcssserver reached over UDP.
    External,
}

impl ServerMode {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            ServerMode::Embedded => "embedded",
            ServerMode::External => "external",
        }
    }
}

/// The server a session played on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ServerInfo {
    /// Embedded or external.
    pub mode: ServerMode,
    /// `host:port` of an external server.
    pub address: Option<String>,
    /// The rcssserver protocol version spoken.
    pub protocol_version: u32,
}

/// The player Touchline controlled (whose percepts and actions are recorded).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ControlledPlayer {
    /// Its side.
    pub side: Side,
    /// Its uniform number.
    pub unum: u8,
}

/// Channel `/session`: the session's description, first message of the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionMetadata {
    /// Recorded format version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Catalogue id.
    pub session_id: crate::SessionId,
    /// Who played.
    pub kind: SessionKind,
    /// Scenario name (`match`, `dribble-static`, ...).
    pub scenario: String,
    /// Seed of every random source.
    pub seed: u64,
    /// Name of the controlling policy.
    pub policy: Option<String>,
    /// Rule set the agent used.
    pub rule_set_version: Option<crate::RuleSetVersion>,
    /// The server.
    pub server: ServerInfo,
    /// The controlled player.
    pub controlled: ControlledPlayer,
    /// Wall-clock start, Unix milliseconds.
    pub started_at_ms: i64,
    /// Free-form tags.
    pub tags: Vec<String>,
    /// Whether the file holds every cycle's messages. `false`: a summary recording (the
    /// session's description and its episode ends only), which an evaluation episode may be,
    /// since its cycles are reproducible from its seed and its flaws were detected live.
    /// Written only when `false`, so that full recordings read as before.
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub cycle_messages: bool,
}

fn yes() -> bool {
    true
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_yes(v: &bool) -> bool {
    *v
}

/// Everything recorded for one cycle; the recorder writes one message per present channel.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleRecord {
    /// Server cycle; strictly increasing within a session, and equal to each message's cycle.
    pub cycle: u32,
    /// Ground truth, when the server exposes it (always with the embedded simulator).
    pub world: Option<WorldState>,
    /// The controlled agent's percept.
    pub percept: Percept,
    /// The action chosen.
    pub action: Action,
    /// The rule that chose it, for rule-set agents.
    pub rule: Option<RuleFired>,
    /// Referee messages and play-mode changes of this cycle.
    pub events: Vec<PlayEvent>,
}
