//! Small value types shared by messages and commands: sides, uniform numbers, team names,
//! play modes, view modes, protocol versions and say texts.

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use std::fmt;

/// A team's side of the pitch (`l` / `r` on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left team (starts facing +x).
    Left,
    /// The right team.
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const ALL: [Side; 2] = [Side::Left, Side::Right];

    /// The wire letter.
    pub fn letter(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }

    /// Parses `l` / `r`.
    pub fn from_letter(word: &[u8]) -> Option<Side> {
        match word {
            b"l" => Some(Side::Left),
            b"r" => Some(Side::Right),
            _ => None,
        }
    }

    pub(crate) fn read(c: &mut Cursor<'_>) -> Result<Side, ParseError> {
        let start = c.pos();
        let a = c.atom("a side `l` or `r`")?;
        Side::from_letter(a).ok_or_else(|| c.err_at(start, "a side `l` or `r`"))
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.letter())
    }
}

/// A uniform number, 1 to 11.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Unum(u8);

impl Unum {
    /// The uniform number if it is in 1..=11.
    pub fn new(n: u32) -> Option<Unum> {
        (1..=11).contains(&n).then_some(Unum(n as u8))
    }

    /// The number.
    pub fn get(self) -> u8 {
        self.0
    }

    pub(crate) fn read(c: &mut Cursor<'_>) -> Result<Unum, ParseError> {
        let start = c.pos();
        let n = c.uint("a uniform number 1..=11")?;
        Unum::new(n).ok_or_else(|| c.err_at(start, "a uniform number 1..=11"))
    }
}

impl fmt::Display for Unum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The id of a heterogeneous player type (0 = default; rcssserver makes 18 by default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlayerTypeId(pub u32);

impl fmt::Display for PlayerTypeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// Maximum length of a team name (rcssserver's init rule).
pub const TEAM_NAME_MAX_LEN: usize = 15;

/// A team name: 1 to 15 characters of `[-+_a-zA-Z0-9]` (rcssserver rejects anything else
/// at init with `(error illegal_teamname)`). Stored inline, so it is `Copy` and parsing it
/// does not allocate.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct TeamName {
    len: u8,
    bytes: [u8; TEAM_NAME_MAX_LEN],
}

impl TeamName {
    /// The name if it follows the server's rule.
    pub fn new(name: &str) -> Option<TeamName> {
        TeamName::from_bytes(name.as_bytes())
    }

    /// Same as [`TeamName::new`] on bytes.
    pub fn from_bytes(name: &[u8]) -> Option<TeamName> {
        if name.is_empty()
            || name.len() > TEAM_NAME_MAX_LEN
            || !name
                .iter()
                .all(|&b| b.is_ascii_alphanumeric() || matches!(b, b'-' | b'+' | b'_'))
        {
            return None;
        }
        let mut bytes = [0u8; TEAM_NAME_MAX_LEN];
        bytes[..name.len()].copy_from_slice(name);
        Some(TeamName {
            len: name.len() as u8,
            bytes,
        })
    }

    /// The name as text.
    pub fn as_str(&self) -> &str {
        // Only ASCII bytes are ever stored, so this cannot fail.
        std::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }

    pub(crate) fn read_atom(c: &mut Cursor<'_>) -> Result<TeamName, ParseError> {
        const WHAT: &str = "a team name (1 to 15 of [-+_a-zA-Z0-9])";
        let start = c.pos();
        let a = c.atom(WHAT)?;
        TeamName::from_bytes(a).ok_or_else(|| c.err_at(start, WHAT))
    }

    /// An init's team name: a bad one is [`ParseError::IllegalTeamName`], which the server
    /// answers `(error illegal_teamname)`.
    pub(crate) fn read_init(c: &mut Cursor<'_>) -> Result<TeamName, ParseError> {
        let name = c.atom("a team name")?;
        TeamName::from_bytes(name).ok_or_else(|| ParseError::IllegalTeamName {
            name: String::from_utf8_lossy(name).into_owned(),
        })
    }

    /// A quoted (`"Team"`) or, as older servers write it, bare team name.
    pub(crate) fn read_maybe_quoted(c: &mut Cursor<'_>) -> Result<TeamName, ParseError> {
        const WHAT: &str = "a team name (1 to 15 of [-+_a-zA-Z0-9])";
        if c.at_quote() {
            let start = c.pos();
            let q = c.quoted(WHAT)?;
            TeamName::from_bytes(q).ok_or_else(|| c.err_at(start, WHAT))
        } else {
            TeamName::read_atom(c)
        }
    }
}

