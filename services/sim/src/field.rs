//! Field geometry compiled into rcssserver (pitch, areas, goal posts) and its helpers.

use crate::geom::Vec2;
use crate::params::ServerParams;

/// Pitch length (goal line to goal line), metres.
pub const PITCH_LENGTH: f64 = 105.0;
/// Pitch width (touchline to touchline), metres.
pub const PITCH_WIDTH: f64 = 68.0;
/// Margin around the pitch inside which players are kept, metres.
pub const PITCH_MARGIN: f64 = 5.0;
/// Centre circle radius, metres (also the set-play keep-away distance).
pub const CENTER_CIRCLE_R: f64 = 9.15;
/// Penalty area depth, metres.
pub const PENALTY_AREA_LENGTH: f64 = 16.5;
/// Penalty area width, metres.
pub const PENALTY_AREA_WIDTH: f64 = 40.32;
/// Goal area depth, metres.
pub const GOAL_AREA_LENGTH: f64 = 5.5;
/// Goal area width, metres.
pub const GOAL_AREA_WIDTH: f64 = 18.32;
/// Goal post radius, metres.
pub const GOAL_POST_RADIUS: f64 = 0.06;

/// Centres of the four goal posts: (+-(52.5 - 0.06), +-(goal_width/2 + 0.06)).
pub fn goal_posts(params: &ServerParams) -> [Vec2; 4] {
    let x = PITCH_LENGTH / 2.0 - GOAL_POST_RADIUS;
    let y = params.goal_width / 2.0 + GOAL_POST_RADIUS;
    [
        Vec2::new(x, -y),
        Vec2::new(x, y),
        Vec2::new(-x, -y),
        Vec2::new(-x, y),
    ]
}

/// Whether the ball at `pos` is at least partly in the penalty area in front of the goal at
/// `goal_x_sign * 52.5`: the server widens the area by the ball radius on every side.
pub fn ball_in_penalty_area(pos: Vec2, goal_x_sign: f64, ball_size: f64) -> bool {
    let x_in = pos.x * goal_x_sign;
    let near = PITCH_LENGTH / 2.0 - PENALTY_AREA_LENGTH - ball_size;
    let far = PITCH_LENGTH / 2.0 + ball_size;
    (near..=far).contains(&x_in) && pos.y.abs() <= PENALTY_AREA_WIDTH / 2.0 + ball_size
}
