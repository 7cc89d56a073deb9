//! [`ServerMessage`]: everything rcssserver sends to a player or a trainer, parsed from and
//! formatted to the wire text (a client reads them, the embedded server writes them).

use crate::error::ParseError;
use crate::fullstate::FullState;
use crate::global::GlobalView;
use crate::hear::Hear;
use crate::lexer::Cursor;
use crate::params::{PlayerParams, PlayerType, ServerParams};
use crate::see::See;
use crate::sense_body::SenseBody;
use crate::types::{PlayMode, PlayerTypeId, Side, TeamName, Unum};
use std::fmt;

/// A message from the server to a player or trainer.
#[derive(Debug, Clone, PartialEq)]
pub enum ServerMessage {
    /// Player init reply `(init SIDE UNUM PLAYMODE)`.
    Init {
        /// The player's side.
        side: Side,
        /// The player's number.
        unum: Unum,
        /// Current play mode.
        play_mode: PlayMode,
    },
    /// Trainer init reply `(init ok)`.
    InitOk,
    /// Online coach init reply `(init SIDE ok)`.
    InitCoach {
        /// The coach's side.
        side: Side,
    },
    /// Reconnect reply `(reconnect SIDE PLAYMODE)`.
    Reconnect {
        /// The player's side.
        side: Side,
        /// Current play mode.
        play_mode: PlayMode,
    },
    /// `(error ...)`.
    Error(ServerError),
    /// `(warning ...)`.
    Warning(ServerWarning),
    /// `(ok ...)`, the trainer's command acknowledgements and `(ok synch_see)`.
    Ok(OkReply),
    /// `(server_param ...)`.
    ServerParam(Box<ServerParams>),
    /// `(player_param ...)`.
    PlayerParam(Box<PlayerParams>),
    /// `(player_type ...)`.
    PlayerType(Box<PlayerType>),
    /// `(see ...)`.
    See(See),
    /// `(see_global ...)` (trainer with eye on).
    SeeGlobal(GlobalView),
    /// `(sense_body ...)`.
    SenseBody(Box<SenseBody>),
    /// `(hear ...)`.
    Hear(Hear),
    /// `(fullstate ...)`, sent when `server::fullstate_l` / `fullstate_r` is on.
    FullState(Box<FullState>),
    /// `(think)`: synch mode asks for the commands of this cycle, answered by `(done)`.
    Think,
    /// `(change_player_type UNUM [TYPE])`: the type is only told for teammates.
    ChangePlayerType {
        /// The substituted player.
        unum: Unum,
        /// Its new type (teammates only).
        player_type: Option<PlayerTypeId>,
    },
    /// `(score TIME OUR OPP)`.
    Score {
        /// Simulation cycle.
        cycle: u32,
        /// Own team's goals.
        our: u32,
        /// Opponents' goals.
        opp: u32,
    },
}

