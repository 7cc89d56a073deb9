//! The 55 default landmarks (53 flags, 2 goals) and 4 lines, with their global positions,
//! in the order rcssserver emits them in a `see` (reference §2).

use std::fmt;

/// One of the 55 default landmarks (a flag or a goal), as a compact index into
/// [`Landmark::ALL`]. Names are absolute: `(g r)` is the goal at x = +52.5 whatever side
/// the observer plays on.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Landmark(u8);

struct Info {
    /// Short name without the parentheses, e.g. `f c t` or `g r`.
    name: &'static str,
    x_m: f64,
    y_m: f64,
}

macro_rules! landmarks {
    ($( $konst:ident = $name:literal, $x:expr, $y:expr; )*) => {
        const INFO: &[Info] = &[ $( Info { name: $name, x_m: $x, y_m: $y }, )* ];
        #[allow(clippy::unreadable_literal)]
        impl Landmark {
            landmarks!(@consts 0u8, $($konst $name,)*);
        }
    };
    (@consts $i:expr, $konst:ident $name:literal, $($rest:tt)*) => {
        #[doc = concat!("`(", $name, ")`")]
        pub const $konst: Landmark = Landmark($i);
        landmarks!(@consts $i + 1u8, $($rest)*);
    };
    (@consts $i:expr,) => {};
}

landmarks! {
    F_C = "f c", 0.0, 0.0;
    F_C_T = "f c t", 0.0, -34.0;
    F_C_B = "f c b", 0.0, 34.0;
    F_R_T = "f r t", 52.5, -34.0;
    F_R_B = "f r b", 52.5, 34.0;
    F_L_T = "f l t", -52.5, -34.0;
    F_L_B = "f l b", -52.5, 34.0;
    F_G_R_B = "f g r b", 52.5, 7.01;
    G_R = "g r", 52.5, 0.0;
    F_G_R_T = "f g r t", 52.5, -7.01;
    F_G_L_B = "f g l b", -52.5, 7.01;
    G_L = "g l", -52.5, 0.0;
    F_G_L_T = "f g l t", -52.5, -7.01;
    F_P_R_B = "f p r b", 36.0, 20.16;
    F_P_R_C = "f p r c", 36.0, 0.0;
    F_P_R_T = "f p r t", 36.0, -20.16;
    F_P_L_B = "f p l b", -36.0, 20.16;
    F_P_L_C = "f p l c", -36.0, 0.0;
    F_P_L_T = "f p l t", -36.0, -20.16;
    F_T_0 = "f t 0", 0.0, -39.0;
    F_T_R_10 = "f t r 10", 10.0, -39.0;
    F_T_R_20 = "f t r 20", 20.0, -39.0;
    F_T_R_30 = "f t r 30", 30.0, -39.0;
    F_T_R_40 = "f t r 40", 40.0, -39.0;
    F_T_R_50 = "f t r 50", 50.0, -39.0;
    F_T_L_10 = "f t l 10", -10.0, -39.0;
    F_T_L_20 = "f t l 20", -20.0, -39.0;
    F_T_L_30 = "f t l 30", -30.0, -39.0;
    F_T_L_40 = "f t l 40", -40.0, -39.0;
    F_T_L_50 = "f t l 50", -50.0, -39.0;
    F_B_0 = "f b 0", 0.0, 39.0;
    F_B_R_10 = "f b r 10", 10.0, 39.0;
    F_B_R_20 = "f b r 20", 20.0, 39.0;
    F_B_R_30 = "f b r 30", 30.0, 39.0;
    F_B_R_40 = "f b r 40", 40.0, 39.0;
    F_B_R_50 = "f b r 50", 50.0, 39.0;
    F_B_L_10 = "f b l 10", -10.0, 39.0;
    F_B_L_20 = "f b l 20", -20.0, 39.0;
    F_B_L_30 = "f b l 30", -30.0, 39.0;
    F_B_L_40 = "f b l 40", -40.0, 39.0;
    F_B_L_50 = "f b l 50", -50.0, 39.0;
    F_R_0 = "f r 0", 57.5, 0.0;
    F_R_T_10 = "f r t 10", 57.5, -10.0;
    F_R_T_20 = "f r t 20", 57.5, -20.0;
    F_R_T_30 = "f r t 30", 57.5, -30.0;
    F_R_B_10 = "f r b 10", 57.5, 10.0;
    F_R_B_20 = "f r b 20", 57.5, 20.0;
    F_R_B_30 = "f r b 30", 57.5, 30.0;
    F_L_0 = "f l 0", -57.5, 0.0;
    F_L_T_10 = "f l t 10", -57.5, -10.0;
    F_L_T_20 = "f l t 20", -57.5, -20.0;
    F_L_T_30 = "f l t 30", -57.5, -30.0;
    F_L_B_10 = "f l b 10", -57.5, 10.0;
    F_L_B_20 = "f l b 20", -57.5, 20.0;
    F_L_B_30 = "f l b 30", -57.5, 30.0;
}

