//! The trainer's scenarios (the paper's §3.3, §4): seeded random placement in the rectangles of
//! Fig. 3, what an episode is, how it ends and what its result is.
//!
//! The paper's Fig. 3 is a drawing without coordinates; the rectangles below are Touchline's
//! reading of it ("an initially defensive positioning of the opposite team"): the striker starts
//! in its own half, the opponents in bands in front of the goal it attacks. Coordinates are in
//! the striker's attack frame (it always plays on the left side, so server y = -attack y).

use crate::geometry::{AttackFrame, Side, Vec2};
use crate::team::Rect;
use std::fmt;
use std::str::FromStr;
use touchline_sim::rng::SimRng;

/// The team name of the controlled player(s).
pub const STRIKER_TEAM: &str = "Touchline";
/// The team name of the opponents.
pub const OPPONENT_TEAM: &str = "Opponents";

/// One of the trainer's scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScenarioKind {
    /// `find-ball`: empty field; find the ball, take it to the goal, score.
    FindBall,
    /// `dribble-static`: 11 static opponents near the goal; find the ball, dribble, score.
    DribbleStatic,
    /// `match`: the striker against 3 defenders and a goalie, 6,000 cycles in two halves.
    Match,
}

impl ScenarioKind {
    /// Every scenario.
    pub const ALL: [ScenarioKind; 3] = [
        ScenarioKind::FindBall,
        ScenarioKind::DribbleStatic,
        ScenarioKind::Match,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::FindBall => "find-ball",
            ScenarioKind::DribbleStatic => "dribble-static",
            ScenarioKind::Match => "match",
        }
    }

    /// The episode's cycle budget: a trial times out after it; a match lasts two halves.
    pub fn max_cycles(self) -> u32 {
        match self {
            ScenarioKind::FindBall => 1000,
            ScenarioKind::DribbleStatic => 1500,
            ScenarioKind::Match => 6000,
        }
    }

    /// Cycles per half (matches only; trials are one "half" as long as their budget).
    pub fn half_cycles(self) -> u32 {
        match self {
            ScenarioKind::Match => 3000,
            _ => 3000,
        }
    }

    /// True for the trial scenarios, which end at the first goal or ball out.
    pub fn is_trial(self) -> bool {
        !matches!(self, ScenarioKind::Match)
    }
}

impl fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A scenario name that is none of the known ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scenario `{0}`: expected find-ball, dribble-static or match")]
pub struct UnknownScenario(pub String);

impl FromStr for ScenarioKind {
    type Err = UnknownScenario;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ScenarioKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownScenario(s.to_string()))
    }
}

/// A player the trainer puts on the field, server frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedPlayer {
    /// Its side.
    pub side: Side,
    /// Its uniform number.
    pub unum: u8,
    /// Whether it connects as goalie.
    pub goalie: bool,
    /// Position, metres, server frame.
    pub pos_server: Vec2,
    /// Body direction, degrees, server frame.
    pub body_server_deg: f64,
}

/// Where the trainer puts everything at the start of an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The controlled side's players (the striker alone, or a whole team for team policies).
    pub own: Vec<PlacedPlayer>,
    /// The opponents.
    pub opponents: Vec<PlacedPlayer>,
    /// The ball, server frame, at rest.
    pub ball_server: Vec2,
    /// True when the episode starts with a kick-off for the striker's side instead of play_on.
    pub kick_off: bool,
}

/// The striker's start rectangle: its own half, away from the touchlines.
pub const STRIKER_RECT: Rect = Rect::new(-45.0, 0.0, -30.0, 30.0);
/// Where the striker starts in `find-ball`: anywhere on the field, so the ball is met in every
/// direction and at every distance (from its own half only, a far ball was almost always
/// towards the opponent goal and clones learned to run at a far ball only when facing it).
pub const FIND_BALL_STRIKER_RECT: Rect = Rect::new(-45.0, 45.0, -30.0, 30.0);
/// Where the ball starts in `find-ball`.
pub const FIND_BALL_RECT: Rect = Rect::new(-45.0, 40.0, -30.0, 30.0);
/// Where the ball starts in `dribble-static`: in front of the static wall.
pub const DRIBBLE_BALL_RECT: Rect = Rect::new(-30.0, 10.0, -25.0, 25.0);
/// The three bands of the static wall in `dribble-static`, with the number of players in each.
pub const STATIC_BANDS: [(Rect, u8); 3] = [
    (Rect::new(15.0, 27.0, -22.0, 22.0), 4),
    (Rect::new(28.0, 39.0, -22.0, 22.0), 4),
    (Rect::new(40.0, 49.0, -12.0, 12.0), 3),
];
/// The match goalie's rectangle, in front of the goal the striker attacks.
pub const GOALIE_RECT: Rect = Rect::new(47.0, 51.0, -4.0, 4.0);
/// The match defenders' rectangles (left, centre, right from the striker's view).
pub const DEFENDER_RECTS: [Rect; 3] = [
    Rect::new(25.0, 40.0, 7.0, 20.0),
    Rect::new(25.0, 40.0, -7.0, 7.0),
    Rect::new(25.0, 40.0, -20.0, -7.0),
];
/// The match striker's start rectangle (its kick-off is taken from the centre spot).
pub const MATCH_STRIKER_RECT: Rect = Rect::new(-15.0, -5.0, -10.0, 10.0);