macro_rules! code_enum {
    ($(#[doc = $doc:literal])* $name:ident { $($v:ident => $w:literal, $vdoc:literal;)* }) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, PartialEq, Eq)]
        pub enum $name {
            $( #[doc = $vdoc] $v, )*
            /// Any other text, verbatim (e.g. `no team with name X`).
            Other(String),
        }

        impl $name {
            /// The known codes.
            pub const KNOWN: &'static [$name] = &[$($name::$v),*];

            fn from_text(text: &[u8]) -> $name {
                match text {
                    $( $w => $name::$v, )*
                    _ => $name::Other(String::from_utf8_lossy(text).into_owned()),
                }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self {
                    $( $name::$v => f.write_str(std::str::from_utf8($w).unwrap_or("")), )*
                    $name::Other(s) => f.write_str(s),
                }
            }
        }
    };
}

code_enum! {
    /// What `(error ...)` says.
    ServerError {
        IllegalTeamname => b"illegal_teamname", "Bad team name at init.";
        NoMoreTeam => b"no_more_team", "Both sides are taken.";
        NoMorePlayerOrGoalieOrIllegalClientVersion => b"no_more_player_or_goalie_or_illegal_client_version", "Team full, second goalie, or bad version.";
        ReconnectFailed => b"reconnect", "Reconnect refused.";
        IllegalCommandForm => b"illegal_command_form", "A known command with bad arguments.";
        UnknownCommand => b"unknown_command", "An unknown command.";
        IllegalMode => b"illegal_mode", "Trainer `change_mode` with an unknown mode.";
        IllegalObjectForm => b"illegal_object_form", "Trainer `move` of an unknown object.";
        TooManyMoves => b"too_many_moves", "Goalie moved more than `goalie_max_moves` times.";
        ConnectedOfflineCoachWithoutCoachMode => b"connected_offline_coach_without_coach_mode", "Trainer connected while the server runs neither `coach` nor `coach_w_referee`.";
        SaidTooManyMessages => b"said_too_many_messages", "Too many says.";
        IllegalClientVersion => b"illegal_client_version", "Unsupported protocol version.";
    }
}

code_enum! {
    /// What `(warning ...)` says.
    ServerWarning {
        MessageNotNullTerminated => b"message_not_null_terminated", "A v8+ client forgot the NUL terminator.";
        MovingToOpponentField => b"moving_to_opponent_field", "A move into the opponents' half before kick-off.";
        NoTeamFound => b"no_team_found", "A command named an unknown team.";
        NoSuchPlayer => b"no_such_player", "A command named an unknown player.";
        CannotSubWhilePlayon => b"cannot_sub_while_playon", "Substitution during play_on.";
        CompressionUnsupported => b"compression_unsupported", "`compression` is not available.";
    }
}

/// Where `(ok check_ball ...)` says the ball is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BallLocation {
    /// `in_field`.
    InField,
    /// In the left goal (`goal_l`).
    GoalLeft,
    /// In the right goal (`goal_r`).
    GoalRight,
    /// `out_of_field`.
    OutOfField,
}

/// What `(ok ...)` acknowledges.
#[derive(Debug, Clone, PartialEq)]
pub enum OkReply {
    /// `(ok synch_see)`, sent to v18+ players after init.
    SynchSee,
    /// `(ok change_mode)`.
    ChangeMode,
    /// `(ok move)` (also for unknown players: it proves nothing).
    Move,
    /// `(ok start)`.
    Start,
    /// `(ok recover)`.
    Recover,
    /// `(ok say)`.
    Say,
    /// `(ok gaussian_see)`.
    GaussianSee,
    /// `(ok eye on|off)`.
    Eye(bool),
    /// `(ok ear on|off)`.
    Ear(bool),
    /// `(ok check_ball TIME WHERE)`.
    CheckBall {
        /// Simulation cycle.
        cycle: u32,
        /// Where the ball is.
        location: BallLocation,
    },
    /// `(ok look TIME objects...)`.
    Look(GlobalView),
    /// `(ok team_names (team l NAME) [(team r NAME)])`.
    TeamNames {
        /// Left team, if connected.
        left: Option<TeamName>,
        /// Right team, if connected.
        right: Option<TeamName>,
    },
    /// Any other acknowledgement, verbatim after `ok ` (e.g. `clang (ver 7 8)`).
    Other(String),
}

fn on_off(c: &mut Cursor<'_>) -> Result<bool, ParseError> {
    let start = c.pos();
    match c.atom("`on` or `off`")? {
        b"on" => Ok(true),
        b"off" => Ok(false),
        _ => Err(c.err_at(start, "`on` or `off`")),
    }
}

fn read_ok(c: &mut Cursor<'_>) -> Result<OkReply, ParseError> {
    let save = c.clone();
    let word = c.atom("what is acknowledged")?;
    let simple = |r: OkReply, c: &mut Cursor<'_>| -> Result<OkReply, ParseError> {
        c.close("`)`")?;
        Ok(r)
    };
    match word {
        b"synch_see" if c.peek() == Some(b')') => simple(OkReply::SynchSee, c),
        b"change_mode" if c.peek() == Some(b')') => simple(OkReply::ChangeMode, c),
        b"move" if c.peek() == Some(b')') => simple(OkReply::Move, c),
        b"start" if c.peek() == Some(b')') => simple(OkReply::Start, c),
        b"recover" if c.peek() == Some(b')') => simple(OkReply::Recover, c),
        b"say" if c.peek() == Some(b')') => simple(OkReply::Say, c),
        b"gaussian_see" if c.peek() == Some(b')') => simple(OkReply::GaussianSee, c),
        b"eye" => {
            let on = on_off(c)?;
            simple(OkReply::Eye(on), c)
        }
        b"ear" => {
            let on = on_off(c)?;
            simple(OkReply::Ear(on), c)
        }
        b"check_ball" => {
            let cycle = c.uint("a cycle number")?;
            let start = c.pos();
            let location = match c.atom("`in_field`, `goal_l`, `goal_r` or `out_of_field`")? {
                b"in_field" => BallLocation::InField,
                b"goal_l" => BallLocation::GoalLeft,
                b"goal_r" => BallLocation::GoalRight,
                b"out_of_field" => BallLocation::OutOfField,
                _ => {
                    return Err(c.err_at(start, "`in_field`, `goal_l`, `goal_r` or `out_of_field`"))
                }
            };
            simple(OkReply::CheckBall { cycle, location }, c)
        }
        b"look" => Ok(OkReply::Look(GlobalView::read_body(c)?)),
        b"team_names" => {
            let (mut left, mut right) = (None, None);
            while c.try_open() {
                c.keyword(b"team", "`team`")?;
                let side = Side::read(c)?;
                let name = TeamName::read_atom(c)?;
                match side {
                    Side::Left => left = Some(name),
                    Side::Right => right = Some(name),
                }
                c.close("`)`")?;
            }
            simple(OkReply::TeamNames { left, right }, c)
        }
        _ => {
            *c = save;
            let raw = c.rest_until_close("the acknowledgement")?;
            Ok(OkReply::Other(String::from_utf8_lossy(raw).into_owned()))
        }
    }
}

