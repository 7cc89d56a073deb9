//! The 55 landmarks (53 flags and 2 goals) and the 4 field lines a player can see, in the
//! order rcssserver 19 emits them in a `see` message (reference §2).
//!
//! Positions are global (x towards the right goal, y towards the bottom touchline) and never
//! mirrored: `(g r)` is the goal at x = +52.5 for both teams.

/// Half the pitch length (m).
pub const PITCH_HALF_LENGTH_M: f64 = 52.5;
/// Half the pitch width (m).
pub const PITCH_HALF_WIDTH_M: f64 = 34.0;
/// Distance of the outer `t`/`b`/`l`/`r` flags beyond the pitch lines (m).
const OUT_MARGIN_M: f64 = 5.0;
/// Half the goal width with the default `goal_width` 14.02 (m).
const GOAL_HALF_WIDTH_M: f64 = 7.01;
/// Penalty area depth (m) and half width (40.32 / 2).
const PENALTY_LENGTH_M: f64 = 16.5;
const PENALTY_HALF_WIDTH_M: f64 = 20.16;

/// Index of a landmark in [`LANDMARKS`] (server emission order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LandmarkId(pub u8);

impl LandmarkId {
    /// The landmark this id names.
    pub fn landmark(self) -> &'static Landmark {
        &LANDMARKS[self.0 as usize]
    }
}

/// Whether a landmark is a flag or a goal (their close, unnamed forms differ: `(F)`, `(G)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LandmarkKind {
    /// A flag, `(f ...)`.
    Flag,
    /// A goal centre, `(g l)` or `(g r)`.
    Goal,
}

/// A fixed object of the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// The short name as it appears in a v6+ `see`, with parentheses: `"(f c)"`, `"(g r)"`.
    pub name: &'static str,
    /// Flag or goal.
    pub kind: LandmarkKind,
    /// Global x (m).
    pub x_m: f64,
    /// Global y (m).
    pub y_m: f64,
}

const fn flag(name: &'static str, x_m: f64, y_m: f64) -> Landmark {
    Landmark {
        name,
        kind: LandmarkKind::Flag,
        x_m,
        y_m,
    }
}

const fn goal(name: &'static str, x_m: f64, y_m: f64) -> Landmark {
    Landmark {
        name,
        kind: LandmarkKind::Goal,
        x_m,
        y_m,
    }
}

const L: f64 = PITCH_HALF_LENGTH_M;
const W: f64 = PITCH_HALF_WIDTH_M;
const TOP: f64 = -(W + OUT_MARGIN_M);
const BOTTOM: f64 = W + OUT_MARGIN_M;
const RIGHT: f64 = L + OUT_MARGIN_M;
const LEFT: f64 = -(L + OUT_MARGIN_M);
const GW: f64 = GOAL_HALF_WIDTH_M;
const PX: f64 = L - PENALTY_LENGTH_M;
const PW: f64 = PENALTY_HALF_WIDTH_M;

/// Number of landmarks.
pub const LANDMARK_COUNT: usize = 55;

