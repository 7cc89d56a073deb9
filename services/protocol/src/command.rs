//! What clients send: [`PlayerCommand`] (port 6000 and the player's dedicated port) and
//! [`TrainerCommand`] (offline coach, port 6001). Formatted by clients, parsed by the
//! embedded server. Several commands may share one datagram: see [`split_commands`].

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use crate::types::{
    PlayMode, PlayerTypeId, ProtocolVersion, SayText, TeamName, Unum, ViewQuality, ViewWidth,
};
use std::fmt;

/// A player's init request `(init TEAM [(version V)] [(goalie)])`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayerInit {
    /// Team name.
    pub team: TeamName,
    /// Protocol version; the server assumes 3 when absent.
    pub version: Option<ProtocolVersion>,
    /// Connect as the goalie.
    pub goalie: bool,
}

/// Where `pointto` points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointTo {
    /// Point at a spot (`(pointto DIST DIR)`).
    At {
        /// Distance of the spot.
        dist_m: f64,
        /// Direction of the spot relative to the head.
        dir_deg: f64,
    },
    /// `(pointto off)`.
    Off,
}

/// Which team an `attentionto` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttentionTeam {
    /// `our`.
    Our,
    /// `opp`.
    Opp,
    /// `l`.
    Left,
    /// `r`.
    Right,
    /// A team by name.
    Named(TeamName),
}

/// A player command.
#[derive(Debug, Clone, PartialEq)]
pub enum PlayerCommand {
    /// `(init TEAM (version V) (goalie))`.
    Init(PlayerInit),
    /// `(reconnect TEAM UNUM)`.
    Reconnect {
        /// Team name.
        team: TeamName,
        /// Number to take over.
        unum: Unum,
    },
    /// `(bye)`: disconnect.
    Bye,
    /// `(dash POWER [DIR])`.
    Dash {
        /// Power (clamped by the server to [min_dash_power, max_dash_power]).
        power: f64,
        /// Direction relative to the body (v13+).
        dir_deg: Option<f64>,
    },
    /// `(turn MOMENT)`.
    Turn {
        /// Turn moment (the actual turn is divided by 1 + inertia * speed).
        moment_deg: f64,
    },
    /// `(turn_neck ANGLE)`.
    TurnNeck {
        /// Change of the neck angle.
        angle_deg: f64,
    },
    /// `(kick POWER DIR)`.
    Kick {
        /// Kick power.
        power: f64,
        /// Direction relative to the body.
        dir_deg: f64,
    },
    /// `(catch DIR)` (goalie).
    Catch {
        /// Catch direction relative to the body.
        dir_deg: f64,
    },
    /// `(move X Y)`: teleport before kick-off (own-half coordinates, own goal at -x).
    Move {
        /// x in the player's own frame.
        x_m: f64,
        /// y in the player's own frame.
        y_m: f64,
    },
    /// `(tackle POWER_OR_DIR [on|off])`.
    Tackle {
        /// Tackle direction (v12+) relative to the body.
        dir_deg: f64,
        /// The optional intentional-foul flag.
        foul: Option<bool>,
    },
    /// `(change_view WIDTH [QUALITY])`.
    ChangeView {
        /// New width.
        width: ViewWidth,
        /// New quality (low is refused under synch_see).
        quality: Option<ViewQuality>,
    },
    /// `(change_focus DIST DIR)` (v18+).
    ChangeFocus {
        /// Change of the focus distance.
        dist_m: f64,
        /// Change of the focus direction.
        dir_deg: f64,
    },
    /// `(say "MSG")`.
    Say(SayText),
    /// `(pointto DIST DIR)` / `(pointto off)`.
    PointTo(PointTo),
    /// `(attentionto TEAM UNUM)` / `(attentionto off)` (`None`). The number is any integer,
    /// as rcssserver's grammar reads it: one that names nobody is refused by the server
    /// without an answer, not as a malformed command.
    AttentionTo(Option<(AttentionTeam, i32)>),
    /// `(ear (on|off [TEAM] [partial|complete]))`: which messages the player hears.
    /// rcssserver accepts it without a reply; Touchline's players hear everything anyway.
    Ear {
        /// `on` or `off`.
        on: bool,
        /// The team it applies to (both without).
        team: Option<AttentionTeam>,
        /// `complete` (`Some(true)`) or `partial` (`Some(false)`) messages only.
        complete: Option<bool>,
    },
    /// `(sense_body)`: ask for a sense_body now.
    SenseBody,
    /// `(score)`: ask for the score.
    Score,
    /// `(synch_see)`: switch to synchronous vision.
    SynchSee,
    /// `(gaussian_see)`: switch to Gaussian distance noise.
    GaussianSee,
    /// `(done)`: end of this cycle's commands in synch mode.
    Done,
    /// `(compression LEVEL)`.
    Compression(u32),
    /// `(clang (ver MIN MAX))`.
    Clang {
        /// Lowest coach-language version understood.
        min_ver: u32,
        /// Highest coach-language version understood.
        max_ver: u32,
    },
}

