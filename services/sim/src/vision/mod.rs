//! Player vision as rcssserver 19 produces it: which objects a player sees, with what detail,
//! as a typed [`Percept`] and as the byte-exact `see` text (reference §6).
//!
//! The module is decoupled from the simulator's world types: the caller describes the observer
//! ([`Observer`]) and the other objects ([`Scene`]) with the small input types below, and owns
//! the output buffers ([`Percept`], `String`), so a steady-state call allocates nothing.
//!
//! Submodules: [`text`] prints `see` messages, [`body`] builds `sense_body`, [`schedule`]
//! says in which cycles (and when within a cycle) sees are sent, [`glue`] builds the inputs
//! from the simulator's `World`.

pub mod body;
pub mod glue;
pub mod schedule;
pub mod text;

use crate::landmarks::PITCH_HALF_WIDTH_M;
use crate::landmarks::{LandmarkId, LandmarkKind, LineId, LANDMARKS, PITCH_HALF_LENGTH_M};
use crate::quantize::{
    normalize_angle_rad, quantize, quantize_steps_fast, quantized_distance_focus,
    quantized_line_distance, rad_to_deg_round, rint, DEG2RAD, EPS, RAD2DEG,
};
use crate::rng::SimRng;
use std::f64::consts::PI;

pub use crate::geom::Vec2;
pub use crate::ids::Side;
pub use crate::world::{ViewQuality, ViewWidth};

/// The vision noise stream of player `side`/`unum` in a world seeded with `seed`: one stream
/// per player, so that what one player is shown never depends on how many sees the others
/// got (on a server they connect, and are sent sees, in an order and for a time no seed
/// fixes). The embedded runner and `sim serve` draw from the same streams.
pub fn draws_rng(seed: u64, side: Side, unum: u8) -> SimRng {
    let key = match side {
        Side::Left => 0u64,
        Side::Right => 16,
    } + u64::from(unum);
    SimRng::new(seed).fork(0x5ee).fork(key)
}

/// The word for a view width in `change_view` and `sense_body`.
pub fn view_width_name(width: ViewWidth) -> &'static str {
    match width {
        ViewWidth::Narrow => "narrow",
        ViewWidth::Normal => "normal",
        ViewWidth::Wide => "wide",
    }
}

/// The word for a view quality in `change_view` and `sense_body`.
pub fn view_quality_name(quality: ViewQuality) -> &'static str {
    match quality {
        ViewQuality::High => "high",
        ViewQuality::Low => "low",
    }
}

/// The client protocol family, as far as perception differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Protocol {
    /// Protocol 14..=17 (the reference runs used 15): sees every 150 ms on the 37.5 ms visual
    /// clock, 90 deg normal cone, team names hidden from 40 m, no focus point.
    V15,
    /// Protocol 18+ (the reference runs used 19): synch_see, 120 deg normal cone every second
    /// cycle, team names always shown, `change_focus`, `focus_point` in sense_body.
    V19,
}

impl Protocol {
    /// Whether the server switches this client to synch_see at init (v18+).
    pub fn synch_see(self) -> bool {
        matches!(self, Protocol::V19)
    }
}

/// The perception parameters of `server_param` / `player_type` (reference §3.2), v19 defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct VisionParams {
    /// `visible_angle`: base cone width (deg).
    pub visible_angle_deg: f64,
    /// `visible_distance`: objects this close are sensed outside the cone (m).
    pub visible_distance_m: f64,
    /// `quantize_step`: log-distance step for ball and players.
    pub quantize_step: f64,
    /// `quantize_step_l`: log-distance step for flags, goals and lines.
    pub quantize_step_l: f64,
    /// Step of the direction change (deg), fixed at 0.1 in the server.
    pub dir_chg_step_deg: f64,
    /// Relative step of the distance change, fixed at 0.02 in the server.
    pub dist_chg_rel_step: f64,
    /// `unum_far_length` (m): the uniform number starts to disappear here.
    pub unum_far_length_m: f64,
    /// `unum_too_far_length` (m): the uniform number is never shown beyond.
    pub unum_too_far_length_m: f64,
    /// `team_far_length` for v18+ clients (m).
    pub team_far_length_m: f64,
    /// `team_too_far_length` for v18+ clients (m).
    pub team_too_far_length_m: f64,
    /// `team_far_length` for v<18 clients (m).
    pub team_far_length_v15_m: f64,
    /// `team_too_far_length` for v<18 clients (m).
    pub team_too_far_length_v15_m: f64,
    /// `ball_vel_far_length` (m).
    pub ball_vel_far_length_m: f64,
    /// `ball_vel_too_far_length` (m).
    pub ball_vel_too_far_length_m: f64,
    /// `flag_chg_far_length` (m).
    pub flag_chg_far_length_m: f64,
    /// `flag_chg_too_far_length` (m).
    pub flag_chg_too_far_length_m: f64,
    /// `player_max_observation_length` (m).
    pub player_max_observation_length_m: f64,
    /// `ball_max_observation_length` (m).
    pub ball_max_observation_length_m: f64,
    /// `flag_max_observation_length` (m).
    pub flag_max_observation_length_m: f64,
}

/// sqrt(105^2 + 68^2), printed by the server as 125.096.
fn pitch_diagonal_m() -> f64 {
    (105.0f64 * 105.0 + 68.0 * 68.0).sqrt()
}

