//! The paper's Table 2 attributes plus the memory ("hidden variable") attributes, in
//! Touchline's attribute frame, with their names as the data sets spell them.
//!
//! Frame: the controlled player's attack frame (+x towards the goal it attacks, +y to its left
//! when facing that goal, angles counter-clockwise positive), so `Angle_Ball > 0` means the
//! ball is on the player's left. Units: metres and degrees.

use crate::geometry::norm_deg;
pub use touchline_schema::TABLE2_ATTRIBUTES;

/// Number of Table 2 attributes (the frame of `shared/reference/weka/robosoccer_*.arff`).
pub const TABLE2_COUNT: usize = TABLE2_ATTRIBUTES.len();

/// Every attribute name, Table 2 first (in the ARFF order), then Touchline's extras.
pub const NAMES: [&str; 25] = concat_names(TABLE2_ATTRIBUTES, EXTRA_NAMES);

/// Touchline's attributes beyond Table 2: the ball's validity, the memory ("hidden
/// variable") attributes and the stamina.
const EXTRA_NAMES: [&str; 11] = [
    "Valid_Ball",
    "Mem_Ball_X",
    "Mem_Ball_Y",
    "Mem_Ball_Age",
    "Mem_Opposite1_X",
    "Mem_Opposite1_Y",
    "Mem_Opposite1_Age",
    "Mem_Opposite2_X",
    "Mem_Opposite2_Y",
    "Mem_Opposite2_Age",
    "Stamina",
];