impl ServerMessage {
    /// Parses one server datagram (the NUL terminator is optional).
    pub fn parse(input: &[u8]) -> Result<ServerMessage, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(` starting a server message")?;
        let head_at = c.pos();
        let head = c.atom("a message name")?;
        let msg = match head {
            b"see" => {
                let mut see = See::default();
                see.read_body(&mut c)?;
                ServerMessage::See(see)
            }
            b"sense_body" => ServerMessage::SenseBody(Box::new(SenseBody::read_body(&mut c)?)),
            b"hear" => ServerMessage::Hear(Hear::read_body(&mut c)?),
            b"fullstate" => ServerMessage::FullState(Box::new(FullState::read_body(&mut c)?)),
            b"think" => {
                c.close("`)` after `think`")?;
                ServerMessage::Think
            }
            b"init" => {
                if c.try_keyword(b"ok") {
                    c.close("`)`")?;
                    ServerMessage::InitOk
                } else {
                    let side = Side::read(&mut c)?;
                    if c.try_keyword(b"ok") {
                        c.close("`)`")?;
                        ServerMessage::InitCoach { side }
                    } else {
                        let unum = Unum::read(&mut c)?;
                        let play_mode = PlayMode::read(&mut c)?;
                        c.close("`)`")?;
                        ServerMessage::Init {
                            side,
                            unum,
                            play_mode,
                        }
                    }
                }
            }
            b"reconnect" => {
                let side = Side::read(&mut c)?;
                let play_mode = PlayMode::read(&mut c)?;
                c.close("`)`")?;
                ServerMessage::Reconnect { side, play_mode }
            }
            b"error" => {
                let raw = c.rest_until_close("an error code")?;
                if raw.is_empty() {
                    return Err(c.err_at(head_at, "an error code after `error`"));
                }
                ServerMessage::Error(ServerError::from_text(raw))
            }
            b"warning" => {
                let raw = c.rest_until_close("a warning code")?;
                if raw.is_empty() {
                    return Err(c.err_at(head_at, "a warning code after `warning`"));
                }
                ServerMessage::Warning(ServerWarning::from_text(raw))
            }
            b"ok" => ServerMessage::Ok(read_ok(&mut c)?),
            b"server_param" => {
                ServerMessage::ServerParam(Box::new(ServerParams::read_body(&mut c)?))
            }
            b"player_param" => {
                ServerMessage::PlayerParam(Box::new(PlayerParams::read_body(&mut c)?))
            }
            b"player_type" => ServerMessage::PlayerType(Box::new(PlayerType::read_body(&mut c)?)),
            b"see_global" => ServerMessage::SeeGlobal(GlobalView::read_body(&mut c)?),
            b"change_player_type" => {
                let unum = Unum::read(&mut c)?;
                let player_type = if c.try_close() {
                    None
                } else {
                    let t = PlayerTypeId(c.uint("a player type id")?);
                    c.close("`)`")?;
                    Some(t)
                };
                ServerMessage::ChangePlayerType { unum, player_type }
            }
            b"score" => {
                let cycle = c.uint("a cycle number")?;
                let our = c.uint("own score")?;
                let opp = c.uint("opponent score")?;
                c.close("`)`")?;
                ServerMessage::Score { cycle, our, opp }
            }
            other => {
                return Err(ParseError::UnknownMessage {
                    name: String::from_utf8_lossy(other).into_owned(),
                })
            }
        };
        c.finish()?;
        Ok(msg)
    }

    /// The message's head word (`see`, `sense_body`, `ok`, ...), e.g. to log each kind once.
    pub fn name(&self) -> &'static str {
        match self {
            ServerMessage::Init { .. }
            | ServerMessage::InitOk
            | ServerMessage::InitCoach { .. } => "init",
            ServerMessage::Reconnect { .. } => "reconnect",
            ServerMessage::Error(_) => "error",
            ServerMessage::Warning(_) => "warning",
            ServerMessage::Ok(_) => "ok",
            ServerMessage::ServerParam(_) => "server_param",
            ServerMessage::PlayerParam(_) => "player_param",
            ServerMessage::PlayerType(_) => "player_type",
            ServerMessage::See(_) => "see",
            ServerMessage::SeeGlobal(_) => "see_global",
            ServerMessage::SenseBody(_) => "sense_body",
            ServerMessage::Hear(_) => "hear",
            ServerMessage::FullState(_) => "fullstate",
            ServerMessage::Think => "think",
            ServerMessage::ChangePlayerType { .. } => "change_player_type",
            ServerMessage::Score { .. } => "score",
        }
    }

    /// The message as a datagram: the text plus the NUL terminator rcssserver appends.
    pub fn to_datagram(&self) -> Vec<u8> {
        let mut v = self.to_string().into_bytes();
        v.push(0);
        v
    }
}

impl fmt::Display for ServerMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ServerMessage::Init {
                side,
                unum,
                play_mode,
            } => write!(f, "(init {side} {unum} {play_mode})"),
            ServerMessage::InitOk => f.write_str("(init ok)"),
            ServerMessage::InitCoach { side } => write!(f, "(init {side} ok)"),
            ServerMessage::Reconnect { side, play_mode } => {
                write!(f, "(reconnect {side} {play_mode})")
            }
            ServerMessage::Error(e) => write!(f, "(error {e})"),
            ServerMessage::Warning(w) => write!(f, "(warning {w})"),
            ServerMessage::Ok(ok) => match ok {
                OkReply::SynchSee => f.write_str("(ok synch_see)"),
                OkReply::ChangeMode => f.write_str("(ok change_mode)"),
                OkReply::Move => f.write_str("(ok move)"),
                OkReply::Start => f.write_str("(ok start)"),
                OkReply::Recover => f.write_str("(ok recover)"),
                OkReply::Say => f.write_str("(ok say)"),
                OkReply::GaussianSee => f.write_str("(ok gaussian_see)"),
                OkReply::Eye(on) => write!(f, "(ok eye {})", if *on { "on" } else { "off" }),
                OkReply::Ear(on) => write!(f, "(ok ear {})", if *on { "on" } else { "off" }),
                OkReply::CheckBall { cycle, location } => {
                    let w = match location {
                        BallLocation::InField => "in_field",
                        BallLocation::GoalLeft => "goal_l",
                        BallLocation::GoalRight => "goal_r",
                        BallLocation::OutOfField => "out_of_field",
                    };
                    write!(f, "(ok check_ball {cycle} {w})")
                }
                OkReply::Look(view) => {
                    f.write_str("(ok look")?;
                    view.write_body(f)?;
                    f.write_str(")")
                }
                OkReply::TeamNames { left, right } => {
                    f.write_str("(ok team_names")?;
                    if let Some(l) = left {
                        write!(f, " (team l {l})")?;
                    }
                    if let Some(r) = right {
                        write!(f, " (team r {r})")?;
                    }
                    f.write_str(")")
                }
                OkReply::Other(s) => write!(f, "(ok {s})"),
            },
            ServerMessage::ServerParam(p) => write!(f, "{p}"),
            ServerMessage::PlayerParam(p) => write!(f, "{p}"),
            ServerMessage::PlayerType(p) => write!(f, "{p}"),
            ServerMessage::See(s) => write!(f, "{s}"),
            ServerMessage::SeeGlobal(view) => {
                f.write_str("(see_global")?;
                view.write_body(f)?;
                f.write_str(")")
            }
            ServerMessage::SenseBody(s) => write!(f, "{s}"),
            ServerMessage::Hear(h) => write!(f, "{h}"),
            ServerMessage::FullState(s) => write!(f, "{s}"),
            ServerMessage::Think => f.write_str("(think)"),
            ServerMessage::ChangePlayerType { unum, player_type } => match player_type {
                Some(t) => write!(f, "(change_player_type {unum} {t})"),
                None => write!(f, "(change_player_type {unum})"),
            },
            ServerMessage::Score { cycle, our, opp } => write!(f, "(score {cycle} {our} {opp})"),
        }
    }
}