impl Default for VisionParams {
    fn default() -> Self {
        let diag = pitch_diagonal_m();
        Self {
            visible_angle_deg: 90.0,
            visible_distance_m: 3.0,
            quantize_step: 0.1,
            quantize_step_l: 0.01,
            dir_chg_step_deg: 0.1,
            dist_chg_rel_step: 0.02,
            unum_far_length_m: 20.0,
            unum_too_far_length_m: 40.0,
            team_far_length_m: diag,
            team_too_far_length_m: diag,
            team_far_length_v15_m: 40.0,
            team_too_far_length_v15_m: 60.0,
            ball_vel_far_length_m: 20.0,
            ball_vel_too_far_length_m: 40.0,
            flag_chg_far_length_m: 20.0,
            flag_chg_too_far_length_m: 40.0,
            player_max_observation_length_m: diag,
            ball_max_observation_length_m: diag,
            flag_max_observation_length_m: diag,
        }
    }
}

impl VisionParams {
    /// The full view cone width (radians) for a protocol and view width (reference §6.1).
    pub fn cone_width_rad(&self, protocol: Protocol, width: ViewWidth) -> f64 {
        let base = self.visible_angle_deg * DEG2RAD;
        // The factors and their form (`/ 2.0`, `* (4.0 / 3.0)`) are those of Player::change_view.
        match (protocol.synch_see(), width) {
            (false, ViewWidth::Narrow) => base / 2.0,
            (false, ViewWidth::Normal) => base,
            (false, ViewWidth::Wide) => base * 2.0,
            (true, ViewWidth::Narrow) => base * (2.0 / 3.0),
            (true, ViewWidth::Normal) => base * (4.0 / 3.0),
            (true, ViewWidth::Wide) => base * (6.0 / 3.0),
        }
    }

    fn team_lengths(&self, protocol: Protocol) -> (f64, f64) {
        if protocol.synch_see() {
            (self.team_far_length_m, self.team_too_far_length_m)
        } else {
            (self.team_far_length_v15_m, self.team_too_far_length_v15_m)
        }
    }
}

/// The player whose view is computed, in the state after the latest step.
#[derive(Debug, Clone, PartialEq)]
pub struct Observer {
    /// Its team side.
    pub side: Side,
    /// Its uniform number (1..=11); the player with this side and number is not seen.
    pub unum: u8,
    /// The cycle number printed in the message.
    pub time: u32,
    /// Global position (m).
    pub pos_m: Vec2,
    /// Velocity after decay (m per cycle).
    pub vel_per_cycle: Vec2,
    /// Committed global body direction (deg).
    pub body_dir_deg: f64,
    /// Committed neck angle relative to the body (deg).
    pub neck_dir_deg: f64,
    /// Current view width.
    pub view_width: ViewWidth,
    /// Current view quality.
    pub view_quality: ViewQuality,
    /// Client protocol.
    pub protocol: Protocol,
    /// `change_focus` distance (m, v18+ only; 0 = the player's own position).
    pub focus_dist_m: f64,
    /// `change_focus` direction relative to the head (deg, v18+ only).
    pub focus_dir_deg: f64,
}

impl Observer {
    /// An observer at rest with normal/high view, neck 0 and no focus offset.
    pub fn new(
        side: Side,
        unum: u8,
        time: u32,
        pos_m: Vec2,
        body_dir_deg: f64,
        protocol: Protocol,
    ) -> Self {
        Self {
            side,
            unum,
            time,
            pos_m,
            vel_per_cycle: Vec2::default(),
            body_dir_deg,
            neck_dir_deg: 0.0,
            view_width: ViewWidth::Normal,
            view_quality: ViewQuality::High,
            protocol,
            focus_dist_m: 0.0,
            focus_dir_deg: 0.0,
        }
    }
}

/// The ball as the vision needs it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BallView {
    /// Global position (m).
    pub pos_m: Vec2,
    /// Velocity after decay (m per cycle).
    pub vel_per_cycle: Vec2,
}

/// Another player as the vision needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayerView {
    /// Team side.
    pub side: Side,
    /// Uniform number.
    pub unum: u8,
    /// Whether it is its team's goalie (`goalie` after the number).
    pub goalie: bool,
    /// Global position (m).
    pub pos_m: Vec2,
    /// Velocity after decay (m per cycle).
    pub vel_per_cycle: Vec2,
    /// Committed global body direction (deg).
    pub body_dir_deg: f64,
    /// Committed neck angle relative to its body (deg).
    pub neck_dir_deg: f64,
    /// The global point its arm points at (`pointto`), while pointing.
    pub arm_target_m: Option<Vec2>,
    /// Whether a tackle freeze is running (`t`).
    pub tackling: bool,
    /// Whether it kicked in this cycle (`k`, shown only when not tackling).
    pub kicked: bool,
}

impl PlayerView {
    /// A field player at rest, not pointing, not kicking.
    pub fn new(side: Side, unum: u8, pos_m: Vec2, body_dir_deg: f64) -> Self {
        Self {
            side,
            unum,
            goalie: false,
            pos_m,
            vel_per_cycle: Vec2::default(),
            body_dir_deg,
            neck_dir_deg: 0.0,
            arm_target_m: None,
            tackling: false,
            kicked: false,
        }
    }
}

/// Everything but the observer and the fixed landmarks.
#[derive(Debug, Clone, Copy, Default)]
pub struct Scene<'a> {
    /// The ball, if it is on the field.
    pub ball: Option<BallView>,
    /// The connected, enabled players (any order; the observer itself is skipped).
    pub players: &'a [PlayerView],
}

/// How the server's random choices (change info between 20 and 40 m, team and number
/// hiding, pointing noise) are made.
#[derive(Debug)]
pub enum Draws<'r> {
    /// Drawn from the simulator's seeded stream, as the server draws them.
    Random(&'r mut SimRng),
    /// Every uncertain detail is kept (as if the server never dropped); no pointing noise.
    KeepAll,
    /// Every uncertain detail is dropped (as if the server always dropped); no pointing noise.
    DropAll,
}

