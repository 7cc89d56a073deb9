//! The player's visual message `(see TIME objects...)`: object names as compact enums and
//! the values the server attaches to each (reference §6.2, grammar in §6.4).

use crate::error::ParseError;
use crate::landmark::{FlagKey, Landmark, Line};
use crate::lexer::{is_delim, Cursor, Num};
use crate::types::{Card, TeamName, Unum};
use std::fmt;

/// A visual message. Relative values are measured from the observer's head direction
/// (body + neck), positive to the observer's right (clockwise on screen).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct See {
    /// Simulation cycle the see belongs to.
    pub cycle: u32,
    /// Objects in the order the server wrote them (landmarks, ball, players, lines).
    pub objects: Vec<SeenObject>,
}

/// One object of a `see`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenObject {
    /// What was seen.
    pub name: ObjectName,
    /// How far, in which direction, and what else the server told.
    pub values: SeenValues,
}

/// Who or what an object of a `see` is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectName {
    /// A flag or goal in the view cone (`(f c t)`, `(g r)`; long names `(flag ...)` too).
    Landmark(Landmark),
    /// The ball in the view cone (`(b)`).
    Ball,
    /// A player in the view cone (`(p ...)`).
    Player(SeenPlayer),
    /// A field line (`(l b)`).
    Line(Line),
    /// A flag outside the cone but within `visible_distance` (`(F)`).
    CloseFlag,
    /// A goal outside the cone but within `visible_distance` (`(G)`).
    CloseGoal,
    /// The ball outside the cone but within `visible_distance` (`(B)`).
    CloseBall,
    /// A player outside the cone but within `visible_distance` (`(P)`).
    ClosePlayer,
}

/// What the server revealed about a seen player's identity. The number is only given with
/// the team, and `goalie` only with the number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeenPlayer {
    /// Team name, hidden far away (never for v18+ clients).
    pub team: Option<TeamName>,
    /// Uniform number, hidden beyond `unum_far_length`.
    pub unum: Option<Unum>,
    /// The player is its team's goalie.
    pub goalie: bool,
}

impl SeenPlayer {
    /// Whether the player is on the team called `own`; `None` when the team was hidden.
    pub fn is_teammate(&self, own: &TeamName) -> Option<bool> {
        self.team.map(|t| t == *own)
    }
}

/// Change information: how the object moves relative to the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenChange {
    /// Radial speed (positive = moving away), m per cycle.
    pub dist_chg_m: f64,
    /// Angular speed, degrees per cycle.
    pub dir_chg_deg: f64,
}

/// Where a seen player faces, relative to the observer's head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenFacing {
    /// The other player's body direction.
    pub body_dir_deg: f64,
    /// The other player's head direction.
    pub head_dir_deg: f64,
}

/// What a seen player is doing this cycle (the `t` / `k` / `f` marker).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeenAction {
    /// Tackling (`t`).
    Tackle,
    /// Kicked this cycle (`k`).
    Kick,
    /// Frozen after a foul (`f`).
    Foul,
}

/// The values of one seen object. The server writes, after the name:
/// `DIR` (low quality), `DIST DIR`, `DIST DIR POINT`, `DIST DIR DCHG DIRCHG`,
/// `DIST DIR DCHG DIRCHG POINT`, `DIST DIR DCHG DIRCHG BODY HEAD`,
/// `DIST DIR DCHG DIRCHG BODY HEAD POINT`, then optionally `t|k|f` and `y|r`.
/// Hence `facing` implies `change`, and everything but `dir_deg` implies `dist_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenValues {
    /// Quantised distance; absent in low quality.
    pub dist_m: Option<f64>,
    /// Direction relative to the head.
    pub dir_deg: f64,
    /// Change information (close objects within 20 m always, dropped with distance).
    pub change: Option<SeenChange>,
    /// Body and head direction of a fully identified player.
    pub facing: Option<SeenFacing>,
    /// Arm direction of a pointing player, relative to the observer's head.
    pub point_dir_deg: Option<f64>,
    /// Tackle / kick / foul marker of a player.
    pub action: Option<SeenAction>,
    /// Card of a player.
    pub card: Option<Card>,
}

impl SeenValues {
    /// Values with only a direction (low quality).
    pub fn dir_only(dir_deg: f64) -> SeenValues {
        SeenValues {
            dist_m: None,
            dir_deg,
            change: None,
            facing: None,
            point_dir_deg: None,
            action: None,
            card: None,
        }
    }

