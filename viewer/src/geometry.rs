//! Field-frame geometry the viewer draws: pitch lines, goals, the vision cone, perceived
//! positions from polar coordinates, and the probability-circle radius of a quantised distance.
//!
//! Pure functions over numbers; the constants and the quantisation come from `touchline-sim`
//! so the drawing matches what the simulator (and rcssserver) computes.

use touchline_sim::field::{
    CENTER_CIRCLE_R, GOAL_AREA_LENGTH, GOAL_AREA_WIDTH, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH,
};
use touchline_sim::landmarks::{PITCH_HALF_LENGTH_M, PITCH_HALF_WIDTH_M};
use touchline_sim::quantize::{quantized_distance, rint, EPS};
use touchline_sim::vision::{Protocol, VisionParams};
use touchline_sim::ViewWidth;

/// Ball radius (`ball_size`, reference §3.1), metres.
pub const BALL_RADIUS_M: f64 = 0.085;
/// Player radius (`player_size`, reference §3.1), metres.
pub const PLAYER_RADIUS_M: f64 = 0.3;
/// Goal depth behind the goal line (reference §2), metres.
pub const GOAL_DEPTH_M: f64 = 2.44;
/// Default `goal_width` (reference §2), metres.
pub const GOAL_WIDTH_M: f64 = 14.02;
/// `quantize_step` for ball and players (reference §3.2).
pub const QUANTIZE_STEP: f64 = 0.1;
/// Step of the final rounding of every printed distance (reference §6.3), metres.
pub const DIST_PRINT_STEP_M: f64 = 0.1;
/// Directions are printed in whole degrees, so the true direction is within half a degree.
pub const DIR_HALF_STEP_DEG: f64 = 0.5;

/// A point in the field frame: x towards the right goal, y towards the bottom touchline.
pub type FieldPoint = [f64; 2];

/// A closed polygon through `corners` (the first point repeated at the end).
fn closed(corners: &[FieldPoint]) -> Vec<FieldPoint> {
    let mut strip = corners.to_vec();
    if let Some(first) = corners.first() {
        strip.push(*first);
    }
    strip
}