impl Draws<'_> {
    /// The server's `decide(prob)`: certain outside (0, 1), drawn inside.
    fn decide(&mut self, prob: f64) -> bool {
        if prob >= 1.0 {
            return true;
        }
        if prob <= 0.0 || prob.is_nan() {
            return false;
        }
        match self {
            Draws::Random(rng) => rng.chance(prob),
            Draws::KeepAll => false,
            Draws::DropAll => true,
        }
    }

    /// `decide((qd - far) / (too_far - far))` (reference §6.2), without the division when the
    /// outcome is certain (the comparisons give the same answers as the quotient would).
    #[inline]
    fn decide_far(&mut self, quant_dist: f64, far: f64, too_far: f64) -> bool {
        if too_far > far {
            let over = quant_dist - far;
            if over <= 0.0 {
                return false;
            }
            if over >= too_far - far {
                return true;
            }
        }
        self.decide(drop_prob(quant_dist, far, too_far))
    }

    fn normal(&mut self, mean: f64, std_dev: f64) -> f64 {
        match self {
            Draws::Random(rng) => rng.normal(mean, std_dev),
            Draws::KeepAll | Draws::DropAll => mean,
        }
    }
}

/// How much of the view to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detail {
    /// Everything the server sends: landmarks, ball, players, lines.
    #[default]
    Full,
    /// Only the ball and the players (for scripted opponents that ignore landmarks); not a
    /// faithful `see`, and [`text::write_see`] prints only what is there.
    MovingOnly,
}

/// Distance and direction change of a seen object (reference §6.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    /// Quantised radial speed (m per cycle, as printed).
    pub dist_chg_m: f64,
    /// Quantised angular speed (deg per cycle, as printed).
    pub dir_chg_deg: f64,
}

/// How a seen landmark is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlagName {
    /// In the cone: the landmark is identified.
    Known(LandmarkId),
    /// Sensed within `visible_distance` outside the cone: `(F)`, identity unknown.
    CloseFlag,
    /// Sensed within `visible_distance` outside the cone: `(G)`, identity unknown.
    CloseGoal,
}

/// A seen flag or goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenFlag {
    /// Its name as the player learns it.
    pub name: FlagName,
    /// Quantised distance (m); `None` in low quality.
    pub dist_m: Option<f64>,
    /// Direction relative to the head (whole deg, positive clockwise on screen).
    pub dir_deg: i32,
    /// Change information, when given.
    pub change: Option<Change>,
}

/// The seen ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenBall {
    /// Sensed outside the cone within `visible_distance`: `(B)`.
    pub close: bool,
    /// Quantised distance (m); `None` in low quality.
    pub dist_m: Option<f64>,
    /// Direction relative to the head (whole deg).
    pub dir_deg: i32,
    /// Change information, when given.
    pub change: Option<Change>,
}

/// What the player learns about who a seen player is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlayerIdentity {
    /// Sensed outside the cone within `visible_distance`: `(P)`.
    Close,
    /// Team hidden: `(p)`.
    Unknown,
    /// Team shown, number hidden: `(p "TEAM")`.
    Team(Side),
    /// Team and number shown: `(p "TEAM" UNUM [goalie])`.
    Full {
        /// Team side.
        side: Side,
        /// Uniform number.
        unum: u8,
        /// Whether the goalie tag is shown.
        goalie: bool,
    },
}

/// The visible action flag of a seen player.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeenAction {
    /// Nothing shown.
    #[default]
    None,
    /// `k`: it kicked this cycle.
    Kicked,
    /// `t`: it is tackling.
    Tackling,
}

/// A seen player.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenPlayer {
    /// Who it is, as far as shown.
    pub identity: PlayerIdentity,
    /// Quantised distance (m); `None` in low quality.
    pub dist_m: Option<f64>,
    /// Direction relative to the head (whole deg).
    pub dir_deg: i32,
    /// Change information (only with the full identity).
    pub change: Option<Change>,
    /// Its body direction relative to the observer's head (whole deg; full identity only).
    pub body_dir_deg: Option<i32>,
    /// Its head direction relative to the observer's head (whole deg; full identity only).
    pub head_dir_deg: Option<i32>,
    /// Its arm direction relative to the observer's head (whole deg), while it points.
    pub point_dir_deg: Option<i32>,
    /// `t` / `k` flag.
    pub action: SeenAction,
}

/// A seen field line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenLine {
    /// Which line.
    pub line: LineId,
    /// Quantised distance along the line of sight (m); `None` in low quality.
    pub dist_m: Option<f64>,
    /// Angle between the line of sight and the line (whole deg).
    pub dir_deg: i32,
}

/// One `see` message in typed form; reuse one value per player across cycles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Percept {
    /// The cycle number.
    pub time: u32,
    /// Flags and goals in server order.
    pub flags: Vec<SeenFlag>,
    /// The ball, if seen.
    pub ball: Option<SeenBall>,
    /// Players in server order (left 1..11, then right 1..11).
    pub players: Vec<SeenPlayer>,
    /// Seen lines (one inside the pitch, up to two outside).
    pub lines: Vec<SeenLine>,
    /// Whether the message is a high- or low-quality one.
    pub quality: ViewQuality,
}

impl Percept {
    /// Empties the percept, keeping its buffers.
    pub fn clear(&mut self) {
        self.flags.clear();
        self.ball = None;
        self.players.clear();
        self.lines.clear();
    }

    /// Number of objects in the message.
    pub fn object_count(&self) -> usize {
        self.flags.len() + usize::from(self.ball.is_some()) + self.players.len() + self.lines.len()
    }
}

/// The observer's pose prepared once per call.
struct Eye {
    pos: Vec2,
    vel: Vec2,
    body_rad: f64,
    neck_rad: f64,
    half_cone_rad: f64,
    /// cos and sin of the half cone, for the cone tests.
    cos_half: f64,
    sin_half: f64,
    head_cos: f64,
    head_sin: f64,
    visible_distance2: f64,
    high: bool,
    focus: Vec2,
}