    /// Values with a distance and a direction.
    pub fn at(dist_m: f64, dir_deg: f64) -> SeenValues {
        SeenValues {
            dist_m: Some(dist_m),
            ..SeenValues::dir_only(dir_deg)
        }
    }
}

impl See {
    /// Parses a `(see ...)` message (fast path: no allocation besides the object vector).
    pub fn parse(input: &[u8]) -> Result<See, ParseError> {
        let mut see = See::default();
        see.parse_into(input)?;
        Ok(see)
    }

    /// Parses a `(see ...)` message into `self`, reusing its object vector, so a loop that
    /// parses every see does not allocate once the vector has grown. On error `self` holds
    /// the objects read so far (and possibly a half-filled last one).
    pub fn parse_into(&mut self, input: &[u8]) -> Result<(), ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(see`")?;
        c.keyword(b"see", "`see`")?;
        self.read_body(&mut c)?;
        c.finish()
    }

    /// Reads `TIME objects... )` after the head word.
    pub(crate) fn read_body(&mut self, c: &mut Cursor<'_>) -> Result<(), ParseError> {
        self.read_body_with(c, true)
    }

    /// [`See::read_body`], optionally without the fast path (tests compare the two).
    fn read_body_with(&mut self, c: &mut Cursor<'_>, fast: bool) -> Result<(), ParseError> {
        self.objects.clear();
        self.cycle = c.uint("a cycle number")?;
        loop {
            if c.try_close() {
                return Ok(());
            }
            // Server-formatted objects take the byte-level fast path; anything else (long
            // names, odd spacing, errors) is re-read from the same offset by the general one.
            c.skip_ws();
            let at = c.pos();
            let mut obj = SeenObject {
                name: ObjectName::Ball,
                values: SeenValues::dir_only(0.0),
            };
            if let Some(end) = fast.then(|| fast_object(c.buf(), at, &mut obj)).flatten() {
                self.objects.push(obj);
                c.set_pos(end);
                continue;
            }
            c.open("`(` of a seen object or `)`")?;
            // Filled in place: returning these structs by value through `Result` cost more
            // than the parsing itself (store-forwarding stalls on the copies).
            self.objects.push(SeenObject {
                name: ObjectName::Ball,
                values: SeenValues::dir_only(0.0),
            });
            let Some(slot) = self.objects.last_mut() else {
                return Err(c.err("an object"));
            };
            read_name(c, &mut slot.name)?;
            read_values(c, &mut slot.values)?;
            c.close("`)` after an object's values")?;
        }
    }

    /// The ball if it was seen in the cone.
    pub fn ball(&self) -> Option<&SeenValues> {
        self.objects
            .iter()
            .find(|o| o.name == ObjectName::Ball)
            .map(|o| &o.values)
    }

    /// Seen landmarks with their values.
    pub fn landmarks(&self) -> impl Iterator<Item = (Landmark, &SeenValues)> {
        self.objects.iter().filter_map(|o| match o.name {
            ObjectName::Landmark(l) => Some((l, &o.values)),
            _ => None,
        })
    }

    /// Seen players (in the cone) with their values.
    pub fn players(&self) -> impl Iterator<Item = (&SeenPlayer, &SeenValues)> {
        self.objects.iter().filter_map(|o| match &o.name {
            ObjectName::Player(p) => Some((p, &o.values)),
            _ => None,
        })
    }
}

/// Reads one object exactly as rcssserver writes it, `((NAME) N N ... [t|k|f] [y|r])` with
/// single spaces, starting at its `(`; returns the offset after its `)`, or `None` for any
/// deviation (then the general path parses it, or reports the error).
#[inline]
fn fast_object(buf: &[u8], mut i: usize, out: &mut SeenObject) -> Option<usize> {
    let at = |i: usize| buf.get(i).copied();
    if at(i)? != b'(' || at(i + 1)? != b'(' {
        return None;
    }
    i += 2;
    let kind = at(i)?;
    i += 1;
    out.name = match kind {
        b'f' => {
            let mut key = FlagKey::default();
            while at(i)? == b' ' {
                let start = i + 1;
                i = start;
                while !is_delim(at(i)?) {
                    i += 1;
                }
                if !key.push(&buf[start..i]) {
                    return None;
                }
            }
            ObjectName::Landmark(key.landmark()?)
        }
        b'g' => {
            if at(i)? != b' ' {
                return None;
            }
            let g = Landmark::goal_from_token(buf.get(i + 1..i + 2)?)?;
            i += 2;
            ObjectName::Landmark(g)
        }
        b'b' => ObjectName::Ball,
        b'l' => {
            if at(i)? != b' ' {
                return None;
            }
            let l = Line::from_letter(buf.get(i + 1..i + 2)?)?;
            i += 2;
            ObjectName::Line(l)
        }
        b'p' => {
            let mut p = SeenPlayer {
                team: None,
                unum: None,
                goalie: false,
            };
            if at(i)? == b' ' {
                if at(i + 1)? != b'"' {
                    return None;
                }
                let start = i + 2;
                let len = buf.get(start..)?.iter().position(|&b| b == b'"')?;
                p.team = Some(TeamName::from_bytes(&buf[start..start + len])?);
                i = start + len + 1;
                if at(i)? == b' ' {
                    let start = i + 1;
                    i = start;
                    while at(i)?.is_ascii_digit() {
                        i += 1;
                    }
                    p.unum = Some(Unum::new(crate::lexer::parse_u32(&buf[start..i])?)?);
                    if at(i)? == b' ' {
                        if buf.get(i + 1..i + 7)? != b"goalie" {
                            return None;
                        }
                        p.goalie = true;
                        i += 7;
                    }
                }
            }
            ObjectName::Player(p)
        }
        b'F' => ObjectName::CloseFlag,
        b'G' => ObjectName::CloseGoal,
        b'B' => ObjectName::CloseBall,
        b'P' => ObjectName::ClosePlayer,
        _ => return None,
    };
    if at(i)? != b')' {
        return None;
    }
    i += 1;
    let mut nums = [0.0f64; 7];
    let mut n = 0;
    while at(i)? == b' ' {
        match crate::lexer::scan_number(buf, i + 1) {
            Some((v, end)) if n < 7 => {
                nums[n] = v;
                n += 1;
                i = end;
            }
            Some(_) => return None,
            None => break,
        }
    }
    let v = &mut out.values;
    *v = match n {
        1 => SeenValues::dir_only(nums[0]),
        2..=7 => SeenValues::at(nums[0], nums[1]),
        _ => return None,
    };
    fill_layout(v, &nums, n);
    if at(i)? == b' ' {
        let marker = |b: u8| at(i + 2).is_none_or(is_delim).then_some(b);
        if let Some(action) = match marker(at(i + 1)?) {
            Some(b't') => Some(SeenAction::Tackle),
            Some(b'k') => Some(SeenAction::Kick),
            Some(b'f') => Some(SeenAction::Foul),
            _ => None,
        } {
            v.action = Some(action);
            i += 2;
        }
    }
    if at(i)? == b' ' {
        let marker = |b: u8| at(i + 2).is_none_or(is_delim).then_some(b);
        v.card = match marker(at(i + 1)?) {
            Some(b'y') => Some(Card::Yellow),
            Some(b'r') => Some(Card::Red),
            _ => return None,
        };
        i += 2;
    }
    if at(i)? != b')' {
        return None;
    }
    Some(i + 1)
}

/// Distributes numbers 3.. of an object over its fields by count (see [`SeenValues`]).
#[inline]
fn fill_layout(v: &mut SeenValues, nums: &[f64; 7], n: usize) {
    let change = |i: usize| SeenChange {
        dist_chg_m: nums[i],
        dir_chg_deg: nums[i + 1],
    };
    let facing = |i: usize| SeenFacing {
        body_dir_deg: nums[i],
        head_dir_deg: nums[i + 1],
    };
    match n {
        3 => v.point_dir_deg = Some(nums[2]),
        4 => v.change = Some(change(2)),
        5 => {
            v.change = Some(change(2));
            v.point_dir_deg = Some(nums[4]);
        }
        6 => {
            v.change = Some(change(2));
            v.facing = Some(facing(4));
        }
        7 => {
            v.change = Some(change(2));
            v.facing = Some(facing(4));
            v.point_dir_deg = Some(nums[6]);
        }
        _ => {}
    }
}

#[inline]
fn read_name(c: &mut Cursor<'_>, out: &mut ObjectName) -> Result<(), ParseError> {
    const WHAT: &str = "an object name (f, g, b, p, l, F, G, B, P)";
    c.open("`(` of an object name")?;
    let start = c.pos();
    let head = c.atom(WHAT)?;
    let name = match head {
        b"f" | b"flag" => {
            let mut key = FlagKey::default();
            while c.at_atom() {
                let tok = c.atom("a flag name part")?;
                if !key.push(tok) {
                    return Err(c.err_at(start, "a known flag name"));
                }
            }
            let flag = key
                .landmark()
                .ok_or_else(|| c.err_at(start, "a known flag name"))?;
            ObjectName::Landmark(flag)
        }
        b"g" | b"goal" => {
            let side = c.atom("a goal side `l` or `r`")?;
            let goal = Landmark::goal_from_token(side)
                .ok_or_else(|| c.err_at(start, "`(g l)` or `(g r)`"))?;
            ObjectName::Landmark(goal)
        }
        b"b" | b"ball" => ObjectName::Ball,
        b"l" | b"line" => {
            let s = c.pos();
            let side = c.atom("a line `l`, `r`, `t` or `b`")?;
            ObjectName::Line(
                Line::from_letter(side)
                    .ok_or_else(|| c.err_at(s, "a line `l`, `r`, `t` or `b`"))?,
            )
        }
        b"p" | b"player" => {
            let mut p = SeenPlayer {
                team: None,
                unum: None,
                goalie: false,
            };
            if c.peek() != Some(b')') {
                p.team = Some(TeamName::read_maybe_quoted(c)?);
                if c.peek() != Some(b')') {
                    p.unum = Some(Unum::read(c)?);
                    if c.peek() != Some(b')') {
                        c.keyword(b"goalie", "`goalie` or `)`")?;
                        p.goalie = true;
                    }
                }
            }
            ObjectName::Player(p)
        }
        b"F" => ObjectName::CloseFlag,
        b"G" => ObjectName::CloseGoal,
        b"B" => ObjectName::CloseBall,
        b"P" => ObjectName::ClosePlayer,
        _ => return Err(c.err_at(start, WHAT)),
    };
    c.close("`)` after an object name")?;
    *out = name;
    Ok(())
}

#[inline]
fn read_values(c: &mut Cursor<'_>, v: &mut SeenValues) -> Result<(), ParseError> {
    let mut nums = [0.0f64; 7];
    let mut n = 0;
    while let Some(v) = c.try_number() {
        if n == 7 {
            return Err(c.err("at most 7 numbers after an object name"));
        }
        nums[n] = v;
        n += 1;
    }
    *v = match n {
        1 => SeenValues::dir_only(nums[0]),
        2..=7 => SeenValues::at(nums[0], nums[1]),
        _ => return Err(c.err("a number after an object name")),
    };
    fill_layout(v, &nums, n);
    if let Some(a) = c.peek_atom() {
        v.action = match a {
            b"t" => Some(SeenAction::Tackle),
            b"k" => Some(SeenAction::Kick),
            b"f" => Some(SeenAction::Foul),
            _ => None,
        };
        if v.action.is_some() {
            c.atom("")?;
        }
    }
    if let Some(a) = c.peek_atom() {
        v.card = match a {
            b"y" => Some(Card::Yellow),
            b"r" => Some(Card::Red),
            _ => return Err(c.err("`t`, `k`, `f`, `y`, `r` or `)` after an object's numbers")),
        };
        c.atom("")?;
    }
    Ok(())
}

impl fmt::Display for ObjectName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ObjectName::Landmark(l) => write!(f, "({})", l.name()),
            ObjectName::Ball => f.write_str("(b)"),
            ObjectName::Line(l) => write!(f, "(l {})", l.letter()),
            ObjectName::CloseFlag => f.write_str("(F)"),
            ObjectName::CloseGoal => f.write_str("(G)"),
            ObjectName::CloseBall => f.write_str("(B)"),
            ObjectName::ClosePlayer => f.write_str("(P)"),
            ObjectName::Player(p) => {
                f.write_str("(p")?;
                if let Some(team) = p.team {
                    write!(f, " \"{team}\"")?;
                    if let Some(unum) = p.unum {
                        write!(f, " {unum}")?;
                        if p.goalie {
                            f.write_str(" goalie")?;
                        }
                    }
                }
                f.write_str(")")
            }
        }
    }
}

impl fmt::Display for SeenValues {
    /// Writes the values in the server's order. Inconsistent combinations (a change without
    /// a distance, facing without change) are written as far as the grammar allows.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.dist_m {
            None => write!(f, "{}", Num(self.dir_deg))?,
            Some(d) => {
                write!(f, "{} {}", Num(d), Num(self.dir_deg))?;
                if let Some(ch) = self.change {
                    write!(f, " {} {}", Num(ch.dist_chg_m), Num(ch.dir_chg_deg))?;
                    if let Some(fc) = self.facing {
                        write!(f, " {} {}", Num(fc.body_dir_deg), Num(fc.head_dir_deg))?;
                    }
                }
                if let Some(p) = self.point_dir_deg {
                    write!(f, " {}", Num(p))?;
                }
            }
        }
        match self.action {
            Some(SeenAction::Tackle) => f.write_str(" t")?,
            Some(SeenAction::Kick) => f.write_str(" k")?,
            Some(SeenAction::Foul) => f.write_str(" f")?,
            None => {}
        }
        match self.card {
            Some(Card::Yellow) => f.write_str(" y"),
            Some(Card::Red) => f.write_str(" r"),
            None => Ok(()),
        }
    }
}

impl fmt::Display for See {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(see {}", self.cycle)?;
        for o in &self.objects {
            write!(f, " ({} {})", o.name, o.values)?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_player_parses_every_field() {
        let see = See::parse(b"(see 8 ((p \"Opp\" 1 goalie) 14.9 -2 0.3 -0.1 150 140 20 t y))\0")
            .unwrap();
        assert_eq!(see.cycle, 8);
        let o = see.objects[0];
        assert_eq!(
            o.name,
            ObjectName::Player(SeenPlayer {
                team: TeamName::new("Opp"),
                unum: Unum::new(1),
                goalie: true
            })
        );
        assert_eq!(o.values.dist_m, Some(14.9));
        assert_eq!(o.values.dir_deg, -2.0);
        assert_eq!(
            o.values.change,
            Some(SeenChange {
                dist_chg_m: 0.3,
                dir_chg_deg: -0.1
            })
        );
        assert_eq!(
            o.values.facing,
            Some(SeenFacing {
                body_dir_deg: 150.0,
                head_dir_deg: 140.0
            })
        );
        assert_eq!(o.values.point_dir_deg, Some(20.0));
        assert_eq!(o.values.action, Some(SeenAction::Tackle));
        assert_eq!(o.values.card, Some(Card::Yellow));
    }

    #[test]
    fn long_names_and_close_objects_parse() {
        let see = See::parse(b"(see 1 ((flag c t) 3 4) ((goal l) 5 6) ((ball) 7) ((B) 1 2) ((F) 1 2) ((line t) 3 90))")
            .unwrap();
        let names: Vec<ObjectName> = see.objects.iter().map(|o| o.name).collect();
        assert_eq!(
            names,
            vec![
                ObjectName::Landmark(Landmark::F_C_T),
                ObjectName::Landmark(Landmark::G_L),
                ObjectName::Ball,
                ObjectName::CloseBall,
                ObjectName::CloseFlag,
                ObjectName::Line(Line::Top),
            ]
        );
        assert_eq!(see.objects[2].values, SeenValues::dir_only(7.0));
    }

    fn parse_general(input: &[u8]) -> Result<See, ParseError> {
        let mut see = See::default();
        let mut c = Cursor::new(input);
        c.open("`(see`")?;
        c.keyword(b"see", "`see`")?;
        see.read_body_with(&mut c, false)?;
        c.finish()?;
        Ok(see)
    }

    const SAMPLE: &str = "(see 8 ((f c) 11.1 -57 0 0) ((f c b) 30.6 41) ((g r) 62.8 -35) ((f r b 10) 67.4 -26) ((b) 10 -13 0 0) ((p \"Opp\" 1 goalie) 14.9 -2 0 0 150 150 7 k y) ((p \"Opp\") 30 2 4) ((p) 50 3) ((P) 1 2) ((l b) 58 -30) ((F) 2 3 t))";

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(5000))]

        /// The byte-level fast path and the general path agree on every input.
        #[test]
        fn fast_and_general_paths_agree(
            edits in proptest::collection::vec((0usize..400, proptest::prelude::any::<u8>(), 0u8..3), 0..4)
        ) {
            let mut bytes = SAMPLE.as_bytes().to_vec();
            let alphabet = b"() \"-.0123456789fgblpFGBPtkyrcx";
            for (at, b, op) in edits {
                let at = at % (bytes.len() + 1);
                let b = alphabet[usize::from(b) % alphabet.len()];
                match op {
                    0 if at < bytes.len() => bytes[at] = b,
                    1 => bytes.insert(at, b),
                    _ if at < bytes.len() => { bytes.remove(at); }
                    _ => {}
                }
            }
            proptest::prop_assert_eq!(See::parse(&bytes), parse_general(&bytes));
        }
    }

    #[test]
    fn malformed_sees_name_the_problem() {
        let e = See::parse(b"(see 1 ((f x) 1 2))").unwrap_err().to_string();
        assert!(e.contains("a known flag name"), "{e}");
        let e = See::parse(b"(see 1 ((b) 1 2 3 4 5 6 7 8))")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at most 7 numbers"), "{e}");
        assert!(See::parse(b"(see 1 ((b)))").is_err());
        assert!(See::parse(b"(see 1 ((b) 1 2)").is_err());
    }
}