/// What a trainer `move` moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoveTarget {
    /// `(ball)`.
    Ball,
    /// `(player TEAM UNUM)`.
    Player {
        /// Team name.
        team: TeamName,
        /// Number.
        unum: Unum,
    },
}

/// The optional numbers after `X Y` of a trainer move: rcssserver accepts 2, 3 or 5
/// numbers and rejects 4 (`X Y VX VY`) with `(error illegal_command_form)`, so those are the
/// only representable forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MoveExtra {
    /// `X Y`: keep direction and velocity.
    None,
    /// `X Y DIR`: set the body direction (ignored for the ball).
    Dir {
        /// Global body direction.
        dir_deg: f64,
    },
    /// `X Y DIR VX VY`: also set the velocity.
    DirVel {
        /// Global body direction (ignored for the ball).
        dir_deg: f64,
        /// Velocity x.
        vx_m_per_cycle: f64,
        /// Velocity y.
        vy_m_per_cycle: f64,
    },
}

/// A trainer `(move ...)`, global coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainerMove {
    /// What to move.
    pub target: MoveTarget,
    /// Global x.
    pub x_m: f64,
    /// Global y.
    pub y_m: f64,
    /// Direction / velocity.
    pub extra: MoveExtra,
}

/// A trainer (offline coach) command.
#[derive(Debug, Clone, PartialEq)]
pub enum TrainerCommand {
    /// `(init [(version V)])`.
    Init {
        /// Protocol version.
        version: Option<ProtocolVersion>,
    },
    /// `(move ...)`.
    Move(TrainerMove),
    /// `(change_mode PLAYMODE)`.
    ChangeMode(PlayMode),
    /// `(start)`: kick off.
    Start,
    /// `(recover)`: restore every player's stamina.
    Recover,
    /// `(look)`: ask for the global view.
    Look,
    /// `(eye on|off)`.
    Eye(bool),
    /// `(ear on|off)`.
    Ear(bool),
    /// `(check_ball)`.
    CheckBall,
    /// `(team_names)`.
    TeamNames,
    /// `(say MSG)`.
    Say(SayText),
    /// `(change_player_type TEAM UNUM TYPE)`.
    ChangePlayerType {
        /// Team name.
        team: TeamName,
        /// Number.
        unum: Unum,
        /// New type.
        player_type: PlayerTypeId,
    },
    /// `(done)`.
    Done,
    /// `(bye)`.
    Bye,
}