/// An axis-aligned rectangle from `x0..x1`, `y0..y1` as a closed strip.
fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<FieldPoint> {
    closed(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
}

/// A circle (or arc from `from_deg` to `to_deg`) of `segments` straight pieces.
pub fn arc(
    centre: FieldPoint,
    radius_m: f64,
    from_deg: f64,
    to_deg: f64,
    segments: usize,
) -> Vec<FieldPoint> {
    let segments = segments.max(1);
    (0..=segments)
        .map(|i| {
            let a = (from_deg + (to_deg - from_deg) * i as f64 / segments as f64).to_radians();
            [
                centre[0] + radius_m * a.cos(),
                centre[1] + radius_m * a.sin(),
            ]
        })
        .collect()
}

/// The pitch markings: outline, halfway line, centre circle, both penalty and goal areas.
pub fn pitch_lines() -> Vec<Vec<FieldPoint>> {
    let (hl, hw) = (PITCH_HALF_LENGTH_M, PITCH_HALF_WIDTH_M);
    let mut lines = vec![
        rect(-hl, hl, -hw, hw),
        vec![[0.0, -hw], [0.0, hw]],
        arc([0.0, 0.0], CENTER_CIRCLE_R, 0.0, 360.0, 64),
    ];
    for sign in [-1.0, 1.0] {
        let goal_line = sign * hl;
        let penalty = sign * (hl - PENALTY_AREA_LENGTH);
        let goal_area = sign * (hl - GOAL_AREA_LENGTH);
        lines.push(vec![
            [goal_line, -PENALTY_AREA_WIDTH / 2.0],
            [penalty, -PENALTY_AREA_WIDTH / 2.0],
            [penalty, PENALTY_AREA_WIDTH / 2.0],
            [goal_line, PENALTY_AREA_WIDTH / 2.0],
        ]);
        lines.push(vec![
            [goal_line, -GOAL_AREA_WIDTH / 2.0],
            [goal_area, -GOAL_AREA_WIDTH / 2.0],
            [goal_area, GOAL_AREA_WIDTH / 2.0],
            [goal_line, GOAL_AREA_WIDTH / 2.0],
        ]);
    }
    lines
}

/// The two goals: the mouth on the goal line and the net `GOAL_DEPTH_M` behind it (left, right).
pub fn goals() -> [Vec<FieldPoint>; 2] {
    let hl = PITCH_HALF_LENGTH_M;
    let hg = GOAL_WIDTH_M / 2.0;
    let goal = |sign: f64| {
        vec![
            [sign * hl, -hg],
            [sign * (hl + GOAL_DEPTH_M), -hg],
            [sign * (hl + GOAL_DEPTH_M), hg],
            [sign * hl, hg],
        ]
    };
    [goal(-1.0), goal(1.0)]
}

/// The point at `dist_m` in direction `dir_deg` relative to `head_dir_deg` (field frame) from
/// `observer`, as a `see` reports objects (positive directions clockwise on screen).
pub fn polar_to_field(
    observer: FieldPoint,
    head_dir_deg: f64,
    dist_m: f64,
    dir_deg: f64,
) -> FieldPoint {
    let a = (head_dir_deg + dir_deg).to_radians();
    [
        observer[0] + dist_m * a.cos(),
        observer[1] + dist_m * a.sin(),
    ]
}

/// Whether two printed distances are the same value (both are multiples of 0.1).
fn prints_as(printed_m: f64, perceived_m: f64) -> bool {
    (printed_m - perceived_m).abs() < DIST_PRINT_STEP_M / 100.0
}

/// The true distances (lo, hi) that the server's quantisation
/// `Q(exp(Q(ln(d + EPS), q)), 0.1)` prints as `perceived_m` (reference §6.3).
///
/// A printed value comes from one or more log steps `k·q` with `Q(exp(k·q), 0.1)` equal to it
/// (several below about 1 m, where the 0.1 rounding is coarser than the log step); each step
/// covers true distances `exp((k ± 1/2)·q)`. A value no step prints (a hand-written or
/// rounded percept) is given the step nearest to it.
pub fn distance_interval_m(perceived_m: f64, quantize_step: f64) -> (f64, f64) {
    let perceived_m = perceived_m.max(0.0);
    let q = quantize_step;
    let centre_k = rint((perceived_m + EPS).ln() / q);
    let mut ks = (-4..=4)
        .map(|offset| centre_k + f64::from(offset))
        .filter(|k| prints_as(quantized_distance((k * q).exp(), q), perceived_m));
    let first = ks.next();
    let last = ks.next_back().or(first);
    let (k_lo, k_hi) = match (first, last) {
        (Some(a), Some(b)) => (a, b),
        _ => (centre_k, centre_k),
    };
    let lo = ((k_lo - 0.5) * q).exp() - EPS;
    let hi = ((k_hi + 0.5) * q).exp() - EPS;
    (lo.max(0.0), hi)
}

/// The probability circle's radius around a perceived object (the paper's Fig. 2): the
/// object's own radius plus the largest distance between the printed position and a true
/// position the same `see` values allow (radial quantisation, and half a degree sideways).
pub fn probability_radius_m(perceived_m: f64, quantize_step: f64, object_radius_m: f64) -> f64 {
    let (lo, hi) = distance_interval_m(perceived_m, quantize_step);
    let radial = (hi - perceived_m).max(perceived_m - lo);
    let lateral = hi * DIR_HALF_STEP_DEG.to_radians().sin();
    object_radius_m + radial.max(lateral)
}

/// The vision cone as one closed strip: apex at `observer`, straight edges `length_m` long at
/// `head_dir_deg ± cone_width_deg / 2`, and the arc between them.
pub fn vision_cone(
    observer: FieldPoint,
    head_dir_deg: f64,
    cone_width_deg: f64,
    length_m: f64,
) -> Vec<FieldPoint> {
    let half = cone_width_deg / 2.0;
    let mut strip = vec![observer];
    strip.extend(arc(
        observer,
        length_m,
        head_dir_deg - half,
        head_dir_deg + half,
        32,
    ));
    strip.push(observer);
    strip
}

/// Euclidean distance between two points, metres.
pub fn distance_m(a: FieldPoint, b: FieldPoint) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The full view cone width (degrees) the server uses for a client of `protocol_version`
/// with view width `width` (reference §6.1: synch_see clients from version 18 on).
pub fn cone_width_deg(protocol_version: u32, width: ViewWidth) -> f64 {
    let protocol = if protocol_version >= 18 {
        Protocol::V19
    } else {
        Protocol::V15
    };
    VisionParams::default()
        .cone_width_rad(protocol, width)
        .to_degrees()
}