/// Number of default landmarks.
pub const LANDMARK_COUNT: usize = 55;

/// Code of one name token after the leading `f`/`flag` (`None` if no flag uses it).
#[inline]
fn token_code(tok: &[u8]) -> Option<u16> {
    let code = match *tok {
        [b] => match b {
            b'c' => 1,
            b'l' => 2,
            b'r' => 3,
            b't' => 4,
            b'b' => 5,
            b'g' => 6,
            b'p' => 7,
            b'0' => 8,
            _ => 0,
        },
        [d, b'0'] if (b'1'..=b'5').contains(&d) => u16::from(d - b'1') + 9,
        _ => 0,
    };
    (code != 0).then_some(code)
}

const fn const_token_code(b: &[u8], start: usize, end: usize) -> u16 {
    let len = end - start;
    if len == 1 {
        match b[start] {
            b'c' => 1,
            b'l' => 2,
            b'r' => 3,
            b't' => 4,
            b'b' => 5,
            b'g' => 6,
            b'p' => 7,
            b'0' => 8,
            _ => 0,
        }
    } else if len == 2 && b[start + 1] == b'0' {
        match b[start] {
            b'1' => 9,
            b'2' => 10,
            b'3' => 11,
            b'4' => 12,
            b'5' => 13,
            _ => 0,
        }
    } else {
        0
    }
}

/// Key of a flag name: up to three 4-bit token codes. Goals use the `g` code with a side
/// prefix slot so they never clash with flags.
const fn const_key(name: &str) -> usize {
    let b = name.as_bytes();
    // Skip the kind letter and its space: "f " / "g ".
    let goal = b[0] == b'g';
    let mut key: usize = if goal { 15 } else { 0 };
    let mut i = 2;
    while i < b.len() {
        let start = i;
        while i < b.len() && b[i] != b' ' {
            i += 1;
        }
        key = (key << 4) | const_token_code(b, start, i) as usize;
        i += 1;
    }
    key
}

const KEY_SPACE: usize = 1 << 12;

/// Key -> landmark index + 1 (0 = none).
static LOOKUP: [u8; KEY_SPACE] = {
    let mut t = [0u8; KEY_SPACE];
    let mut i = 0;
    while i < INFO.len() {
        t[const_key(INFO[i].name)] = (i + 1) as u8;
        i += 1;
    }
    t
};

impl Landmark {
    /// All 55 landmarks in the order rcssserver emits them.
    pub const ALL: [Landmark; LANDMARK_COUNT] = {
        let mut a = [Landmark(0); LANDMARK_COUNT];
        let mut i = 0;
        while i < LANDMARK_COUNT {
            a[i] = Landmark(i as u8);
            i += 1;
        }
        a
    };

    /// Position in [`Landmark::ALL`] (and in a see message's landmark order).
    pub fn index(self) -> usize {
        usize::from(self.0)
    }

    /// The landmark at `index` of [`Landmark::ALL`].
    pub fn from_index(index: usize) -> Option<Landmark> {
        (index < LANDMARK_COUNT).then_some(Landmark(index as u8))
    }