/// An online coach's command (port 6002, reference §9's last note), as rcssserver 19 reads
/// them (`OnlineCoach::parse_command`).
#[derive(Debug, Clone, PartialEq)]
pub enum OnlineCoachCommand {
    /// `(init TEAM [NAME] [(version V)])`, on the public port.
    Init {
        /// The team it coaches.
        team: TeamName,
        /// The coach's own name.
        name: Option<String>,
        /// Protocol version.
        version: Option<ProtocolVersion>,
    },
    /// `(check_ball)`.
    CheckBall,
    /// `(look)`.
    Look,
    /// `(team_names)`.
    TeamNames,
    /// `(say (freeform "TEXT"))`: the coach language's free-form message.
    SayFreeform(String),
    /// `(say MSG)` with any other coach-language message, kept verbatim.
    SayClang(String),
    /// `(eye on|off)`.
    Eye(bool),
    /// `(change_player_type UNUM TYPE)`.
    ChangePlayerType {
        /// Teammate's number (any number: the server answers `no_such_player` for one it
        /// does not have).
        unum: u32,
        /// New type.
        player_type: PlayerTypeId,
    },
    /// `(compression LEVEL)`.
    Compression(u32),
    /// `(team_graphic (X Y "XPM" ...))`: one 8x8 tile of the team's logo.
    TeamGraphic {
        /// Tile column.
        x: u32,
        /// Tile row.
        y: u32,
    },
    /// `(done)`: synch-mode acknowledgement.
    Done,
    /// `(bye)`.
    Bye,
}

impl OnlineCoachCommand {
    /// Parses one command. Errors are those the real server names: an unknown head is
    /// [`ParseError::UnknownCommand`], anything else malformed a syntax error.
    pub fn parse(input: &[u8]) -> Result<OnlineCoachCommand, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(` starting a command")?;
        let head = c.atom("a command name")?;
        let cmd = match head {
            b"init" => {
                let team = TeamName::read_init(&mut c)?;
                let coach = if c.at_atom() {
                    Some(String::from_utf8_lossy(c.atom("a coach name")?).into_owned())
                } else {
                    None
                };
                let version = if c.try_open() {
                    Some(read_version(&mut c)?)
                } else {
                    None
                };
                OnlineCoachCommand::Init {
                    team,
                    name: coach,
                    version,
                }
            }
            b"check_ball" => OnlineCoachCommand::CheckBall,
            b"look" => OnlineCoachCommand::Look,
            b"team_names" => OnlineCoachCommand::TeamNames,
            b"eye" => OnlineCoachCommand::Eye(on_off(&mut c)?),
            b"change_player_type" => OnlineCoachCommand::ChangePlayerType {
                unum: c.uint("a uniform number")?,
                player_type: PlayerTypeId(c.uint("a player type id")?),
            },
            b"compression" => OnlineCoachCommand::Compression(c.uint("a compression level")?),
            b"done" => OnlineCoachCommand::Done,
            b"bye" => OnlineCoachCommand::Bye,
            b"say" => {
                let start = c.pos();
                c.open("a coach-language message `(...)`")?;
                if c.try_keyword(b"freeform") {
                    let text = c.quoted("the free-form text in quotes")?;
                    c.close("`)` after the free-form text")?;
                    OnlineCoachCommand::SayFreeform(String::from_utf8_lossy(text).into_owned())
                } else {
                    c.set_pos(start);
                    c.skip_element("a coach-language message `(...)`")?;
                    let raw = c.slice(start, c.pos());
                    OnlineCoachCommand::SayClang(String::from_utf8_lossy(raw).trim().to_string())
                }
            }
            b"team_graphic" => {
                c.open("`(X Y \"XPM\" ...)`")?;
                let x = c.uint("the tile column")?;
                let y = c.uint("the tile row")?;
                while c.at_quote() {
                    c.quoted("an XPM line")?;
                }
                c.close("`)` after the XPM lines")?;
                OnlineCoachCommand::TeamGraphic { x, y }
            }
            other => {
                return Err(ParseError::UnknownCommand {
                    name: String::from_utf8_lossy(other).into_owned(),
                })
            }
        };
        c.close("`)` ending the command")?;
        c.finish()?;
        Ok(cmd)
    }
}

