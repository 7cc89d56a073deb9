//! The audio message `(hear ...)`: referee announcements (play modes and events), own and
//! other players' says, online coaches and the trainer (reference §8).

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use crate::types::{Card, PlayMode, SayText, Side, Unum};
use std::fmt;

/// A `hear` message.
#[derive(Debug, Clone, PartialEq)]
pub struct Hear {
    /// Simulation cycle.
    pub cycle: u32,
    /// Who spoke.
    pub sender: Speaker,
    /// What was said.
    pub message: Heard,
    /// Word order of the message (players and trainers get different ones).
    pub layout: HearLayout,
}

/// Word order of a `hear`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HearLayout {
    /// `(hear TIME SENDER ...)`, what players get.
    TimeFirst,
    /// `(hear referee TIME ...)`, what the trainer gets for referee messages.
    SenderFirst,
}

/// Who spoke.
#[derive(Debug, Clone, PartialEq)]
pub enum Speaker {
    /// The referee, or the trainer (it speaks with the referee's name).
    Referee,
    /// The listening player itself.
    Myself,
    /// An online coach (`online_coach_left` / `online_coach_right`).
    OnlineCoach(Side),
    /// A teammate: `(hear TIME DIR our UNUM "msg")`, or `(hear TIME our UNUM)` when out of
    /// earshot for the full text (`dir_deg` then `None`).
    Teammate {
        /// Direction to the speaker relative to the head.
        dir_deg: Option<f64>,
        /// The speaker's number.
        unum: Unum,
    },
    /// An opponent: `(hear TIME DIR opp "msg")` or the short `(hear TIME opp)`.
    Opponent {
        /// Direction to the speaker relative to the head.
        dir_deg: Option<f64>,
    },
    /// A player of unspecified team (old protocol `(hear TIME DIR msg)`).
    Direction {
        /// Direction to the speaker relative to the head.
        dir_deg: f64,
    },
    /// Any other sender, verbatim: what the trainer hears with `(ear on)` names the player
    /// (e.g. `(p "Team" 3)`), and newer servers may add speakers.
    Other(String),
}

/// The content of a `hear`.
#[derive(Debug, Clone, PartialEq)]
pub enum Heard {
    /// A referee announcement (an unquoted word from the referee).
    Referee(RefereeMessage),
    /// A quoted text.
    Text(SayText),
    /// Anything else, verbatim: an unquoted word that is no known referee message, or a
    /// coach-language expression such as `(freeform "...")`.
    Raw(String),
    /// Nothing (the short teammate/opponent forms).
    Nothing,
}

/// What the referee announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefereeMessage {
    /// A new play mode (`play_on`, `kick_in_r`, ...).
    PlayMode(PlayMode),
    /// A goal, with the scoring side's new score (`goal_l_1`).
    Goal {
        /// The scoring side.
        side: Side,
        /// Its score after the goal.
        score: u32,
    },
    /// A card (`yellow_card_l_5`, `red_card_r_3`).
    Card {
        /// The player's side.
        side: Side,
        /// The player.
        unum: Unum,
        /// Which card.
        card: Card,
    },
    /// The goalie of a side caught the ball (`goalie_catch_ball_l`).
    GoalieCatchBall(Side),
    /// A foul by a side (`foul_l`).
    Foul(Side),
    /// `half_time`.
    HalfTime,
    /// `time_up`.
    TimeUp,
    /// `time_up_without_a_team`.
    TimeUpWithoutATeam,
    /// `time_extended`.
    TimeExtended,
}

impl RefereeMessage {
    /// Parses a referee word.
    pub fn from_wire(word: &[u8]) -> Option<RefereeMessage> {
        if let Some(m) = PlayMode::from_wire(word) {
            return Some(RefereeMessage::PlayMode(m));
        }
        match word {
            b"half_time" => return Some(RefereeMessage::HalfTime),
            b"time_up" => return Some(RefereeMessage::TimeUp),
            b"time_up_without_a_team" => return Some(RefereeMessage::TimeUpWithoutATeam),
            b"time_extended" => return Some(RefereeMessage::TimeExtended),
            _ => {}
        }
        let text = std::str::from_utf8(word).ok()?;
        let side_of = |s: &str| Side::from_letter(s.as_bytes());
        if let Some(rest) = text.strip_prefix("goal_") {
            let (side, score) = rest.split_once('_')?;
            return Some(RefereeMessage::Goal {
                side: side_of(side)?,
                score: crate::lexer::parse_u32(score.as_bytes())?,
            });
        }
        for (prefix, card) in [("yellow_card_", Card::Yellow), ("red_card_", Card::Red)] {
            if let Some(rest) = text.strip_prefix(prefix) {
                let (side, unum) = rest.split_once('_')?;
                return Some(RefereeMessage::Card {
                    side: side_of(side)?,
                    unum: Unum::new(crate::lexer::parse_u32(unum.as_bytes())?)?,
                    card,
                });
            }
        }
        if let Some(side) = text.strip_prefix("goalie_catch_ball_") {
            return Some(RefereeMessage::GoalieCatchBall(side_of(side)?));
        }
        if let Some(side) = text.strip_prefix("foul_") {
            return Some(RefereeMessage::Foul(side_of(side)?));
        }
        None
    }
}