impl Eye {
    fn new(params: &VisionParams, tables: &Tables, obs: &Observer) -> Self {
        let body_rad = obs.body_dir_deg * DEG2RAD;
        let neck_rad = obs.neck_dir_deg * DEG2RAD;
        let half_cone = tables.half_cone(obs.protocol, obs.view_width);
        let head = body_rad + neck_rad;
        let focus = if obs.protocol.synch_see() && obs.focus_dist_m != 0.0 {
            let dir = head + obs.focus_dir_deg * DEG2RAD;
            Vec2::new(
                obs.pos_m.x + obs.focus_dist_m * dir.cos(),
                obs.pos_m.y + obs.focus_dist_m * dir.sin(),
            )
        } else {
            obs.pos_m
        };
        Self {
            pos: obs.pos_m,
            vel: obs.vel_per_cycle,
            body_rad,
            neck_rad,
            half_cone_rad: half_cone.rad,
            cos_half: half_cone.cos,
            sin_half: half_cone.sin,
            head_cos: head.cos(),
            head_sin: head.sin(),
            visible_distance2: params.visible_distance_m * params.visible_distance_m,
            high: obs.view_quality == ViewQuality::High,
            focus,
        }
    }

    /// `calcRadDir`: the direction of `p` relative to the head, in the server's float steps.
    #[inline]
    fn rad_dir(&self, p: Vec2) -> f64 {
        let th = (p.y - self.pos.y).atan2(p.x - self.pos.x);
        normalize_angle_rad(normalize_angle_rad(th - self.body_rad) - self.neck_rad)
    }

    /// Cheap, conservative test without a square root: `true` only if the object at
    /// (`dx`, `dy`) from the eye is certainly outside the cone.
    #[inline]
    fn surely_outside_cone(&self, dx: f64, dy: f64, dist2: f64) -> bool {
        if self.half_cone_rad >= PI {
            return false;
        }
        // Outside iff along < c * dist, with c slightly below cos(half) for safety.
        let along = dx * self.head_cos + dy * self.head_sin;
        let c = self.cos_half - 1e-9;
        if c >= 0.0 {
            along < 0.0 || along * along < c * c * dist2
        } else {
            along < 0.0 && along * along > c * c * dist2
        }
    }

    /// Whether the object at `p` (`dx`, `dy`, `dist` from the eye) is in the cone, and its
    /// rounded direction: the server's `calcRadDir` decisions, taken from the object's
    /// position relative to the head and exact half-degree boundary vectors, falling back to
    /// the server's own float steps when the object is within 1e-9 rad of a boundary.
    #[inline]
    fn locate(&self, tables: &Tables, p: Vec2, dx: f64, dy: f64, dist: f64) -> (bool, i32) {
        const MARGIN: f64 = 1e-9;
        let lx = dx * self.head_cos + dy * self.head_sin;
        let ly = dy * self.head_cos - dx * self.head_sin;
        let m = MARGIN * dist;
        let in_cone = if self.half_cone_rad <= PI * 0.5 {
            // dist * sin(half - |theta|): positive inside the cone.
            let s = lx * self.sin_half - ly.abs() * self.cos_half;
            if s > m {
                Some(true)
            } else if s < -m {
                Some(false)
            } else {
                None
            }
        } else {
            None
        };
        let k = proposed_round_deg(tables, ly, lx);
        let dir = if (-179..=179).contains(&k) {
            let (lo_c, lo_s) = tables.half_degrees[(k + 180) as usize];
            let (hi_c, hi_s) = tables.half_degrees[(k + 181) as usize];
            // dist * sin(theta - boundary) for the boundaries k - 0.5 and k + 0.5 degrees.
            let above_lo = lo_c * ly - lo_s * lx;
            let below_hi = hi_c * ly - hi_s * lx;
            (above_lo > m && below_hi < -m).then_some(k)
        } else {
            None
        };
        match (in_cone, dir) {
            (Some(in_cone), Some(dir)) => (in_cone, dir),
            _ => {
                let ang = self.rad_dir(p);
                (ang.abs() < self.half_cone_rad, rad_to_deg_round(ang))
            }
        }
    }
}

/// A proposal for `rint(deg(atan2(y, x)))`, which [`Eye::locate`] then verifies exactly:
/// reduce to the first octant, read the rounded degree of the ratio off a 256-cell grid and
/// settle between the two candidates of the cell with one tangent comparison.
#[inline]
fn proposed_round_deg(tables: &Tables, y: f64, x: f64) -> i32 {
    let ax = x.abs();
    let ay = y.abs();
    let (num, den) = if ax >= ay { (ay, ax) } else { (ax, ay) };
    let z = if den > 0.0 { num / den } else { 0.0 };
    let cell = ((z * OCTANT_CELLS as f64) as usize).min(OCTANT_CELLS);
    let g = tables.octant_grid[cell];
    let mut deg = i32::from(g) + i32::from(z >= tables.octant_bounds[usize::from(g)]);
    if ay > ax {
        deg = 90 - deg;
    }
    if x < 0.0 {
        deg = 180 - deg;
    }
    if y < 0.0 {
        -deg
    } else {
        deg
    }
}

/// Cells of the octant grid of [`proposed_round_deg`] (each spans less than 0.23 deg).
const OCTANT_CELLS: usize = 256;

/// Precomputed values shared by all observers (built once per [`Vision`]).
#[derive(Debug, Clone)]
struct Tables {
    /// cos and sin of (i - 180.5) degrees, i = 0..=361: the rounding boundaries of directions.
    half_degrees: Box<[(f64, f64)]>,
    /// rint(deg(atan(i / 256))) for i = 0..=256.
    octant_grid: Box<[u8]>,
    /// tan((j + 0.5) deg) for j = 0..=45.
    octant_bounds: Box<[f64]>,
    /// Half cone angles by (synch_see, view width).
    half_cones: [[HalfCone; 3]; 2],
    /// Quantised distances for ball and players.
    moving: DistTable,
    /// Quantised distances for flags and goals.
    landmark: DistTable,
}