    /// True for `(g l)` and `(g r)`.
    pub fn is_goal(self) -> bool {
        self == Landmark::G_L || self == Landmark::G_R
    }

    /// Short wire name without parentheses, e.g. `f c t`.
    pub fn name(self) -> &'static str {
        INFO[self.index()].name
    }

    /// Global position (x_m, y_m), y pointing to the bottom touchline.
    pub fn pos_m(self) -> (f64, f64) {
        let i = &INFO[self.index()];
        (i.x_m, i.y_m)
    }

    /// Looks a flag up by the tokens after `f` (e.g. `[b"c", b"t"]`).
    pub fn flag_from_tokens(tokens: &[&[u8]]) -> Option<Landmark> {
        Landmark::lookup(0, tokens)
    }

    /// Looks a goal up by its side token (`l` / `r`).
    pub fn goal_from_token(token: &[u8]) -> Option<Landmark> {
        Landmark::lookup(15, &[token])
    }

    #[inline]
    fn lookup(prefix: usize, tokens: &[&[u8]]) -> Option<Landmark> {
        if tokens.is_empty() || tokens.len() > 3 || (prefix != 0 && tokens.len() > 2) {
            return None;
        }
        let mut key = prefix;
        for t in tokens {
            key = (key << 4) | usize::from(token_code(t)?);
        }
        match LOOKUP.get(key) {
            Some(&n) if n > 0 => Some(Landmark(n - 1)),
            _ => None,
        }
    }
}

/// A flag name being read token by token (the see fast path: no slice array, no search).
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct FlagKey {
    key: usize,
    tokens: u8,
}

impl FlagKey {
    /// Adds one name token; false if it can not be part of a flag name.
    #[inline]
    pub(crate) fn push(&mut self, tok: &[u8]) -> bool {
        match token_code(tok) {
            Some(code) if self.tokens < 3 => {
                self.key = (self.key << 4) | usize::from(code);
                self.tokens += 1;
                true
            }
            _ => false,
        }
    }

    /// The flag named by the tokens pushed so far.
    #[inline]
    pub(crate) fn landmark(self) -> Option<Landmark> {
        if self.tokens == 0 {
            return None;
        }
        match LOOKUP.get(self.key) {
            Some(&n) if n > 0 => Some(Landmark(n - 1)),
            _ => None,
        }
    }
}

impl fmt::Debug for Landmark {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Landmark({})", self.name())
    }
}

/// A field line as seen in `see` (`(l l)` etc.).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Line {
    /// x = -52.5.
    Left,
    /// x = +52.5.
    Right,
    /// y = -34.
    Top,
    /// y = +34.
    Bottom,
}

impl Line {
    /// All lines in emission order.
    pub const ALL: [Line; 4] = [Line::Left, Line::Right, Line::Top, Line::Bottom];

    /// The wire letter.
    pub fn letter(self) -> &'static str {
        match self {
            Line::Left => "l",
            Line::Right => "r",
            Line::Top => "t",
            Line::Bottom => "b",
        }
    }

    /// Parses the wire letter.
    pub fn from_letter(word: &[u8]) -> Option<Line> {
        match word {
            b"l" => Some(Line::Left),
            b"r" => Some(Line::Right),
            b"t" => Some(Line::Top),
            b"b" => Some(Line::Bottom),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_landmark_name_looks_itself_up() {
        for l in Landmark::ALL {
            let toks: Vec<&[u8]> = l.name().split(' ').skip(1).map(str::as_bytes).collect();
            let found = if l.is_goal() {
                Landmark::goal_from_token(toks[0])
            } else {
                Landmark::flag_from_tokens(&toks)
            };
            assert_eq!(found, Some(l), "{}", l.name());
        }
        assert_eq!(Landmark::G_R.pos_m(), (52.5, 0.0));
        assert_eq!(Landmark::F_B_R_40.pos_m(), (40.0, 39.0));
        assert_eq!(Landmark::flag_from_tokens(&[b"x"]), None);
        assert_eq!(Landmark::flag_from_tokens(&[b"t"]), None);
        assert_eq!(Landmark::F_L_B_30.index(), 54);
    }
}
