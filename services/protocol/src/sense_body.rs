//! The body sensor message `(sense_body TIME ...)` in its v14..v17 (e.g. 15) and v18+
//! (e.g. 19, adds `change_focus` and `focus_point`) forms (reference §7).

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use crate::types::{Card, Side, Unum, ViewQuality, ViewWidth};
use std::fmt;

/// A `sense_body` message. Unknown sections are skipped (forward compatibility); missing
/// sections keep their [`Default`] value.
#[derive(Debug, Clone, PartialEq)]
pub struct SenseBody {
    /// Simulation cycle.
    pub cycle: u32,
    /// View quality.
    pub view_quality: ViewQuality,
    /// View width.
    pub view_width: ViewWidth,
    /// Stamina (0..=8000 by default).
    pub stamina: f64,
    /// Effort factor.
    pub effort: f64,
    /// Remaining stamina capacity of the half (v13+).
    pub stamina_capacity: Option<f64>,
    /// Own speed after decay, quantised to 0.01.
    pub speed_m_per_cycle: f64,
    /// Direction of the own velocity relative to the head, truncated to whole degrees.
    pub speed_dir_deg: f64,
    /// Neck angle relative to the body, truncated to whole degrees.
    pub head_angle_deg: f64,
    /// Cumulative counts of executed commands.
    pub counts: CommandCounts,
    /// Pointing arm state.
    pub arm: ArmState,
    /// `attentionto` state.
    pub focus: AttentionState,
    /// Tackle freeze state.
    pub tackle: TackleState,
    /// Collisions of the last step.
    pub collision: Collisions,
    /// Foul state.
    pub foul: FoulState,
    /// v18+ focus point of the distance quantisation.
    pub focus_point: Option<FocusPoint>,
}

impl Default for SenseBody {
    fn default() -> Self {
        SenseBody {
            cycle: 0,
            view_quality: ViewQuality::High,
            view_width: ViewWidth::Normal,
            stamina: 0.0,
            effort: 0.0,
            stamina_capacity: None,
            speed_m_per_cycle: 0.0,
            speed_dir_deg: 0.0,
            head_angle_deg: 0.0,
            counts: CommandCounts::default(),
            arm: ArmState::default(),
            focus: AttentionState::default(),
            tackle: TackleState::default(),
            collision: Collisions::default(),
            foul: FoulState::default(),
            focus_point: None,
        }
    }
}

/// Cumulative numbers of executed commands since connecting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandCounts {
    /// Kicks that accelerated the ball.
    pub kick: u32,
    /// Dashes processed.
    pub dash: u32,
    /// Turns processed.
    pub turn: u32,
    /// Says.
    pub say: u32,
    /// Neck turns.
    pub turn_neck: u32,
    /// Legal catch attempts.
    pub catch: u32,
    /// Moves.
    pub moves: u32,
    /// View changes.
    pub change_view: u32,
    /// Focus changes (v18+ only).
    pub change_focus: Option<u32>,
}

/// The pointing arm (`pointto`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmState {
    /// Cycles until the arm can be moved again.
    pub movable_cycles: u32,
    /// Cycles until pointing expires.
    pub expires_cycles: u32,
    /// Distance of the pointed-at target.
    pub target_dist_m: f64,
    /// Direction of the pointed-at target.
    pub target_dir_deg: f64,
    /// Number of `pointto` commands.
    pub count: u32,
}

/// `attentionto` state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AttentionState {
    /// The player listened to, `None` for `(target none)`.
    pub target: Option<(Side, Unum)>,
    /// Number of `attentionto` commands.
    pub count: u32,
}

/// Tackle state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TackleState {
    /// Cycles until the tackle freeze ends.
    pub expires_cycles: u32,
    /// Number of tackles.
    pub count: u32,
}

/// Collisions in the last step (`(collision none)` when all are false).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Collisions {
    /// Collided with the ball.
    pub ball: bool,
    /// Collided with a player.
    pub player: bool,
    /// Collided with a goal post.
    pub post: bool,
}

/// Foul state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FoulState {
    /// Cycles the player stays frozen after being charged with a foul.
    pub charged_cycles: u32,
    /// Card received, `None` for `(card none)`.
    pub card: Option<Card>,
}

/// The v18+ focus point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FocusPoint {
    /// Distance of the focus point from the player.
    pub dist_m: f64,
    /// Direction of the focus point relative to the head.
    pub dir_deg: f64,
}