/// Splits a datagram into its top-level expressions (`(turn 30)(done)` -> two), respecting
/// quotes. A stray byte outside parentheses or an unbalanced expression is yielded as an
/// error and ends the iteration.
pub fn split_commands(datagram: &[u8]) -> SplitCommands<'_> {
    SplitCommands {
        buf: crate::lexer::trim_datagram(datagram),
        pos: 0,
        failed: false,
    }
}

/// Iterator returned by [`split_commands`].
#[derive(Debug, Clone)]
pub struct SplitCommands<'a> {
    buf: &'a [u8],
    pos: usize,
    failed: bool,
}

impl<'a> Iterator for SplitCommands<'a> {
    type Item = Result<&'a [u8], ParseError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let mut c = Cursor::new(&self.buf[self.pos..]);
        if c.at_end() {
            return None;
        }
        let start = c.pos();
        let r = if c.peek() == Some(b'(') {
            c.skip_element("a command")
                .map(|()| c.slice(start, c.pos()))
        } else {
            Err(c.err("`(` starting a command"))
        };
        match r {
            Ok(s) => {
                self.pos += c.pos();
                Some(Ok(s))
            }
            Err(e) => {
                self.failed = true;
                Some(Err(e))
            }
        }
    }
}

fn read_version(c: &mut Cursor<'_>) -> Result<ProtocolVersion, ParseError> {
    c.keyword(b"version", "`version`")?;
    let v = c.number("a protocol version")?;
    c.close("`)` after the version")?;
    Ok(ProtocolVersion(v))
}

fn read_say(c: &mut Cursor<'_>) -> Result<SayText, ParseError> {
    const WHAT: &str = "a message (quoted, or one word)";
    let start = c.pos();
    let raw = if c.at_quote() {
        c.quoted(WHAT)?
    } else {
        c.atom(WHAT)?
    };
    SayText::from_bytes(raw).ok_or_else(|| c.err_at(start, "printable text without `\"`"))
}

fn on_off(c: &mut Cursor<'_>) -> Result<bool, ParseError> {
    let start = c.pos();
    match c.atom("`on` or `off`")? {
        b"on" => Ok(true),
        b"off" => Ok(false),
        _ => Err(c.err_at(start, "`on` or `off`")),
    }
}