impl fmt::Display for RefereeMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RefereeMessage::PlayMode(m) => write!(f, "{m}"),
            RefereeMessage::Goal { side, score } => write!(f, "goal_{side}_{score}"),
            RefereeMessage::Card { side, unum, card } => {
                let c = match card {
                    Card::Yellow => "yellow",
                    Card::Red => "red",
                };
                write!(f, "{c}_card_{side}_{unum}")
            }
            RefereeMessage::GoalieCatchBall(s) => write!(f, "goalie_catch_ball_{s}"),
            RefereeMessage::Foul(s) => write!(f, "foul_{s}"),
            RefereeMessage::HalfTime => f.write_str("half_time"),
            RefereeMessage::TimeUp => f.write_str("time_up"),
            RefereeMessage::TimeUpWithoutATeam => f.write_str("time_up_without_a_team"),
            RefereeMessage::TimeExtended => f.write_str("time_extended"),
        }
    }
}

fn read_content(c: &mut Cursor<'_>, referee: bool) -> Result<Heard, ParseError> {
    const WHAT: &str = "a quoted text, a word or an expression";
    if c.at_quote() {
        let start = c.pos();
        let q = c.quoted(WHAT)?;
        let text = SayText::from_bytes(q).ok_or_else(|| c.err_at(start, "printable text"))?;
        c.close("`)` after the heard text")?;
        return Ok(Heard::Text(text));
    }
    if referee && c.at_atom() {
        let save = c.clone();
        let a = c.atom(WHAT)?;
        if c.peek() == Some(b')') {
            if let Some(m) = RefereeMessage::from_wire(a) {
                c.close("`)`")?;
                return Ok(Heard::Referee(m));
            }
        }
        *c = save;
    }
    let raw = c.rest_until_close(WHAT)?;
    if raw.is_empty() {
        return Ok(Heard::Nothing);
    }
    Ok(Heard::Raw(String::from_utf8_lossy(raw).into_owned()))
}