impl Tables {
    fn new(params: &VisionParams) -> Self {
        let half_degrees = (0..=361)
            .map(|i| {
                let a = (f64::from(i) - 180.5) * DEG2RAD;
                (a.cos(), a.sin())
            })
            .collect();
        let octant_grid = (0..=OCTANT_CELLS)
            .map(|i| rint((i as f64 / OCTANT_CELLS as f64).atan() * RAD2DEG) as u8)
            .collect();
        let octant_bounds = (0..=45)
            .map(|j| ((f64::from(j) + 0.5) * DEG2RAD).tan())
            .collect();
        let half_cone = |protocol, width| {
            let rad = params.cone_width_rad(protocol, width) * 0.5;
            HalfCone {
                rad,
                cos: rad.cos(),
                sin: rad.sin(),
            }
        };
        let widths = [ViewWidth::Narrow, ViewWidth::Normal, ViewWidth::Wide];
        let half_cones = [Protocol::V15, Protocol::V19].map(|p| widths.map(|w| half_cone(p, w)));
        Self {
            half_degrees,
            half_cones,
            octant_grid,
            octant_bounds,
            moving: DistTable::new(params.quantize_step),
            landmark: DistTable::new(params.quantize_step_l),
        }
    }
}

/// Half a view cone with its cosine and sine.
#[derive(Debug, Clone, Copy)]
struct HalfCone {
    rad: f64,
    cos: f64,
    sin: f64,
}

impl Tables {
    fn half_cone(&self, protocol: Protocol, width: ViewWidth) -> HalfCone {
        let w = match width {
            ViewWidth::Narrow => 0,
            ViewWidth::Normal => 1,
            ViewWidth::Wide => 2,
        };
        self.half_cones[usize::from(protocol.synch_see())][w]
    }
}

/// `Q(exp(k q), 0.1)` for every integer k a distance in [0, 200] m can give, computed with
/// the server's operations so a lookup equals [`quantized_distance`] bit for bit.
#[derive(Debug, Clone)]
struct DistTable {
    q: f64,
    inv_q: f64,
    k_min: i64,
    values: Box<[f64]>,
}

impl DistTable {
    fn new(q: f64) -> Self {
        let k_min = (EPS.ln() / q).floor() as i64 - 1;
        let k_max = (200f64.ln() / q).ceil() as i64 + 1;
        let values = (k_min..=k_max)
            .map(|k| quantize((k as f64 * q).exp(), 0.1))
            .collect();
        Self {
            q,
            inv_q: 1.0 / q,
            k_min,
            values,
        }
    }

    #[inline]
    fn get(&self, dist_m: f64) -> f64 {
        let k = quantize_steps_fast((dist_m + EPS).ln(), self.q, self.inv_q);
        let idx = k as i64 - self.k_min;
        match usize::try_from(idx).ok().and_then(|i| self.values.get(i)) {
            Some(&v) => v,
            None => quantize((k * self.q).exp(), 0.1),
        }
    }
}

/// Decides and quantises change information.
fn calc_change(
    params: &VisionParams,
    eye: &Eye,
    obj_vel: Vec2,
    obj_pos: Vec2,
    dist: f64,
    quant_dist: f64,
) -> Change {
    if dist == 0.0 {
        return Change {
            dist_chg_m: 0.0,
            dir_chg_deg: 0.0,
        };
    }
    // Same operations in the same order as VisualSenderPlayerV1::calcVel.
    let vx = obj_vel.x - eye.vel.x;
    let vy = obj_vel.y - eye.vel.y;
    let ex = (obj_pos.x - eye.pos.x) / dist;
    let ey = (obj_pos.y - eye.pos.y) / dist;
    let dist_chg = vx * ex + vy * ey;
    let mut dir_chg = vy * ex - vx * ey;
    dir_chg /= dist;
    dir_chg *= RAD2DEG;
    let dir_chg = if dir_chg == 0.0 {
        0.0
    } else {
        quantize(dir_chg, params.dir_chg_step_deg)
    };
    Change {
        dist_chg_m: quant_dist * quantize(dist_chg / dist, params.dist_chg_rel_step),
        dir_chg_deg: dir_chg,
    }
}

/// [`calc_change`] for a resting object seen by a resting observer, without its divisions:
/// every product is a zero whose sign follows the unit vector, so the distance change is -0
/// exactly when both components point negative, and the direction change is +0.
#[inline]
fn resting_change(dx: f64, dy: f64, quant_dist: f64) -> Change {
    let zero = if dx < 0.0 && dy < 0.0 { -0.0 } else { 0.0 };
    Change {
        dist_chg_m: quant_dist * zero,
        dir_chg_deg: 0.0,
    }
}

/// Probability of dropping a detail: `(qd - far) / (too_far - far)` (reference §6.2).
#[inline]
fn drop_prob(quant_dist: f64, far: f64, too_far: f64) -> f64 {
    (quant_dist - far) / (too_far - far)
}

/// Up to this many players are put into server order without allocating (22 are possible).
const MAX_SORTED_PLAYERS: usize = 32;

/// Vision with its parameters; cheap to share, holds no per-player state.
#[derive(Debug, Clone)]
pub struct Vision {
    params: VisionParams,
    tables: Tables,
}

impl Default for Vision {
    fn default() -> Self {
        Self::new(VisionParams::default())
    }
}

impl Vision {
    /// Vision with the given parameters (builds small lookup tables, about 30 KB).
    pub fn new(params: VisionParams) -> Self {
        let tables = Tables::new(&params);
        Self { params, tables }
    }

    /// The parameters in use.
    pub fn params(&self) -> &VisionParams {
        &self.params
    }

