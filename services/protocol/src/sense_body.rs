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
        // The server writes one layout (v19's, or v15's without its two v18 sections): read
        // that in one pass; anything else (a section a newer server added, other spacing, an
        // error) goes the general way below, which also words the errors.
        if let Some((sb, end)) = fast::read_body(c.buf(), c.pos()) {
            c.set_pos(end);
            return Ok(sb);
        }
        SenseBody::read_body_general(c)
    }

    /// [`SenseBody::read_body`] without the fast path (the tests compare the two).
    fn read_body_general(c: &mut Cursor<'_>) -> Result<SenseBody, ParseError> {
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

/// The server's own `sense_body` layout, read by matching its literal text and scanning its
/// numbers in one pass (a match parses one every cycle; the general reader took ~8,000
/// instructions per message, a fifth of a cycle). `None` whenever the input departs from the
/// layout in any way, so that the general reader decides.
mod fast {
    use super::{Card, SenseBody, Side, Unum, ViewQuality, ViewWidth};
    use crate::lexer::{is_delim, scan_number};

    struct Scan<'a> {
        buf: &'a [u8],
        i: usize,
    }

    impl Scan<'_> {
        /// The literal `l` next (a fixed-size compare: no `memcmp` call per literal).
        #[inline]
        fn lit<const N: usize>(&mut self, l: &[u8; N]) -> Option<()> {
            let end = self.i.checked_add(N)?;
            let next: &[u8; N] = self.buf.get(self.i..end)?.try_into().ok()?;
            (next == l).then(|| self.i = end)
        }

        #[inline]
        fn try_lit<const N: usize>(&mut self, l: &[u8; N]) -> bool {
            self.lit(l).is_some()
        }

        #[inline]
        fn num(&mut self) -> Option<f64> {
            let (v, end) = scan_number(self.buf, self.i)?;
            self.i = end;
            Some(v)
        }

        /// Digits that fit `u32`, followed by a delimiter (as the general reader's atom).
        #[inline]
        fn uint(&mut self) -> Option<u32> {
            let start = self.i;
            let mut v: u64 = 0;
            while let Some(&b) = self.buf.get(self.i) {
                if !b.is_ascii_digit() {
                    break;
                }
                v = v * 10 + u64::from(b - b'0');
                self.i += 1;
                if self.i - start > 10 {
                    return None;
                }
            }
            if self.i == start || self.buf.get(self.i).is_some_and(|&b| !is_delim(b)) {
                return None;
            }
            u32::try_from(v).ok()
        }
    }

    /// Reads from `at` (just after the head word) to the closing `)`; returns the message
    /// and the offset after it.
    pub(super) fn read_body(buf: &[u8], at: usize) -> Option<(SenseBody, usize)> {
        let mut s = Scan { buf, i: at };
        let mut sb = SenseBody::default();
        s.lit(b" ")?;
        sb.cycle = s.uint()?;
        s.lit(b" (view_mode ")?;
        sb.view_quality = if s.try_lit(b"high ") {
            ViewQuality::High
        } else {
            s.lit(b"low ")?;
            ViewQuality::Low
        };
        sb.view_width = if s.try_lit(b"normal)") {
            ViewWidth::Normal
        } else if s.try_lit(b"narrow)") {
            ViewWidth::Narrow
        } else {
            s.lit(b"wide)")?;
            ViewWidth::Wide
        };
        s.lit(b" (stamina ")?;
        sb.stamina = s.num()?;
        s.lit(b" ")?;
        sb.effort = s.num()?;
        if s.try_lit(b" ") {
            sb.stamina_capacity = Some(s.num()?);
        }
        s.lit(b") (speed ")?;
        sb.speed_m_per_cycle = s.num()?;
        s.lit(b" ")?;
        sb.speed_dir_deg = s.num()?;
        s.lit(b") (head_angle ")?;
        sb.head_angle_deg = s.num()?;
        let k = &mut sb.counts;
        s.lit(b") (kick ")?;
        k.kick = s.uint()?;
        s.lit(b") (dash ")?;
        k.dash = s.uint()?;
        s.lit(b") (turn ")?;
        k.turn = s.uint()?;
        s.lit(b") (say ")?;
        k.say = s.uint()?;
        s.lit(b") (turn_neck ")?;
        k.turn_neck = s.uint()?;
        s.lit(b") (catch ")?;
        k.catch = s.uint()?;
        s.lit(b") (move ")?;
        k.moves = s.uint()?;
        s.lit(b") (change_view ")?;
        k.change_view = s.uint()?;
        s.lit(b")")?;
        if s.try_lit(b" (change_focus ") {
            k.change_focus = Some(s.uint()?);
            s.lit(b")")?;
        }
        let a = &mut sb.arm;
        s.lit(b" (arm (movable ")?;
        a.movable_cycles = s.uint()?;
        s.lit(b") (expires ")?;
        a.expires_cycles = s.uint()?;
        s.lit(b") (target ")?;
        a.target_dist_m = s.num()?;
        s.lit(b" ")?;
        a.target_dir_deg = s.num()?;
        s.lit(b") (count ")?;
        a.count = s.uint()?;
        s.lit(b")) (focus (target ")?;
        if !s.try_lit(b"none") {
            let side = if s.try_lit(b"l ") {
                Side::Left
            } else {
                s.lit(b"r ")?;
                Side::Right
            };
            sb.focus.target = Some((side, Unum::new(s.uint()?)?));
        }
        s.lit(b") (count ")?;
        sb.focus.count = s.uint()?;
        s.lit(b")) (tackle (expires ")?;
        sb.tackle.expires_cycles = s.uint()?;
        s.lit(b") (count ")?;
        sb.tackle.count = s.uint()?;
        s.lit(b")) (collision")?;
        if !s.try_lit(b" none") {
            let c = &mut sb.collision;
            c.ball = s.try_lit(b" (ball)");
            c.player = s.try_lit(b" (player)");
            c.post = s.try_lit(b" (post)");
            if !(c.ball || c.player || c.post) {
                return None;
            }
        }
        s.lit(b") (foul (charged ")?;
        sb.foul.charged_cycles = s.uint()?;
        s.lit(b") (card ")?;
        sb.foul.card = if s.try_lit(b"none") {
            None
        } else if s.try_lit(b"yellow") {
            Some(Card::Yellow)
        } else {
            s.lit(b"red")?;
            Some(Card::Red)
        };
        s.lit(b"))")?;
        if s.try_lit(b" (focus_point ") {
            let dist_m = s.num()?;
            s.lit(b" ")?;
            let dir_deg = s.num()?;
            s.lit(b")")?;
            sb.focus_point = Some(super::FocusPoint { dist_m, dir_deg });
        }
        s.lit(b")")?;
        Some((sb, s.i))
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

    /// The fast path and the general reader give the same message, or the fast path stands
    /// aside: on the server's layouts, every variant of its optional parts, and departures.
    fn check_fast_agrees(text: &str, fast_reads_it: bool) {
        let head = "(sense_body";
        let mut c = Cursor::new(text.as_bytes());
        c.open("(").unwrap();
        c.keyword(b"sense_body", "sense_body").unwrap();
        let general = SenseBody::read_body_general(&mut c);
        let fast = fast::read_body(text.as_bytes(), head.len());
        match (&fast, &general) {
            (Some((f, end)), Ok(g)) => {
                assert_eq!(f, g, "{text}");
                assert_eq!(*end, c.pos(), "{text}");
            }
            (None, _) => {}
            (Some(_), Err(e)) => {
                panic!("fast path read what the general one refuses ({e}): {text}")
            }
        }
        assert_eq!(fast.is_some(), fast_reads_it, "{text}");
        assert_eq!(
            SenseBody::parse(text.as_bytes()).ok(),
            general.ok(),
            "{text}"
        );
    }

    #[test]
    fn the_fast_path_reads_the_servers_layouts_as_the_general_reader_does() {
        let v19 = "(sense_body 13 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 -3) (head_angle 0) (kick 0) (dash 1) (turn 7) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) (change_focus 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) (tackle (expires 0) (count 0)) (collision none) (foul (charged 0) (card none)) (focus_point 0 0))";
        check_fast_agrees(v19, true);
        let v15 = "(sense_body 0 (view_mode low wide) (stamina 8000 1) (speed 1.5 90) (head_angle -45) (kick 4294967295) (dash 1) (turn 7) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) (arm (movable 3) (expires 2) (target 12.5 -30) (count 1)) (focus (target r 11) (count 2)) (tackle (expires 1) (count 9)) (collision (ball) (post)) (foul (charged 5) (card yellow)))";
        check_fast_agrees(v15, true);
        for (from, to) in [
            ("high normal", "low narrow"),
            ("(collision none)", "(collision (player))"),
            ("(collision none)", "(collision (ball) (player) (post))"),
            ("(card none)", "(card red)"),
            ("(target none)", "(target l 1)"),
            ("(focus_point 0 0)", "(focus_point 40.5 -12)"),
        ] {
            check_fast_agrees(&v19.replacen(from, to, 1), true);
        }
        // Departures: the general reader decides (reads or refuses them).
        for (from, to) in [
            ("(kick 0)", "(kick 4294967296)"),
            ("(kick 0)", "(kick  0)"),
            ("(speed 0.24", "(speed 2.4e-1"),
            ("(collision none)", "(collision)"),
            ("(collision none)", "(collision (post) (ball))"),
            ("(target none)", "(target l 12)"),
            ("(head_angle 0)", "(head_angle 0) (new_thing 1)"),
            ("(card none)", "(card blue)"),
            ("(turn 7)", "(turn x)"),
            ("(focus_point 0 0))", "(focus_point 0 0)"),
        ] {
            check_fast_agrees(&v19.replacen(from, to, 1), false);
        }
        check_fast_agrees(&format!("{v19}\0"), true);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]

        /// Every message the server's layout can carry reads the same both ways.
        #[test]
        fn the_fast_path_agrees_on_any_message_in_the_servers_layout(
            counts in proptest::collection::vec(proptest::prelude::any::<u32>(), 16),
            nums in proptest::collection::vec(-100_000_000i64..100_000_000, 9),
            flags in proptest::collection::vec(proptest::prelude::any::<bool>(), 9),
            unum in 1u32..=11, card in 0u8..3, width in 0u8..3, scale in 0u32..6,
        ) {
            let n = |k: usize| nums[k] as f64 / 10f64.powi(scale as i32);
            let sb = SenseBody {
                cycle: counts[0],
                view_quality: if flags[0] { ViewQuality::High } else { ViewQuality::Low },
                view_width: [ViewWidth::Narrow, ViewWidth::Normal, ViewWidth::Wide][usize::from(width)],
                stamina: n(0),
                effort: n(1),
                stamina_capacity: flags[1].then(|| n(2)),
                speed_m_per_cycle: n(3),
                speed_dir_deg: n(4),
                head_angle_deg: n(5),
                counts: CommandCounts {
                    kick: counts[1], dash: counts[2], turn: counts[3], say: counts[4],
                    turn_neck: counts[5], catch: counts[6], moves: counts[7],
                    change_view: counts[8], change_focus: flags[2].then_some(counts[9]),
                },
                arm: ArmState {
                    movable_cycles: counts[10], expires_cycles: counts[11],
                    target_dist_m: n(6), target_dir_deg: n(7), count: counts[12],
                },
                focus: AttentionState {
                    target: flags[3].then(|| (if flags[4] { Side::Left } else { Side::Right }, Unum::new(unum).unwrap())),
                    count: counts[13],
                },
                tackle: TackleState { expires_cycles: counts[14], count: counts[15] },
                collision: Collisions { ball: flags[5], player: flags[6], post: flags[7] },
                foul: FoulState {
                    charged_cycles: counts[0] / 3,
                    card: [None, Some(Card::Yellow), Some(Card::Red)][usize::from(card)],
                },
                focus_point: flags[8].then(|| FocusPoint { dist_m: n(8), dir_deg: n(0) }),
            };
            let text = sb.to_string();
            // Numbers the codec writes in exponent form are the general reader's.
            let plain = (0..9).all(|k| !Num(n(k)).to_string().contains('e'));
            check_fast_agrees(&text, plain);
            if plain {
                proptest::prop_assert_eq!(SenseBody::parse(text.as_bytes()).ok(), Some(sb));
            }
        }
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