impl Hear {
    /// Parses a `(hear ...)` message.
    pub fn parse(input: &[u8]) -> Result<Hear, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(hear`")?;
        c.keyword(b"hear", "`hear`")?;
        let h = Hear::read_body(&mut c)?;
        c.finish()?;
        Ok(h)
    }

    pub(crate) fn read_body(c: &mut Cursor<'_>) -> Result<Hear, ParseError> {
        const SENDER: &str =
            "a sender: a direction, `referee`, `self` or `online_coach_left|right`";
        if c.try_keyword(b"referee") {
            let cycle = c.uint("a cycle number")?;
            let message = read_content(c, true)?;
            return Ok(Hear {
                cycle,
                sender: Speaker::Referee,
                message,
                layout: HearLayout::SenderFirst,
            });
        }
        let cycle = c.uint("a cycle number")?;
        c.skip_ws();
        let start = c.pos();
        let (sender, referee) = if c.peek() == Some(b'(') {
            c.skip_element(SENDER)?;
            let raw = c.slice(start, c.pos());
            (
                Speaker::Other(String::from_utf8_lossy(raw).into_owned()),
                false,
            )
        } else if let Some(dir_deg) = c.try_number() {
            if c.try_keyword(b"our") {
                (
                    Speaker::Teammate {
                        dir_deg: Some(dir_deg),
                        unum: Unum::read(c)?,
                    },
                    false,
                )
            } else if c.try_keyword(b"opp") {
                (
                    Speaker::Opponent {
                        dir_deg: Some(dir_deg),
                    },
                    false,
                )
            } else {
                (Speaker::Direction { dir_deg }, false)
            }
        } else {
            match c.atom(SENDER)? {
                b"referee" => (Speaker::Referee, true),
                b"self" => (Speaker::Myself, false),
                b"online_coach_left" => (Speaker::OnlineCoach(Side::Left), false),
                b"online_coach_right" => (Speaker::OnlineCoach(Side::Right), false),
                b"our" => (
                    Speaker::Teammate {
                        dir_deg: None,
                        unum: Unum::read(c)?,
                    },
                    false,
                ),
                b"opp" => (Speaker::Opponent { dir_deg: None }, false),
                other => (
                    Speaker::Other(String::from_utf8_lossy(other).into_owned()),
                    false,
                ),
            }
        };
        let message = read_content(c, referee)?;
        Ok(Hear {
            cycle,
            sender,
            message,
            layout: HearLayout::TimeFirst,
        })
    }
}

impl fmt::Display for Hear {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("(hear ")?;
        match (self.layout, &self.sender) {
            (HearLayout::SenderFirst, _) => write!(f, "referee {}", self.cycle)?,
            (HearLayout::TimeFirst, s) => {
                write!(f, "{} ", self.cycle)?;
                match s {
                    Speaker::Referee => f.write_str("referee")?,
                    Speaker::Myself => f.write_str("self")?,
                    Speaker::OnlineCoach(Side::Left) => f.write_str("online_coach_left")?,
                    Speaker::OnlineCoach(Side::Right) => f.write_str("online_coach_right")?,
                    Speaker::Teammate { dir_deg, unum } => {
                        if let Some(d) = dir_deg {
                            write!(f, "{} ", Num(*d))?;
                        }
                        write!(f, "our {unum}")?;
                    }
                    Speaker::Opponent { dir_deg } => {
                        if let Some(d) = dir_deg {
                            write!(f, "{} ", Num(*d))?;
                        }
                        f.write_str("opp")?;
                    }
                    Speaker::Direction { dir_deg } => write!(f, "{}", Num(*dir_deg))?,
                    Speaker::Other(name) => f.write_str(name)?,
                }
            }
        }
        match &self.message {
            Heard::Referee(m) => write!(f, " {m})"),
            Heard::Text(t) => write!(f, " \"{t}\")"),
            Heard::Raw(r) => write!(f, " {r})"),
            Heard::Nothing => f.write_str(")"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str, sender: Speaker, message: Heard) {
        let h = Hear::parse(text.as_bytes()).unwrap();
        assert_eq!(h.sender, sender, "{text}");
        assert_eq!(h.message, message, "{text}");
        assert_eq!(h.to_string(), text);
    }

    #[test]
    fn every_speaker_form_parses() {
        check(
            "(hear 0 referee play_on)",
            Speaker::Referee,
            Heard::Referee(RefereeMessage::PlayMode(PlayMode::PlayOn)),
        );
        check(
            "(hear referee 12 free_kick_l)",
            Speaker::Referee,
            Heard::Referee(RefereeMessage::PlayMode(PlayMode::FreeKick(Side::Left))),
        );
        check(
            "(hear 5 referee goal_r_2)",
            Speaker::Referee,
            Heard::Referee(RefereeMessage::Goal {
                side: Side::Right,
                score: 2,
            }),
        );
        check(
            "(hear 5 referee yellow_card_l_4)",
            Speaker::Referee,
            Heard::Referee(RefereeMessage::Card {
                side: Side::Left,
                unum: Unum::new(4).unwrap(),
                card: Card::Yellow,
            }),
        );
        check(
            "(hear 7 referee \"go left\")",
            Speaker::Referee,
            Heard::Text(SayText::new("go left").unwrap()),
        );
        check(
            "(hear 7 self \"hi\")",
            Speaker::Myself,
            Heard::Text(SayText::new("hi").unwrap()),
        );
        check(
            "(hear 9 -30 our 3 \"pass\")",
            Speaker::Teammate {
                dir_deg: Some(-30.0),
                unum: Unum::new(3).unwrap(),
            },
            Heard::Text(SayText::new("pass").unwrap()),
        );
        check(
            "(hear 9 45 opp \"x\")",
            Speaker::Opponent {
                dir_deg: Some(45.0),
            },
            Heard::Text(SayText::new("x").unwrap()),
        );
        check(
            "(hear 9 our 3)",
            Speaker::Teammate {
                dir_deg: None,
                unum: Unum::new(3).unwrap(),
            },
            Heard::Nothing,
        );
        check(
            "(hear 9 online_coach_right (freeform \"hold\"))",
            Speaker::OnlineCoach(Side::Right),
            Heard::Raw("(freeform \"hold\")".into()),
        );
        check(
            "(hear 4 (p \"Team\" 3) \"pass\")",
            Speaker::Other("(p \"Team\" 3)".into()),
            Heard::Text(SayText::new("pass").unwrap()),
        );
        check(
            "(hear 3 referee penalty_onfield_l)",
            Speaker::Referee,
            Heard::Raw("penalty_onfield_l".into()),
        );
    }
}