const fn concat_names(
    table2: [&'static str; TABLE2_COUNT],
    extra: [&'static str; 11],
) -> [&'static str; 25] {
    let mut out = [""; 25];
    let mut i = 0;
    while i < TABLE2_COUNT {
        out[i] = table2[i];
        i += 1;
    }
    while i < 25 {
        out[i] = extra[i - TABLE2_COUNT];
        i += 1;
    }
    out
}

/// The `Mem_*_Age` value of an object never seen (and then its `Mem_*_X/Y` are 0).
pub const MEM_AGE_NEVER: f64 = 999.0;

/// A remembered ball older than this many cycles is lost: the player no longer knows where
/// it is (it rolls on, and the others kick it).
pub const BALL_MEMORY_TRUST_CYCLES: f64 = 10.0;
/// Half the normal view cone (rcssserver's `visible_angle` 90, normal width): a ball
/// remembered inside it but not in the latest see is not where it was seen.
pub const VIEW_HALF_ANGLE_DEG: f64 = 45.0;
/// rcssserver's `visible_distance`: a ball this close is felt even outside the view cone, so
/// one remembered this close but not in the latest see is not where it was seen.
pub const FEEL_DIST_M: f64 = 3.0;
/// `Distance_Ball` the learner reads for a lost ball: further than anything on the pitch
/// (its diagonal is 125 m), so one test on `Distance_Ball` tells "lost" apart.
pub const LOST_BALL_DISTANCE_M: f64 = 200.0;
/// `Angle_Ball` the learner reads for a lost ball: straight behind.
pub const LOST_BALL_ANGLE_DEG: f64 = 180.0;

/// Index of `Angle_Ball` in [`NAMES`].
const ANGLE_BALL: usize = 3;
/// Index of `Distance_Ball` in [`NAMES`].
const DISTANCE_BALL: usize = 4;

/// One cycle's attribute vector.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Attributes {
    /// `X`: own position, attack frame, metres.
    pub x_m: f64,
    /// `Y`: own position, attack frame, metres (+y to the left when facing the opponent goal).
    pub y_m: f64,
    /// `Angle`: direction of the view line (body + neck), attack frame, degrees in (-180, 180].
    pub angle_deg: f64,
    /// `Angle_Ball`: ball direction relative to the view line, degrees, positive to the left.
    pub angle_ball_deg: f64,
    /// `Distance_Ball`: metres.
    pub distance_ball_m: f64,
    /// `Distance_Opposite1`: nearest opponent of the latest see, metres (0 when none).
    pub distance_opposite1_m: f64,
    /// `Angle_Opposite1`: degrees relative to the view line, positive to the left (0 when none).
    pub angle_opposite1_deg: f64,
    /// `Valid_Opposite1`: 1 when at least one opponent was in the latest see, else 0.
    pub valid_opposite1: f64,
    /// `Distance_Opposite2`: second-nearest opponent of the latest see, metres (0 when none).
    pub distance_opposite2_m: f64,
    /// `Angle_Opposite2`: degrees, positive to the left (0 when none).
    pub angle_opposite2_deg: f64,
    /// `Valid_Opposite2`: 1 when at least two opponents were in the latest see, else 0.
    pub valid_opposite2: f64,
    /// `Angle_Opponent_goal`: direction of the attacked goal's centre relative to the view
    /// line, degrees, positive to the left (0 when not seen).
    pub angle_opponent_goal_deg: f64,
    /// `Distance_Opponent_Goal`: metres (0 when not seen).
    pub distance_opponent_goal_m: f64,
    /// `Valid_Opponent_Goal`: 1 when the goal was in the latest see, else 0.
    pub valid_opponent_goal: f64,
    /// `Valid_Ball` (extra): 1 when the ball was in the latest see; when 0, `Angle_Ball` and
    /// `Distance_Ball` come from the remembered ball position (0 and 0 if never seen).
    pub valid_ball: f64,
    /// `Mem_Ball_X` (extra): last seen ball position, attack frame, metres.
    pub mem_ball_x_m: f64,
    /// `Mem_Ball_Y` (extra): metres.
    pub mem_ball_y_m: f64,
    /// `Mem_Ball_Age` (extra): cycles since the ball was last seen (0 = this cycle's see).
    pub mem_ball_age_cycles: f64,
    /// `Mem_Opposite1_X` (extra): remembered opponent nearest to the player now, metres.
    pub mem_opposite1_x_m: f64,
    /// `Mem_Opposite1_Y` (extra): metres.
    pub mem_opposite1_y_m: f64,
    /// `Mem_Opposite1_Age` (extra): cycles since that opponent was last seen.
    pub mem_opposite1_age_cycles: f64,
    /// `Mem_Opposite2_X` (extra): second-nearest remembered opponent, metres.
    pub mem_opposite2_x_m: f64,
    /// `Mem_Opposite2_Y` (extra): metres.
    pub mem_opposite2_y_m: f64,
    /// `Mem_Opposite2_Age` (extra): cycles.
    pub mem_opposite2_age_cycles: f64,
    /// `Stamina` (extra): the player's stamina from the latest `sense_body` (0 before the
    /// first one; 8,000 at most for type 0). A person sees it; Table 2 does not have it.
    pub stamina: f64,
}

impl Attributes {
    /// All values in [`NAMES`] order.
    pub fn values(&self) -> [f64; 25] {
        [
            self.x_m,
            self.y_m,
            self.angle_deg,
            self.angle_ball_deg,
            self.distance_ball_m,
            self.distance_opposite1_m,
            self.angle_opposite1_deg,
            self.valid_opposite1,
            self.distance_opposite2_m,
            self.angle_opposite2_deg,
            self.valid_opposite2,
            self.angle_opponent_goal_deg,
            self.distance_opponent_goal_m,
            self.valid_opponent_goal,
            self.valid_ball,
            self.mem_ball_x_m,
            self.mem_ball_y_m,
            self.mem_ball_age_cycles,
            self.mem_opposite1_x_m,
            self.mem_opposite1_y_m,
            self.mem_opposite1_age_cycles,
            self.mem_opposite2_x_m,
            self.mem_opposite2_y_m,
            self.mem_opposite2_age_cycles,
            self.stamina,
        ]
    }

    /// Whether the ball was never seen: `Valid_Ball = 0` and `Mem_Ball_Age` is
    /// [`MEM_AGE_NEVER`]. `Distance_Ball` and `Angle_Ball` are then 0 in [`Attributes::values`]
    /// (the percept has nothing to put there); such a ball is lost ([`Attributes::ball_lost`]).
    pub fn ball_never_seen(&self) -> bool {
        self.valid_ball == 0.0 && self.mem_ball_age_cycles >= MEM_AGE_NEVER
    }

    /// Whether the player does not know where the ball is: it is not in the latest see and
    /// either was never seen, or was last seen more than [`BALL_MEMORY_TRUST_CYCLES`] ago, or
    /// is remembered where the player would see it (inside the view cone or within the
    /// [`FEEL_DIST_M`] it feels), so the memory is wrong. A person looks for it then; the
    /// demonstrator scans.
    pub fn ball_lost(&self) -> bool {
        self.valid_ball == 0.0
            && (self.mem_ball_age_cycles > BALL_MEMORY_TRUST_CYCLES
                || self.angle_ball_deg.abs() < VIEW_HALF_ANGLE_DEG
                || self.distance_ball_m <= FEEL_DIST_M)
    }

    /// The values as data sets hold them and learned rules read them, in [`NAMES`] order:
    /// [`Attributes::values`] with a lost ball ([`Attributes::ball_lost`], which includes
    /// one never seen) at [`LOST_BALL_DISTANCE_M`] and [`LOST_BALL_ANGLE_DEG`] instead of
    /// where it was (or 0 and 0, which a learner would read as "at my feet"). The store's
    /// data sets apply the same rule to recorded percepts (`touchline_store::dataset::ball_lost`),
    /// so training and play read the same values.
    pub fn learner_values(&self) -> [f64; 25] {
        let mut v = self.values();
        if self.ball_lost() {
            v[DISTANCE_BALL] = LOST_BALL_DISTANCE_M;
            v[ANGLE_BALL] = LOST_BALL_ANGLE_DEG;
        }
        v
    }

    /// These attributes as the player knows them after turning its view `ccw_deg` degrees
    /// counter-clockwise since they were perceived (an efference copy: a person who reacts to
    /// what they saw a moment ago knows which way they turned since). The view line turns by
    /// `ccw_deg` and every relative angle by the opposite; positions, distances and validity
    /// are unchanged.
    pub fn turned(&self, ccw_deg: f64) -> Attributes {
        let mut a = *self;
        if ccw_deg == 0.0 {
            return a;
        }
        a.angle_deg = norm_deg(a.angle_deg + ccw_deg);
        for rel in [
            &mut a.angle_ball_deg,
            &mut a.angle_opposite1_deg,
            &mut a.angle_opposite2_deg,
            &mut a.angle_opponent_goal_deg,
        ] {
            *rel = norm_deg(*rel - ccw_deg);
        }
        a
    }

    /// The Table 2 values only, in the ARFF order.
    pub fn table2(&self) -> [f64; TABLE2_COUNT] {
        let v = self.values();
        let mut out = [0.0; TABLE2_COUNT];
        out.copy_from_slice(&v[..TABLE2_COUNT]);
        out
    }

    /// The value of the attribute called `name` (exact spelling of [`NAMES`]).
    pub fn get(&self, name: &str) -> Option<f64> {
        NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| self.values()[i])
    }

    /// `(name, value)` pairs in [`NAMES`] order.
    pub fn named(&self) -> impl Iterator<Item = (&'static str, f64)> {
        NAMES.into_iter().zip(self.values())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_moves_the_view_line_one_way_and_every_relative_angle_the_other() {
        let a = Attributes {
            angle_deg: 175.0,
            angle_ball_deg: 40.0,
            angle_opposite1_deg: -175.0,
            angle_opposite2_deg: 3.0,
            angle_opponent_goal_deg: -30.0,
            distance_ball_m: 7.5,
            x_m: -3.0,
            ..Attributes::default()
        };
        let t = a.turned(20.0);
        assert_eq!(
            (
                t.angle_deg,
                t.angle_ball_deg,
                t.angle_opposite1_deg,
                t.angle_opposite2_deg,
                t.angle_opponent_goal_deg
            ),
            (-165.0, 20.0, 165.0, -17.0, -50.0)
        );
        assert_eq!((t.distance_ball_m, t.x_m), (7.5, -3.0));
        assert_eq!(a.turned(0.0), a);
        assert_eq!(a.turned(-10.0).turned(10.0), a);
    }

    #[test]
    fn a_lost_ball_is_far_behind_for_the_learner_only() {
        let never = Attributes {
            x_m: -3.0,
            mem_ball_age_cycles: MEM_AGE_NEVER,
            ..Attributes::default()
        };
        assert!(never.ball_never_seen() && never.ball_lost());
        assert_eq!(NAMES[ANGLE_BALL], "Angle_Ball");
        assert_eq!(NAMES[DISTANCE_BALL], "Distance_Ball");
        let check = |a: Attributes, lost: bool, distance: f64, angle: f64| {
            assert_eq!(a.ball_lost(), lost, "{a:?}");
            let v = a.learner_values();
            assert_eq!(
                (v[DISTANCE_BALL], v[ANGLE_BALL]),
                (distance, angle),
                "{a:?}"
            );
            assert_eq!(v[0], a.x_m);
            assert!(v.iter().all(|x| !x.is_nan()));
        };
        check(never, true, 200.0, 180.0);
        assert_eq!(never.values()[DISTANCE_BALL], 0.0);
        let remembered = Attributes {
            mem_ball_age_cycles: 6.0,
            distance_ball_m: 7.5,
            angle_ball_deg: 60.0,
            ..never
        };
        // Remembered recently, outside the view cone and further than it feels: where it was.
        check(remembered, false, 7.5, 60.0);
        // Too old, inside the view cone, or within 3 m but not seen: lost.
        check(
            Attributes {
                mem_ball_age_cycles: 11.0,
                ..remembered
            },
            true,
            200.0,
            180.0,
        );
        check(
            Attributes {
                angle_ball_deg: -44.0,
                ..remembered
            },
            true,
            200.0,
            180.0,
        );
        check(
            Attributes {
                distance_ball_m: 3.0,
                ..remembered
            },
            true,
            200.0,
            180.0,
        );
        // Seen: the values as they are, wherever it is.
        check(
            Attributes {
                valid_ball: 1.0,
                distance_ball_m: 0.5,
                angle_ball_deg: 10.0,
                mem_ball_age_cycles: 0.0,
                ..never
            },
            false,
            0.5,
            10.0,
        );
    }
}