    /// Computes what `observer` sees of `scene` into `out` (cleared first).
    ///
    /// Cheap per-cycle use: keep one `Percept` per player and pass it back every cycle
    /// (its vectors keep their capacity, so nothing is allocated after the first call); ask
    /// [`schedule::sees_in_cycle`] first and call this only in cycles with a see; use
    /// [`Detail::MovingOnly`] for opponents that ignore landmarks; print text with
    /// [`text::write_see`] into a reused `String` only when text is wanted.
    pub fn see(
        &self,
        observer: &Observer,
        scene: &Scene<'_>,
        detail: Detail,
        draws: &mut Draws<'_>,
        out: &mut Percept,
    ) {
        out.clear();
        out.time = observer.time;
        out.quality = observer.view_quality;
        let eye = Eye::new(&self.params, &self.tables, observer);
        if detail == Detail::Full {
            self.see_landmarks(&eye, draws, out);
        }
        if let Some(ball) = &scene.ball {
            out.ball = self.see_ball(&eye, ball, draws);
        }
        self.see_players(&eye, observer, scene.players, draws, out);
        if detail == Detail::Full {
            self.see_lines(&eye, out);
        }
    }

    fn see_landmarks(&self, eye: &Eye, draws: &mut Draws<'_>, out: &mut Percept) {
        let p = &self.params;
        for (index, lm) in LANDMARKS.iter().enumerate() {
            let pos = Vec2::new(lm.x_m, lm.y_m);
            let dx = pos.x - eye.pos.x;
            let dy = pos.y - eye.pos.y;
            let dist2 = dx * dx + dy * dy;
            if dist2 > eye.visible_distance2 && eye.surely_outside_cone(dx, dy, dist2) {
                continue;
            }
            let dist = dist2.sqrt();
            let (in_cone, dir_deg) = eye.locate(&self.tables, pos, dx, dy, dist);
            if in_cone && dist < p.flag_max_observation_length_m {
                let name = FlagName::Known(LandmarkId(index as u8));
                if !eye.high {
                    out.flags.push(SeenFlag {
                        name,
                        dist_m: None,
                        dir_deg,
                        change: None,
                    });
                    continue;
                }
                let qd = self.tables.landmark.get(dist);
                let change =
                    if draws.decide_far(qd, p.flag_chg_far_length_m, p.flag_chg_too_far_length_m) {
                        None
                    } else if eye.vel.x == 0.0 && eye.vel.y == 0.0 {
                        Some(resting_change(dx, dy, qd))
                    } else {
                        Some(calc_change(p, eye, Vec2::default(), pos, dist, qd))
                    };
                out.flags.push(SeenFlag {
                    name,
                    dist_m: Some(qd),
                    dir_deg,
                    change,
                });
            } else if dist2 <= eye.visible_distance2 {
                let name = match lm.kind {
                    LandmarkKind::Flag => FlagName::CloseFlag,
                    LandmarkKind::Goal => FlagName::CloseGoal,
                };
                let dist_m = eye.high.then(|| self.tables.landmark.get(dist));
                out.flags.push(SeenFlag {
                    name,
                    dist_m,
                    dir_deg,
                    change: None,
                });
            }
        }
    }

    /// Quantised distance of a moving object (the v18+ focus formula, reference §6.3).
    #[inline]
    fn moving_quant_dist(&self, eye: &Eye, pos: Vec2, dist: f64) -> f64 {
        if eye.focus == eye.pos {
            self.tables.moving.get(dist)
        } else {
            let fx = pos.x - eye.focus.x;
            let fy = pos.y - eye.focus.y;
            let focus_dist = (fx * fx + fy * fy).sqrt();
            quantized_distance_focus(dist, focus_dist, self.params.quantize_step)
        }
    }

    fn see_ball(&self, eye: &Eye, ball: &BallView, draws: &mut Draws<'_>) -> Option<SeenBall> {
        let p = &self.params;
        let dx = ball.pos_m.x - eye.pos.x;
        let dy = ball.pos_m.y - eye.pos.y;
        let dist2 = dx * dx + dy * dy;
        if dist2 > eye.visible_distance2 && eye.surely_outside_cone(dx, dy, dist2) {
            return None;
        }
        let dist = dist2.sqrt();
        let (in_cone, dir_deg) = eye.locate(&self.tables, ball.pos_m, dx, dy, dist);
        if in_cone && dist < p.ball_max_observation_length_m {
            if !eye.high {
                return Some(SeenBall {
                    close: false,
                    dist_m: None,
                    dir_deg,
                    change: None,
                });
            }
            let qd = self.moving_quant_dist(eye, ball.pos_m, dist);
            let change =
                if draws.decide_far(qd, p.ball_vel_far_length_m, p.ball_vel_too_far_length_m) {
                    None
                } else {
                    Some(calc_change(
                        p,
                        eye,
                        ball.vel_per_cycle,
                        ball.pos_m,
                        dist,
                        qd,
                    ))
                };
            Some(SeenBall {
                close: false,
                dist_m: Some(qd),
                dir_deg,
                change,
            })
        } else if dist2 <= eye.visible_distance2 {
            Some(SeenBall {
                close: true,
                dist_m: eye
                    .high
                    .then(|| self.moving_quant_dist(eye, ball.pos_m, dist)),
                dir_deg,
                change: None,
            })
        } else {
            None
        }
    }

