//! Identifiers: the team side and a player's id (side + uniform number).

use std::fmt;

/// A team side. The left team attacks the goal at +x.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// The first team to connect; its own goal is at x = -52.5.
    Left,
    /// The second team; its own goal is at x = +52.5.
    Right,
}

impl Side {
    /// `+1` for left, `-1` for right: the factor of the server's `(move x y)` mirroring.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// The other side.
    pub fn opponent(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// The server's one-letter suffix: `l` or `r`.
    pub fn letter(self) -> char {
        match self {
            Side::Left => 'l',
            Side::Right => 'r',
        }
    }

    /// Index 0 for left, 1 for right.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }
}

/// A player's uniform number, 1..=11.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Unum(u8);

impl Unum {
    /// Players per side.
    pub const MAX: u8 = 11;

    /// The number if it is in 1..=11.
    pub fn new(n: u8) -> Option<Unum> {
        (1..=Self::MAX).contains(&n).then_some(Unum(n))
    }

    /// The number itself.
    pub fn get(self) -> u8 {
        self.0
    }
}

impl fmt::Display for Unum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// A player: its side and uniform number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlayerId {
    /// The player's team side.
    pub side: Side,
    /// The player's uniform number.
    pub unum: Unum,
}

impl PlayerId {
    /// The id for `side` and `unum`, if `unum` is in 1..=11.
    pub fn new(side: Side, unum: u8) -> Option<PlayerId> {
        Unum::new(unum).map(|unum| PlayerId { side, unum })
    }
}

impl fmt::Display for PlayerId {
    /// `l1`, `r3`: the object names of the script CSV.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.side.letter(), self.unum)
    }
}