impl fmt::Display for TeamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for TeamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "TeamName({:?})", self.as_str())
    }
}

/// Text a player or trainer says (`(say "...")`), also what is heard.
///
/// Printable ASCII without `"` (the protocol has no escapes); rcssserver additionally cuts
/// player says to `say_msg_size` (10) characters, which this type does not enforce.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SayText(String);

impl SayText {
    /// The text if it can be written inside quotes.
    pub fn new(text: &str) -> Option<SayText> {
        SayText::from_bytes(text.as_bytes())
    }

    /// Same as [`SayText::new`] on bytes.
    pub fn from_bytes(text: &[u8]) -> Option<SayText> {
        text.iter()
            .all(|&b| (b' '..=b'~').contains(&b) && b != b'"')
            .then(|| SayText(String::from_utf8_lossy(text).into_owned()))
    }

    /// The text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for SayText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The protocol version a client announces in `(init ... (version V))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtocolVersion(pub f64);

impl ProtocolVersion {
    /// Protocol 15 (no synch_see, team names hidden far away).
    pub const V15: ProtocolVersion = ProtocolVersion(15.0);
    /// Protocol 19 (the current rcssserver).
    pub const V19: ProtocolVersion = ProtocolVersion(19.0);

    /// The integer part, e.g. 19.
    pub fn major(self) -> u32 {
        if self.0.is_finite() && self.0 >= 0.0 {
            self.0.floor().min(f64::from(u32::MAX)) as u32
        } else {
            0
        }
    }
}

impl fmt::Display for ProtocolVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Num(self.0))
    }
}

/// View cone width (`change_view` and `sense_body`'s `view_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ViewWidth {
    /// 60 deg under synch_see (45 deg otherwise).
    Narrow,
    /// 120 deg under synch_see (90 deg otherwise).
    Normal,
    /// 180 deg.
    Wide,
}

impl ViewWidth {
    /// All widths.
    pub const ALL: [ViewWidth; 3] = [ViewWidth::Narrow, ViewWidth::Normal, ViewWidth::Wide];

    /// The wire word.
    pub fn word(self) -> &'static str {
        match self {
            ViewWidth::Narrow => "narrow",
            ViewWidth::Normal => "normal",
            ViewWidth::Wide => "wide",
        }
    }

    pub(crate) fn read(c: &mut Cursor<'_>) -> Result<ViewWidth, ParseError> {
        const WHAT: &str = "a view width `narrow`, `normal` or `wide`";
        let start = c.pos();
        match c.atom(WHAT)? {
            b"narrow" => Ok(ViewWidth::Narrow),
            b"normal" => Ok(ViewWidth::Normal),
            b"wide" => Ok(ViewWidth::Wide),
            _ => Err(c.err_at(start, WHAT)),
        }
    }
}

/// View quality (`high` gives distances; `low` only directions, refused under synch_see).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ViewQuality {
    /// Distances and directions.
    High,
    /// Directions only.
    Low,
}

impl ViewQuality {
    /// The wire word.
    pub fn word(self) -> &'static str {
        match self {
            ViewQuality::High => "high",
            ViewQuality::Low => "low",
        }
    }

    pub(crate) fn read(c: &mut Cursor<'_>) -> Result<ViewQuality, ParseError> {
        const WHAT: &str = "a view quality `high` or `low`";
        let start = c.pos();
        match c.atom(WHAT)? {
            b"high" => Ok(ViewQuality::High),
            b"low" => Ok(ViewQuality::Low),
            _ => Err(c.err_at(start, WHAT)),
        }
    }
}

macro_rules! play_modes {
    (
        simple { $($sv:ident => $sw:literal, $sdoc:literal;)* }
        sided { $($dv:ident => $dw:literal, $ddoc:literal;)* }
    ) => {
        /// A play mode, with the wire names of rcssserver 19 (`kick_off_l`, `play_on`, ...).
        /// Play-mode names are absolute: `_l` is always the left team.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum PlayMode {
            $( #[doc = $sdoc] $sv, )*
            $( #[doc = $ddoc] $dv(Side), )*
        }

        impl PlayMode {
            /// Every play mode (sided ones for both sides).
            pub const ALL: &'static [PlayMode] = &[
                $( PlayMode::$sv, )*
                $( PlayMode::$dv(Side::Left), PlayMode::$dv(Side::Right), )*
            ];

            /// Parses a wire name such as `free_kick_l`.
            pub fn from_wire(word: &[u8]) -> Option<PlayMode> {
                match word {
                    $( $sw => return Some(PlayMode::$sv), )*
                    _ => {}
                }
                let n = word.len();
                if n < 3 || word[n - 2] != b'_' {
                    return None;
                }
                let side = Side::from_letter(&word[n - 1..])?;
                match &word[..n - 2] {
                    $( $dw => Some(PlayMode::$dv(side)), )*
                    _ => None,
                }
            }

            /// Writes the wire name.
            fn write_wire(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self {
                    $( PlayMode::$sv => f.write_str(std::str::from_utf8($sw).unwrap_or("")), )*
                    $( PlayMode::$dv(side) => write!(
                        f, "{}_{}", std::str::from_utf8($dw).unwrap_or(""), side
                    ), )*
                }
            }
        }
    };
}