fn in_rect(rng: &mut SimRng, r: &Rect) -> Vec2 {
    Vec2::new(rng.uniform(r.x_min, r.x_max), rng.uniform(r.y_min, r.y_max))
}

/// How many players each side fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OwnTeam {
    /// One striker (an agent policy).
    Striker,
    /// A team for team policies on the controlled side: in `match` the opponents' placement
    /// mirrored, in the trials the four-player zone formation at its home positions.
    Mirrored,
}

/// The trainer's random placement for `kind`, fully determined by `seed`.
pub fn place(kind: ScenarioKind, seed: u64, own_team: OwnTeam) -> Placement {
    let mut rng = SimRng::new(seed).fork(0x7_7261_696e);
    let striker_frame = AttackFrame::new(Side::Left);
    let opp_frame_body = striker_frame.angle_to_server(180.0);
    let to_server = |p: Vec2| striker_frame.point_to_server(p);
    let opp = |unum: u8, goalie: bool, p: Vec2| PlacedPlayer {
        side: Side::Right,
        unum,
        goalie,
        pos_server: to_server(p),
        body_server_deg: opp_frame_body,
    };
    let striker_rect = match kind {
        ScenarioKind::Match => MATCH_STRIKER_RECT,
        ScenarioKind::FindBall => FIND_BALL_STRIKER_RECT,
        ScenarioKind::DribbleStatic => STRIKER_RECT,
    };
    let striker_pos = in_rect(&mut rng, &striker_rect);
    let striker_body = rng.uniform(-180.0, 180.0);
    let mut opponents = Vec::new();
    let ball;
    match kind {
        ScenarioKind::FindBall => {
            ball = in_rect(&mut rng, &FIND_BALL_RECT);
        }
        ScenarioKind::DribbleStatic => {
            ball = in_rect(&mut rng, &DRIBBLE_BALL_RECT);
            let mut unum = 1;
            for (band, n) in STATIC_BANDS {
                // One sub-band of the y range per player, so no two start on top of each other.
                let h = (band.y_max - band.y_min) / f64::from(n);
                for k in 0..n {
                    let y0 = band.y_min + h * f64::from(k);
                    let cell = Rect::new(band.x_min, band.x_max, y0 + 0.5, y0 + h - 0.5);
                    opponents.push(opp(unum, false, in_rect(&mut rng, &cell)));
                    unum += 1;
                }
            }
        }
        ScenarioKind::Match => {
            ball = Vec2::default();
            opponents.push(opp(1, true, in_rect(&mut rng, &GOALIE_RECT)));
            for (k, r) in DEFENDER_RECTS.iter().enumerate() {
                opponents.push(opp(k as u8 + 2, false, in_rect(&mut rng, r)));
            }
        }
    }
    let own = match own_team {
        OwnTeam::Striker => vec![PlacedPlayer {
            side: Side::Left,
            unum: 1,
            goalie: false,
            pos_server: to_server(striker_pos),
            body_server_deg: striker_frame.angle_to_server(striker_body),
        }],
        OwnTeam::Mirrored if kind != ScenarioKind::Match => crate::team::four_zone_formation()
            .iter()
            .map(|slot| PlacedPlayer {
                side: Side::Left,
                unum: slot.unum,
                goalie: slot.goalie,
                pos_server: striker_frame.point_to_server(slot.home),
                body_server_deg: 0.0,
            })
            .collect(),
        OwnTeam::Mirrored => opponents
            .iter()
            .map(|o| PlacedPlayer {
                side: Side::Left,
                unum: o.unum,
                goalie: o.goalie,
                pos_server: Vec2::new(-o.pos_server.x, -o.pos_server.y),
                body_server_deg: crate::geometry::norm_deg(o.body_server_deg + 180.0),
            })
            .collect(),
    };
    Placement {
        own,
        opponents,
        ball_server: to_server(ball),
        kick_off: kind == ScenarioKind::Match,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse() {
        for k in ScenarioKind::ALL {
            assert_eq!(k.name().parse::<ScenarioKind>(), Ok(k));
        }
        assert!("penalty".parse::<ScenarioKind>().is_err());
    }
}