/// All landmarks in the order the server sends them (reference §2 table).
pub static LANDMARKS: [Landmark; LANDMARK_COUNT] = [
    flag("(f c)", 0.0, 0.0),
    flag("(f c t)", 0.0, -W),
    flag("(f c b)", 0.0, W),
    flag("(f r t)", L, -W),
    flag("(f r b)", L, W),
    flag("(f l t)", -L, -W),
    flag("(f l b)", -L, W),
    flag("(f g r b)", L, GW),
    goal("(g r)", L, 0.0),
    flag("(f g r t)", L, -GW),
    flag("(f g l b)", -L, GW),
    goal("(g l)", -L, 0.0),
    flag("(f g l t)", -L, -GW),
    flag("(f p r b)", PX, PW),
    flag("(f p r c)", PX, 0.0),
    flag("(f p r t)", PX, -PW),
    flag("(f p l b)", -PX, PW),
    flag("(f p l c)", -PX, 0.0),
    flag("(f p l t)", -PX, -PW),
    flag("(f t 0)", 0.0, TOP),
    flag("(f t r 10)", 10.0, TOP),
    flag("(f t r 20)", 20.0, TOP),
    flag("(f t r 30)", 30.0, TOP),
    flag("(f t r 40)", 40.0, TOP),
    flag("(f t r 50)", 50.0, TOP),
    flag("(f t l 10)", -10.0, TOP),
    flag("(f t l 20)", -20.0, TOP),
    flag("(f t l 30)", -30.0, TOP),
    flag("(f t l 40)", -40.0, TOP),
    flag("(f t l 50)", -50.0, TOP),
    flag("(f b 0)", 0.0, BOTTOM),
    flag("(f b r 10)", 10.0, BOTTOM),
    flag("(f b r 20)", 20.0, BOTTOM),
    flag("(f b r 30)", 30.0, BOTTOM),
    flag("(f b r 40)", 40.0, BOTTOM),
    flag("(f b r 50)", 50.0, BOTTOM),
    flag("(f b l 10)", -10.0, BOTTOM),
    flag("(f b l 20)", -20.0, BOTTOM),
    flag("(f b l 30)", -30.0, BOTTOM),
    flag("(f b l 40)", -40.0, BOTTOM),
    flag("(f b l 50)", -50.0, BOTTOM),
    flag("(f r 0)", RIGHT, 0.0),
    flag("(f r t 10)", RIGHT, -10.0),
    flag("(f r t 20)", RIGHT, -20.0),
    flag("(f r t 30)", RIGHT, -30.0),
    flag("(f r b 10)", RIGHT, 10.0),
    flag("(f r b 20)", RIGHT, 20.0),
    flag("(f r b 30)", RIGHT, 30.0),
    flag("(f l 0)", LEFT, 0.0),
    flag("(f l t 10)", LEFT, -10.0),
    flag("(f l t 20)", LEFT, -20.0),
    flag("(f l t 30)", LEFT, -30.0),
    flag("(f l b 10)", LEFT, 10.0),
    flag("(f l b 20)", LEFT, 20.0),
    flag("(f l b 30)", LEFT, 30.0),
];

/// One of the four pitch lines, in the order the server tries them (l, r, t, b).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LineId {
    /// The left goal line, x = -52.5.
    Left,
    /// The right goal line, x = +52.5.
    Right,
    /// The top touchline, y = -34.
    Top,
    /// The bottom touchline, y = +34.
    Bottom,
}

impl LineId {
    /// All lines in the server's order.
    pub const ALL: [LineId; 4] = [LineId::Left, LineId::Right, LineId::Top, LineId::Bottom];

    /// The short name with parentheses, as in a `see`: `"(l l)"`.
    pub fn name(self) -> &'static str {
        match self {
            LineId::Left => "(l l)",
            LineId::Right => "(l r)",
            LineId::Top => "(l t)",
            LineId::Bottom => "(l b)",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifty_three_flags_two_goals_unique_names() {
        let goals = LANDMARKS
            .iter()
            .filter(|l| l.kind == LandmarkKind::Goal)
            .count();
        assert_eq!(goals, 2);
        assert_eq!(LANDMARKS.len() - goals, 53);
        let mut names: Vec<&str> = LANDMARKS.iter().map(|l| l.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 55);
    }

    #[test]
    fn positions_match_the_reference_table() {
        let find = |n: &str| LANDMARKS.iter().find(|l| l.name == n).unwrap();
        assert_eq!((find("(f b 0)").x_m, find("(f b 0)").y_m), (0.0, 39.0));
        assert_eq!((find("(f t 0)").x_m, find("(f t 0)").y_m), (0.0, -39.0));
        assert_eq!((find("(f g r b)").x_m, find("(f g r b)").y_m), (52.5, 7.01));
        assert_eq!(
            (find("(f p l t)").x_m, find("(f p l t)").y_m),
            (-36.0, -20.16)
        );
        assert_eq!(
            (find("(f l b 30)").x_m, find("(f l b 30)").y_m),
            (-57.5, 30.0)
        );
    }
}