play_modes! {
    simple {
        BeforeKickOff => b"before_kick_off", "Before the kick-off; time stands still.";
        TimeOver => b"time_over", "The game is over.";
        PlayOn => b"play_on", "Normal play.";
        DropBall => b"drop_ball", "A drop ball.";
        FirstHalfOver => b"first_half_over", "The first half is over.";
        Pause => b"pause", "Paused by the referee.";
        HumanJudge => b"human_judge", "A human referee decides.";
    }
    sided {
        KickOff => b"kick_off", "Kick-off for the side.";
        KickIn => b"kick_in", "Kick-in for the side.";
        FreeKick => b"free_kick", "Free kick for the side.";
        CornerKick => b"corner_kick", "Corner kick for the side.";
        GoalKick => b"goal_kick", "Goal kick for the side.";
        AfterGoal => b"goal", "The side scored (`goal_l`); time stands still.";
        Offside => b"offside", "The side was offside.";
        PenaltyKick => b"penalty_kick", "Penalty kick for the side.";
        FoulCharge => b"foul_charge", "The side charged.";
        FoulPush => b"foul_push", "The side pushed.";
        FoulMultipleAttack => b"foul_multiple_attack", "Multiple attack by the side.";
        FoulBallOut => b"foul_ballout", "The side played the ball out.";
        BackPass => b"back_pass", "Back pass by the side.";
        FreeKickFault => b"free_kick_fault", "Free kick fault of the side.";
        CatchFault => b"catch_fault", "Catch fault of the side's goalie.";
        IndirectFreeKick => b"indirect_free_kick", "Indirect free kick for the side.";
        PenaltySetup => b"penalty_setup", "Penalty shoot-out setup for the side.";
        PenaltyReady => b"penalty_ready", "Penalty ready for the side.";
        PenaltyTaken => b"penalty_taken", "Penalty taken by the side.";
        PenaltyMiss => b"penalty_miss", "The side missed its penalty.";
        PenaltyScore => b"penalty_score", "The side scored its penalty.";
        IllegalDefense => b"illegal_defense", "Illegal defense by the side.";
    }
}

impl PlayMode {
    pub(crate) fn read(c: &mut Cursor<'_>) -> Result<PlayMode, ParseError> {
        const WHAT: &str = "a play mode name";
        let start = c.pos();
        let a = c.atom(WHAT)?;
        PlayMode::from_wire(a).ok_or_else(|| c.err_at(start, WHAT))
    }
}

impl fmt::Display for PlayMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_wire(f)
    }
}

/// A referee card.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Card {
    /// Yellow card.
    Yellow,
    /// Red card.
    Red,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn play_modes_round_trip_their_names() {
        for m in PlayMode::ALL {
            let s = m.to_string();
            assert_eq!(PlayMode::from_wire(s.as_bytes()), Some(*m), "{s}");
        }
        assert_eq!(PlayMode::ALL.len(), 7 + 2 * 22);
        assert_eq!(
            PlayMode::from_wire(b"goal_l"),
            Some(PlayMode::AfterGoal(Side::Left))
        );
        assert_eq!(PlayMode::from_wire(b"goal_l_1"), None);
        assert_eq!(PlayMode::from_wire(b"_l"), None);
    }

    #[test]
    fn team_names_follow_the_server_rule() {
        assert!(TeamName::new("Helios-2024_b+").is_some());
        assert!(TeamName::new("").is_none());
        assert!(TeamName::new("a b").is_none());
        assert!(TeamName::new("SixteenCharsLong").is_none());
        assert_eq!(
            TeamName::new("Opp").map(|t| t.to_string()),
            Some("Opp".into())
        );
    }
}