/// Reads `(name VALUE)` where VALUE is one unsigned integer.
fn sub_uint(c: &mut Cursor<'_>, word: &[u8], what: &'static str) -> Result<u32, ParseError> {
    c.open(what)?;
    c.keyword(word, what)?;
    let v = c.uint("a non-negative integer")?;
    c.close("`)`")?;
    Ok(v)
}

impl SenseBody {
    /// Parses a `(sense_body ...)` message.
    pub fn parse(input: &[u8]) -> Result<SenseBody, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(sense_body`")?;
        c.keyword(b"sense_body", "`sense_body`")?;
        let sb = SenseBody::read_body(&mut c)?;
        c.finish()?;
        Ok(sb)
    }

    pub(crate) fn read_body(c: &mut Cursor<'_>) -> Result<SenseBody, ParseError> {
        let mut sb = SenseBody {
            cycle: c.uint("a cycle number")?,
            ..SenseBody::default()
        };
        while !c.try_close() {
            c.open("`(` of a sense_body section or `)`")?;
            let start = c.pos();
            let word = c.atom("a sense_body section name")?;
            match word {
                b"view_mode" => {
                    sb.view_quality = ViewQuality::read(c)?;
                    sb.view_width = ViewWidth::read(c)?;
                }
                b"stamina" => {
                    sb.stamina = c.number("stamina")?;
                    sb.effort = c.number("effort")?;
                    sb.stamina_capacity = c.try_number();
                }
                b"speed" => {
                    sb.speed_m_per_cycle = c.number("speed")?;
                    sb.speed_dir_deg = c.number("speed direction")?;
                }
                b"head_angle" => sb.head_angle_deg = c.number("head angle")?,
                b"kick" => sb.counts.kick = c.uint("a count")?,
                b"dash" => sb.counts.dash = c.uint("a count")?,
                b"turn" => sb.counts.turn = c.uint("a count")?,
                b"say" => sb.counts.say = c.uint("a count")?,
                b"turn_neck" => sb.counts.turn_neck = c.uint("a count")?,
                b"catch" => sb.counts.catch = c.uint("a count")?,
                b"move" => sb.counts.moves = c.uint("a count")?,
                b"change_view" => sb.counts.change_view = c.uint("a count")?,
                b"change_focus" => sb.counts.change_focus = Some(c.uint("a count")?),
                b"arm" => {
                    sb.arm.movable_cycles = sub_uint(c, b"movable", "`(movable N)`")?;
                    sb.arm.expires_cycles = sub_uint(c, b"expires", "`(expires N)`")?;
                    c.open("`(target DIST DIR)`")?;
                    c.keyword(b"target", "`target`")?;
                    sb.arm.target_dist_m = c.number("a target distance")?;
                    sb.arm.target_dir_deg = c.number("a target direction")?;
                    c.close("`)`")?;
                    sb.arm.count = sub_uint(c, b"count", "`(count N)`")?;
                }
                b"focus" => {
                    c.open("`(target ...)`")?;
                    c.keyword(b"target", "`target`")?;
                    if c.try_keyword(b"none") {
                        sb.focus.target = None;
                    } else {
                        let side = Side::read(c)?;
                        sb.focus.target = Some((side, Unum::read(c)?));
                    }
                    c.close("`)`")?;
                    sb.focus.count = sub_uint(c, b"count", "`(count N)`")?;
                }
                b"tackle" => {
                    sb.tackle.expires_cycles = sub_uint(c, b"expires", "`(expires N)`")?;
                    sb.tackle.count = sub_uint(c, b"count", "`(count N)`")?;
                }
                b"collision" => {
                    sb.collision = Collisions::default();
                    if !c.try_keyword(b"none") {
                        while c.try_open() {
                            let s = c.pos();
                            match c.atom("`ball`, `player` or `post`")? {
                                b"ball" => sb.collision.ball = true,
                                b"player" => sb.collision.player = true,
                                b"post" => sb.collision.post = true,
                                _ => return Err(c.err_at(s, "`ball`, `player` or `post`")),
                            }
                            c.close("`)`")?;
                        }
                    }
                }
                b"foul" => {
                    sb.foul.charged_cycles = sub_uint(c, b"charged", "`(charged N)`")?;
                    c.open("`(card ...)`")?;
                    c.keyword(b"card", "`card`")?;
                    let s = c.pos();
                    sb.foul.card = match c.atom("`none`, `yellow` or `red`")? {
                        b"none" => None,
                        b"yellow" => Some(Card::Yellow),
                        b"red" => Some(Card::Red),
                        _ => return Err(c.err_at(s, "`none`, `yellow` or `red`")),
                    };
                    c.close("`)`")?;
                }
                b"focus_point" => {
                    sb.focus_point = Some(FocusPoint {
                        dist_m: c.number("a focus distance")?,
                        dir_deg: c.number("a focus direction")?,
                    });
                }
                _ => {
                    // A section a newer server added: skip it.
                    let _ = start;
                    while !c.at_end() && c.peek() != Some(b')') {
                        c.skip_element("a value")?;
                    }
                }
            }
            c.close("`)` closing a sense_body section")?;
        }
        Ok(sb)
    }
}

impl fmt::Display for SenseBody {
    /// Writes the server's v19 layout (v15 when `change_focus` and `focus_point` are absent).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "(sense_body {} (view_mode {} {}) (stamina {} {}",
            self.cycle,
            self.view_quality.word(),
            self.view_width.word(),
            Num(self.stamina),
            Num(self.effort)
        )?;
        if let Some(cap) = self.stamina_capacity {
            write!(f, " {}", Num(cap))?;
        }
        let k = &self.counts;
        write!(
            f,
            ") (speed {} {}) (head_angle {}) (kick {}) (dash {}) (turn {}) (say {}) (turn_neck {}) (catch {}) (move {}) (change_view {})",
            Num(self.speed_m_per_cycle),
            Num(self.speed_dir_deg),
            Num(self.head_angle_deg),
            k.kick,
            k.dash,
            k.turn,
            k.say,
            k.turn_neck,
            k.catch,
            k.moves,
            k.change_view
        )?;
        if let Some(n) = k.change_focus {
            write!(f, " (change_focus {n})")?;
        }
        let a = &self.arm;
        write!(
            f,
            " (arm (movable {}) (expires {}) (target {} {}) (count {}))",
            a.movable_cycles,
            a.expires_cycles,
            Num(a.target_dist_m),
            Num(a.target_dir_deg),
            a.count
        )?;
        match self.focus.target {
            None => f.write_str(" (focus (target none)")?,
            Some((side, unum)) => write!(f, " (focus (target {side} {unum})")?,
        }
        write!(
            f,
            " (count {})) (tackle (expires {}) (count {})) (collision",
            self.focus.count, self.tackle.expires_cycles, self.tackle.count
        )?;
        let col = &self.collision;
        if !(col.ball || col.player || col.post) {
            f.write_str(" none")?;
        }
        if col.ball {
            f.write_str(" (ball)")?;
        }
        if col.player {
            f.write_str(" (player)")?;
        }
        if col.post {
            f.write_str(" (post)")?;
        }
        let card = match self.foul.card {
            None => "none",
            Some(Card::Yellow) => "yellow",
            Some(Card::Red) => "red",
        };
        write!(
            f,
            ") (foul (charged {}) (card {card}))",
            self.foul.charged_cycles
        )?;
        if let Some(fp) = self.focus_point {
            write!(f, " (focus_point {} {})", Num(fp.dist_m), Num(fp.dir_deg))?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_v19_sample_parses_and_formats_back_byte_for_byte() {
        let text = "(sense_body 13 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 -3) (head_angle 0) (kick 0) (dash 1) (turn 7) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) (change_focus 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) (tackle (expires 0) (count 0)) (collision none) (foul (charged 0) (card none)) (focus_point 0 0))";
        let sb = SenseBody::parse(text.as_bytes()).unwrap();
        assert_eq!(sb.cycle, 13);
        assert_eq!(sb.stamina, 7945.0);
        assert_eq!(sb.stamina_capacity, Some(130555.0));
        assert_eq!(sb.speed_m_per_cycle, 0.24);
        assert_eq!(sb.speed_dir_deg, -3.0);
        assert_eq!(sb.counts.dash, 1);
        assert_eq!(sb.counts.turn, 7);
        assert_eq!(sb.counts.change_focus, Some(0));
        assert_eq!(sb.focus_point, Some(FocusPoint::default()));
        assert_eq!(sb.to_string(), text);
    }

    #[test]
    fn unknown_sections_are_skipped_and_collisions_combine() {
        let sb = SenseBody::parse(
            b"(sense_body 2 (new_thing 1 (x 2) \"y\") (collision (ball) (post)) (focus (target r 7) (count 3)))",
        )
        .unwrap();
        assert!(sb.collision.ball && sb.collision.post && !sb.collision.player);
        assert_eq!(sb.focus.target, Some((Side::Right, Unum::new(7).unwrap())));
        assert_eq!(sb.focus.count, 3);
    }
}