impl PlayerCommand {
    /// Parses one command (one top-level expression; use [`split_commands`] first for a
    /// datagram holding several).
    pub fn parse(input: &[u8]) -> Result<PlayerCommand, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(` starting a command")?;
        let head = c.atom("a command name")?;
        let cmd = match head {
            b"init" => {
                let team = TeamName::read_init(&mut c)?;
                let mut init = PlayerInit {
                    team,
                    version: None,
                    goalie: false,
                };
                while c.try_open() {
                    if c.try_keyword(b"goalie") {
                        init.goalie = true;
                        c.close("`)` after `goalie`")?;
                    } else {
                        init.version = Some(read_version(&mut c)?);
                    }
                }
                PlayerCommand::Init(init)
            }
            b"reconnect" => PlayerCommand::Reconnect {
                team: TeamName::read_atom(&mut c)?,
                unum: Unum::read(&mut c)?,
            },
            b"bye" => PlayerCommand::Bye,
            b"dash" => PlayerCommand::Dash {
                power: c.number("a dash power")?,
                dir_deg: c.try_number(),
            },
            b"turn" => PlayerCommand::Turn {
                moment_deg: c.number("a turn moment")?,
            },
            b"turn_neck" => PlayerCommand::TurnNeck {
                angle_deg: c.number("a neck angle")?,
            },
            b"kick" => PlayerCommand::Kick {
                power: c.number("a kick power")?,
                dir_deg: c.number("a kick direction")?,
            },
            b"catch" => PlayerCommand::Catch {
                dir_deg: c.number("a catch direction")?,
            },
            b"move" => PlayerCommand::Move {
                x_m: c.number("x")?,
                y_m: c.number("y")?,
            },
            b"tackle" => {
                let dir_deg = c.number("a tackle direction")?;
                let foul = if c.at_atom() {
                    let start = c.pos();
                    Some(match c.atom("`on`, `off`, `true` or `false`")? {
                        b"on" | b"true" => true,
                        b"off" | b"false" => false,
                        _ => return Err(c.err_at(start, "`on`, `off`, `true` or `false`")),
                    })
                } else {
                    None
                };
                PlayerCommand::Tackle { dir_deg, foul }
            }
            b"change_view" => PlayerCommand::ChangeView {
                width: ViewWidth::read(&mut c)?,
                quality: if c.at_atom() {
                    Some(ViewQuality::read(&mut c)?)
                } else {
                    None
                },
            },
            b"change_focus" => PlayerCommand::ChangeFocus {
                dist_m: c.number("a focus distance change")?,
                dir_deg: c.number("a focus direction change")?,
            },
            b"say" => PlayerCommand::Say(read_say(&mut c)?),
            b"pointto" => {
                if c.try_keyword(b"off") {
                    PlayerCommand::PointTo(PointTo::Off)
                } else {
                    PlayerCommand::PointTo(PointTo::At {
                        dist_m: c.number("a distance or `off`")?,
                        dir_deg: c.number("a direction")?,
                    })
                }
            }
            b"attentionto" => {
                if c.try_keyword(b"off") {
                    PlayerCommand::AttentionTo(None)
                } else {
                    let team = if c.try_keyword(b"our") {
                        AttentionTeam::Our
                    } else if c.try_keyword(b"opp") {
                        AttentionTeam::Opp
                    } else if c.try_keyword(b"l") || c.try_keyword(b"left") {
                        AttentionTeam::Left
                    } else if c.try_keyword(b"r") || c.try_keyword(b"right") {
                        AttentionTeam::Right
                    } else {
                        AttentionTeam::Named(TeamName::read_atom(&mut c)?)
                    };
                    PlayerCommand::AttentionTo(Some((team, c.int("a uniform number")?)))
                }
            }
            b"ear" => {
                c.open("`(on|off ...)`")?;
                let on = if c.try_keyword(b"on") {
                    true
                } else {
                    c.keyword(b"off", "`on` or `off`")?;
                    false
                };
                let mut team = None;
                let mut complete = None;
                loop {
                    if c.try_keyword(b"partial") {
                        complete = Some(false);
                    } else if c.try_keyword(b"complete") {
                        complete = Some(true);
                    } else if team.is_none() && c.try_keyword(b"our") {
                        team = Some(AttentionTeam::Our);
                    } else if team.is_none() && c.try_keyword(b"opp") {
                        team = Some(AttentionTeam::Opp);
                    } else if team.is_none() && (c.try_keyword(b"l") || c.try_keyword(b"left")) {
                        team = Some(AttentionTeam::Left);
                    } else if team.is_none() && (c.try_keyword(b"r") || c.try_keyword(b"right")) {
                        team = Some(AttentionTeam::Right);
                    } else if team.is_none() && complete.is_none() && c.at_atom() {
                        team = Some(AttentionTeam::Named(TeamName::read_atom(&mut c)?));
                    } else {
                        break;
                    }
                }
                c.close("`)`")?;
                PlayerCommand::Ear { on, team, complete }
            }
            b"sense_body" => PlayerCommand::SenseBody,
            b"score" => PlayerCommand::Score,
            b"synch_see" => PlayerCommand::SynchSee,
            b"gaussian_see" => PlayerCommand::GaussianSee,
            b"done" => PlayerCommand::Done,
            b"compression" => PlayerCommand::Compression(c.uint("a compression level")?),
            b"clang" => {
                c.open("`(ver MIN MAX)`")?;
                c.keyword(b"ver", "`ver`")?;
                let min_ver = c.uint("a version")?;
                let max_ver = c.uint("a version")?;
                c.close("`)`")?;
                PlayerCommand::Clang { min_ver, max_ver }
            }
            other => {
                return Err(ParseError::UnknownCommand {
                    name: String::from_utf8_lossy(other).into_owned(),
                })
            }
        };
        c.close("`)` ending the command")?;
        c.finish()?;
        Ok(cmd)
    }

    /// True for the main commands of which rcssserver executes only the first per cycle
    /// (dash, turn, kick, move, catch, tackle).
    pub fn is_main_command(&self) -> bool {
        matches!(
            self,
            PlayerCommand::Dash { .. }
                | PlayerCommand::Turn { .. }
                | PlayerCommand::Kick { .. }
                | PlayerCommand::Move { .. }
                | PlayerCommand::Catch { .. }
                | PlayerCommand::Tackle { .. }
        )
    }

    /// Parses every command of a datagram, in order.
    pub fn parse_datagram(datagram: &[u8]) -> Vec<Result<PlayerCommand, ParseError>> {
        split_commands(datagram)
            .map(|r| r.and_then(PlayerCommand::parse))
            .collect()
    }

    /// The command as a datagram (text plus the NUL terminator v8+ clients must send).
    pub fn to_datagram(&self) -> Vec<u8> {
        let mut v = self.to_string().into_bytes();
        v.push(0);
        v
    }
}

impl fmt::Display for PlayerCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlayerCommand::Init(i) => {
                write!(f, "(init {}", i.team)?;
                if let Some(v) = i.version {
                    write!(f, " (version {v})")?;
                }
                if i.goalie {
                    f.write_str(" (goalie)")?;
                }
                f.write_str(")")
            }
            PlayerCommand::Reconnect { team, unum } => write!(f, "(reconnect {team} {unum})"),
            PlayerCommand::Bye => f.write_str("(bye)"),
            PlayerCommand::Dash { power, dir_deg } => match dir_deg {
                Some(d) => write!(f, "(dash {} {})", Num(*power), Num(*d)),
                None => write!(f, "(dash {})", Num(*power)),
            },
            PlayerCommand::Turn { moment_deg } => write!(f, "(turn {})", Num(*moment_deg)),
            PlayerCommand::TurnNeck { angle_deg } => write!(f, "(turn_neck {})", Num(*angle_deg)),
            PlayerCommand::Kick { power, dir_deg } => {
                write!(f, "(kick {} {})", Num(*power), Num(*dir_deg))
            }
            PlayerCommand::Catch { dir_deg } => write!(f, "(catch {})", Num(*dir_deg)),
            PlayerCommand::Move { x_m, y_m } => write!(f, "(move {} {})", Num(*x_m), Num(*y_m)),
            PlayerCommand::Tackle { dir_deg, foul } => match foul {
                Some(true) => write!(f, "(tackle {} on)", Num(*dir_deg)),
                Some(false) => write!(f, "(tackle {} off)", Num(*dir_deg)),
                None => write!(f, "(tackle {})", Num(*dir_deg)),
            },
            PlayerCommand::ChangeView { width, quality } => match quality {
                Some(q) => write!(f, "(change_view {} {})", width.word(), q.word()),
                None => write!(f, "(change_view {})", width.word()),
            },
            PlayerCommand::ChangeFocus { dist_m, dir_deg } => {
                write!(f, "(change_focus {} {})", Num(*dist_m), Num(*dir_deg))
            }
            PlayerCommand::Say(t) => write!(f, "(say \"{t}\")"),
            PlayerCommand::PointTo(PointTo::Off) => f.write_str("(pointto off)"),
            PlayerCommand::PointTo(PointTo::At { dist_m, dir_deg }) => {
                write!(f, "(pointto {} {})", Num(*dist_m), Num(*dir_deg))
            }
            PlayerCommand::AttentionTo(None) => f.write_str("(attentionto off)"),
            PlayerCommand::AttentionTo(Some((team, unum))) => {
                f.write_str("(attentionto ")?;
                match team {
                    AttentionTeam::Our => f.write_str("our")?,
                    AttentionTeam::Opp => f.write_str("opp")?,
                    AttentionTeam::Left => f.write_str("l")?,
                    AttentionTeam::Right => f.write_str("r")?,
                    AttentionTeam::Named(n) => write!(f, "{n}")?,
                }
                write!(f, " {unum})")
            }
            PlayerCommand::Ear { on, team, complete } => {
                f.write_str(if *on { "(ear (on" } else { "(ear (off" })?;
                match team {
                    None => {}
                    Some(AttentionTeam::Our) => f.write_str(" our")?,
                    Some(AttentionTeam::Opp) => f.write_str(" opp")?,
                    Some(AttentionTeam::Left) => f.write_str(" l")?,
                    Some(AttentionTeam::Right) => f.write_str(" r")?,
                    Some(AttentionTeam::Named(n)) => write!(f, " {n}")?,
                }
                match complete {
                    None => {}
                    Some(true) => f.write_str(" complete")?,
                    Some(false) => f.write_str(" partial")?,
                }
                f.write_str("))")
            }
            PlayerCommand::SenseBody => f.write_str("(sense_body)"),
            PlayerCommand::Score => f.write_str("(score)"),
            PlayerCommand::SynchSee => f.write_str("(synch_see)"),
            PlayerCommand::GaussianSee => f.write_str("(gaussian_see)"),
            PlayerCommand::Done => f.write_str("(done)"),
            PlayerCommand::Compression(n) => write!(f, "(compression {n})"),
            PlayerCommand::Clang { min_ver, max_ver } => {
                write!(f, "(clang (ver {min_ver} {max_ver}))")
            }
        }
    }
}

impl TrainerCommand {
    /// Parses one trainer command.
    pub fn parse(input: &[u8]) -> Result<TrainerCommand, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(` starting a command")?;
        let head = c.atom("a command name")?;
        let cmd = match head {
            b"init" => {
                let mut version = None;
                if c.try_open() {
                    version = Some(read_version(&mut c)?);
                }
                TrainerCommand::Init { version }
            }
            b"move" => {
                c.open("`(ball)` or `(player TEAM UNUM)`")?;
                let start = c.pos();
                let target = match c.atom("`ball` or `player`")? {
                    b"ball" => MoveTarget::Ball,
                    b"player" => MoveTarget::Player {
                        team: TeamName::read_atom(&mut c)?,
                        unum: Unum::read(&mut c)?,
                    },
                    _ => return Err(c.err_at(start, "`ball` or `player`")),
                };
                c.close("`)` after the moved object")?;
                let x_m = c.number("x")?;
                let y_m = c.number("y")?;
                let mut rest = [0.0f64; 3];
                let mut n = 0;
                while n < 3 {
                    match c.try_number() {
                        Some(v) => {
                            rest[n] = v;
                            n += 1;
                        }
                        None => break,
                    }
                }
                let extra = match n {
                    0 => MoveExtra::None,
                    1 => MoveExtra::Dir { dir_deg: rest[0] },
                    3 => MoveExtra::DirVel {
                        dir_deg: rest[0],
                        vx_m_per_cycle: rest[1],
                        vy_m_per_cycle: rest[2],
                    },
                    // rcssserver reads `X Y VX VY` as X Y DIR plus a stray number: rejected.
                    _ => return Err(c.err(
                        "2, 3 or 5 numbers after the object (`X Y`, `X Y DIR`, `X Y DIR VX VY`)",
                    )),
                };
                TrainerCommand::Move(TrainerMove {
                    target,
                    x_m,
                    y_m,
                    extra,
                })
            }
            b"change_mode" => {
                let word = c.atom("a play mode name")?;
                TrainerCommand::ChangeMode(PlayMode::from_wire(word).ok_or_else(|| {
                    ParseError::UnknownPlayMode {
                        name: String::from_utf8_lossy(word).into_owned(),
                    }
                })?)
            }
            b"start" => TrainerCommand::Start,
            b"recover" => TrainerCommand::Recover,
            b"look" => TrainerCommand::Look,
            b"eye" => TrainerCommand::Eye(on_off(&mut c)?),
            b"ear" => TrainerCommand::Ear(on_off(&mut c)?),
            b"check_ball" => TrainerCommand::CheckBall,
            b"team_names" => TrainerCommand::TeamNames,
            b"say" => TrainerCommand::Say(read_say(&mut c)?),
            b"change_player_type" => TrainerCommand::ChangePlayerType {
                team: TeamName::read_atom(&mut c)?,
                unum: Unum::read(&mut c)?,
                player_type: PlayerTypeId(c.uint("a player type id")?),
            },
            b"done" => TrainerCommand::Done,
            b"bye" => TrainerCommand::Bye,
            other => {
                return Err(ParseError::UnknownCommand {
                    name: String::from_utf8_lossy(other).into_owned(),
                })
            }
        };
        c.close("`)` ending the command")?;
        c.finish()?;
        Ok(cmd)
    }

    /// Parses every command of a datagram, in order.
    pub fn parse_datagram(datagram: &[u8]) -> Vec<Result<TrainerCommand, ParseError>> {
        split_commands(datagram)
            .map(|r| r.and_then(TrainerCommand::parse))
            .collect()
    }

    /// The command as a datagram (text plus NUL terminator).
    pub fn to_datagram(&self) -> Vec<u8> {
        let mut v = self.to_string().into_bytes();
        v.push(0);
        v
    }
}