    fn see_players(
        &self,
        eye: &Eye,
        obs: &Observer,
        players: &[PlayerView],
        draws: &mut Draws<'_>,
        out: &mut Percept,
    ) {
        // Visit in server order (left 1..11, right 1..11) so that random draws happen in the
        // server's order too, whatever order the caller keeps its players in.
        let sorted = players
            .windows(2)
            .all(|w| (w[0].side, w[0].unum) <= (w[1].side, w[1].unum));
        if sorted || players.len() > MAX_SORTED_PLAYERS {
            for pl in players {
                self.see_player(eye, obs, pl, draws, out);
            }
        } else {
            let mut order = [0u8; MAX_SORTED_PLAYERS];
            let n = players.len().min(order.len());
            for (i, slot) in order.iter_mut().enumerate().take(n) {
                *slot = i as u8;
            }
            order[..n]
                .sort_unstable_by_key(|&i| (players[i as usize].side, players[i as usize].unum));
            for &i in &order[..n] {
                self.see_player(eye, obs, &players[i as usize], draws, out);
            }
        }
    }

    fn see_player(
        &self,
        eye: &Eye,
        obs: &Observer,
        pl: &PlayerView,
        draws: &mut Draws<'_>,
        out: &mut Percept,
    ) {
        if pl.side == obs.side && pl.unum == obs.unum {
            return;
        }
        let p = &self.params;
        let dx = pl.pos_m.x - eye.pos.x;
        let dy = pl.pos_m.y - eye.pos.y;
        let dist2 = dx * dx + dy * dy;
        if dist2 > eye.visible_distance2 && eye.surely_outside_cone(dx, dy, dist2) {
            return;
        }
        let dist = dist2.sqrt();
        let (in_cone, dir_deg) = eye.locate(&self.tables, pl.pos_m, dx, dy, dist);
        let mut seen = SeenPlayer {
            identity: PlayerIdentity::Close,
            dist_m: None,
            dir_deg,
            change: None,
            body_dir_deg: None,
            head_dir_deg: None,
            point_dir_deg: None,
            action: SeenAction::None,
        };
        if in_cone && dist < p.player_max_observation_length_m {
            let (team_far, team_too_far) = p.team_lengths(obs.protocol);
            let qd = self.moving_quant_dist(eye, pl.pos_m, dist);
            // Low quality draws on the quantised distance too (sendLowPlayer).
            if draws.decide_far(qd, team_far, team_too_far) {
                seen.identity = PlayerIdentity::Unknown;
                seen.dist_m = eye.high.then_some(qd);
                out.players.push(seen);
                return;
            }
            let unum_hidden =
                draws.decide(drop_prob(qd, p.unum_far_length_m, p.unum_too_far_length_m));
            seen.identity = if unum_hidden {
                PlayerIdentity::Team(pl.side)
            } else {
                PlayerIdentity::Full {
                    side: pl.side,
                    unum: pl.unum,
                    goalie: pl.goalie,
                }
            };
            if !eye.high {
                out.players.push(seen);
                return;
            }
            seen.dist_m = Some(qd);
            if !unum_hidden {
                seen.change = Some(calc_change(p, eye, pl.vel_per_cycle, pl.pos_m, dist, qd));
                let other_body = pl.body_dir_deg * DEG2RAD;
                let other_neck = pl.neck_dir_deg * DEG2RAD;
                seen.body_dir_deg = Some(rad_to_deg_round(normalize_angle_rad(
                    other_body - eye.body_rad - eye.neck_rad,
                )));
                seen.head_dir_deg = Some(rad_to_deg_round(normalize_angle_rad(
                    other_neck + other_body - eye.body_rad - eye.neck_rad,
                )));
            }
            if let Some(target) = pl.arm_target_m {
                seen.point_dir_deg = Some(self.point_dir(eye, obs.protocol, pl, target, draws));
            }
            seen.action = if pl.tackling {
                SeenAction::Tackling
            } else if pl.kicked {
                SeenAction::Kicked
            } else {
                SeenAction::None
            };
            out.players.push(seen);
        } else if dist2 <= eye.visible_distance2 {
            seen.dist_m = eye
                .high
                .then(|| self.moving_quant_dist(eye, pl.pos_m, dist));
            out.players.push(seen);
        }
    }

    /// `calcPointDir`: the arm direction relative to the observer's head plus Gaussian noise
    /// growing with (distance / team_too_far_length)^4 (reference §6.2).
    fn point_dir(
        &self,
        eye: &Eye,
        protocol: Protocol,
        pl: &PlayerView,
        target: Vec2,
        draws: &mut Draws<'_>,
    ) -> i32 {
        let other_body = pl.body_dir_deg * DEG2RAD;
        let other_neck = pl.neck_dir_deg * DEG2RAD;
        let head = other_body + other_neck;
        let rel = normalize_angle_rad((target.y - pl.pos_m.y).atan2(target.x - pl.pos_m.x) - head);
        let dir = rel + other_neck + other_body - eye.body_rad - eye.neck_rad;
        let (_, team_too_far) = self.params.team_lengths(protocol);
        let dx = pl.pos_m.x - eye.pos.x;
        let dy = pl.pos_m.y - eye.pos.y;
        let mut sigma = (dx * dx + dy * dy).sqrt() / team_too_far;
        sigma = sigma.powi(4);
        let min_noise = 2.5 * DEG2RAD * 0.5;
        sigma *= PI - min_noise;
        sigma += min_noise;
        rad_to_deg_round(normalize_angle_rad(draws.normal(dir, sigma)))
    }

    fn see_lines(&self, eye: &Eye, out: &mut Percept) {
        let inside = eye.pos.x.abs() < PITCH_HALF_LENGTH_M && eye.pos.y.abs() < PITCH_HALF_WIDTH_M;
        let max_lines = if inside { 1 } else { 2 };
        for line in LineId::ALL {
            if out.lines.len() >= max_lines {
                break;
            }
            if let Some(seen) = self.see_line(eye, line) {
                out.lines.push(seen);
            }
        }
    }