impl fmt::Display for TrainerCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrainerCommand::Init { version: Some(v) } => write!(f, "(init (version {v}))"),
            TrainerCommand::Init { version: None } => f.write_str("(init)"),
            TrainerCommand::Move(m) => {
                f.write_str("(move ")?;
                match m.target {
                    MoveTarget::Ball => f.write_str("(ball)")?,
                    MoveTarget::Player { team, unum } => write!(f, "(player {team} {unum})")?,
                }
                write!(f, " {} {}", Num(m.x_m), Num(m.y_m))?;
                match m.extra {
                    MoveExtra::None => {}
                    MoveExtra::Dir { dir_deg } => write!(f, " {}", Num(dir_deg))?,
                    MoveExtra::DirVel {
                        dir_deg,
                        vx_m_per_cycle,
                        vy_m_per_cycle,
                    } => write!(
                        f,
                        " {} {} {}",
                        Num(dir_deg),
                        Num(vx_m_per_cycle),
                        Num(vy_m_per_cycle)
                    )?,
                }
                f.write_str(")")
            }
            TrainerCommand::ChangeMode(m) => write!(f, "(change_mode {m})"),
            TrainerCommand::Start => f.write_str("(start)"),
            TrainerCommand::Recover => f.write_str("(recover)"),
            TrainerCommand::Look => f.write_str("(look)"),
            TrainerCommand::Eye(on) => write!(f, "(eye {})", if *on { "on" } else { "off" }),
            TrainerCommand::Ear(on) => write!(f, "(ear {})", if *on { "on" } else { "off" }),
            TrainerCommand::CheckBall => f.write_str("(check_ball)"),
            TrainerCommand::TeamNames => f.write_str("(team_names)"),
            TrainerCommand::Say(t) => write!(f, "(say \"{t}\")"),
            TrainerCommand::ChangePlayerType {
                team,
                unum,
                player_type,
            } => write!(f, "(change_player_type {team} {unum} {player_type})"),
            TrainerCommand::Done => f.write_str("(done)"),
            TrainerCommand::Bye => f.write_str("(bye)"),
        }
    }
}