    /// `sendLine`: a line is seen where the line of sight meets it (reference §6.2).
    fn see_line(&self, eye: &Eye, line: LineId) -> Option<SeenLine> {
        let (l, w) = (PITCH_HALF_LENGTH_M, PITCH_HALF_WIDTH_M);
        let (normal, player_to_line, vertical) = match line {
            LineId::Left => {
                let n = if eye.pos.x < -l { 0.0 } else { PI };
                (n, -l - eye.pos.x, true)
            }
            LineId::Right => {
                let n = if eye.pos.x > l { PI } else { 0.0 };
                (n, l - eye.pos.x, true)
            }
            LineId::Top => {
                let n = if eye.pos.y < -w { PI * 0.5 } else { -PI * 0.5 };
                (n, -w - eye.pos.y, false)
            }
            LineId::Bottom => {
                let n = if eye.pos.y > w { -PI * 0.5 } else { PI * 0.5 };
                (n, w - eye.pos.y, false)
            }
        };
        let (start, stop) = if vertical { (-w, w) } else { (-l, l) };
        let sight = normalize_angle_rad(normal - eye.body_rad - eye.neck_rad);
        if sight.abs() >= PI * 0.5 {
            return None;
        }
        let mut intersect = player_to_line * sight.tan();
        // The y axis points down, hence the sign flip for vertical lines (server comment).
        if vertical {
            intersect = eye.pos.y - intersect;
        } else {
            intersect += eye.pos.x;
        }
        if intersect < start || intersect > stop {
            return None;
        }
        let dir_deg = if sight > 0.0 {
            rad_to_deg_round(sight - PI * 0.5)
        } else {
            rad_to_deg_round(sight + PI * 0.5)
        };
        let dist_m = eye
            .high
            .then(|| quantized_line_distance(sight, player_to_line, self.params.quantize_step_l));
        Some(SeenLine {
            line,
            dist_m,
            dir_deg,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quantize::quantized_distance;

    fn observer(rng: &mut SimRng, protocol: Protocol, width: ViewWidth) -> Observer {
        let mut obs = Observer::new(
            Side::Left,
            1,
            0,
            Vec2::new(rng.uniform(-57.0, 57.0), rng.uniform(-39.0, 39.0)),
            rng.uniform(-180.0, 180.0),
            protocol,
        );
        obs.neck_dir_deg = rng.uniform(-90.0, 90.0);
        obs.view_width = width;
        obs
    }

    #[test]
    fn fast_direction_and_cone_equal_the_server_steps() {
        let params = VisionParams::default();
        let tables = Tables::new(&params);
        let mut rng = SimRng::new(11);
        for i in 0..20_000 {
            let protocol = if i % 2 == 0 {
                Protocol::V15
            } else {
                Protocol::V19
            };
            let width = [ViewWidth::Narrow, ViewWidth::Normal, ViewWidth::Wide][i % 3];
            let obs = observer(&mut rng, protocol, width);
            let eye = Eye::new(&params, &tables, &obs);
            // Random points, plus points on the exact rounding and cone boundaries.
            let mut points = vec![Vec2::new(
                rng.uniform(-60.0, 60.0),
                rng.uniform(-40.0, 40.0),
            )];
            let head = obs.body_dir_deg + obs.neck_dir_deg;
            let on_boundary = (rng.below(360) as f64 - 180.0) + 0.5;
            let half_deg = eye.half_cone_rad * RAD2DEG;
            for rel in [on_boundary, half_deg, -half_deg] {
                let a = (head + rel) * DEG2RAD;
                let r = rng.uniform(0.5, 60.0);
                points.push(Vec2::new(
                    obs.pos_m.x + r * a.cos(),
                    obs.pos_m.y + r * a.sin(),
                ));
            }
            points.push(obs.pos_m);
            for p in points {
                let dx = p.x - obs.pos_m.x;
                let dy = p.y - obs.pos_m.y;
                let dist = (dx * dx + dy * dy).sqrt();
                let ang = eye.rad_dir(p);
                let exact = (ang.abs() < eye.half_cone_rad, rad_to_deg_round(ang));
                assert_eq!(eye.locate(&tables, p, dx, dy, dist), exact, "{obs:?} {p:?}");
                let along = dx * eye.head_cos + dy * eye.head_sin;
                if eye.surely_outside_cone(dx, dy, dist * dist) {
                    assert!(!exact.0, "{obs:?} {p:?} {along}");
                }
            }
        }
    }

    #[test]
    fn distance_tables_equal_the_formula() {
        let params = VisionParams::default();
        let tables = Tables::new(&params);
        let mut d = 0.0;
        while d < 190.0 {
            assert_eq!(
                tables.moving.get(d).to_bits(),
                quantized_distance(d, 0.1).to_bits(),
                "{d}"
            );
            assert_eq!(
                tables.landmark.get(d).to_bits(),
                quantized_distance(d, 0.01).to_bits(),
                "{d}"
            );
            d += 0.000_97;
        }
    }

    #[test]
    fn resting_change_equals_the_general_formula() {
        let params = VisionParams::default();
        let tables = Tables::new(&params);
        let mut rng = SimRng::new(5);
        for _ in 0..10_000 {
            let obs = observer(&mut rng, Protocol::V19, ViewWidth::Normal);
            let eye = Eye::new(&params, &tables, &obs);
            let lm = &LANDMARKS[rng.below(55) as usize];
            let pos = Vec2::new(lm.x_m, lm.y_m);
            let dx = pos.x - eye.pos.x;
            let dy = pos.y - eye.pos.y;
            let dist = (dx * dx + dy * dy).sqrt();
            let qd = quantized_distance(dist, 0.01);
            let a = resting_change(dx, dy, qd);
            let b = calc_change(&params, &eye, Vec2::default(), pos, dist, qd);
            assert_eq!(a.dist_chg_m.to_bits(), b.dist_chg_m.to_bits());
            assert_eq!(a.dir_chg_deg.to_bits(), b.dir_chg_deg.to_bits());
        }
    }
}
