//! Shared fixtures: noiseless worlds in play_on and exact-value checks.

use touchline_sim::{PlayMode, PlayerId, Role, Side, Vec2, World, WorldConfig};

/// A noiseless world in play_on with the given players placed at rest (global coordinates).
pub fn world(players: &[(Side, u8, Role, Vec2, f64)], ball: Vec2, ball_vel: Vec2) -> World {
    let mut w = World::new(WorldConfig::noiseless());
    for &(side, unum, role, _, _) in players {
        w.add_player(id(side, unum), role).unwrap();
    }
    w.trainer_change_mode(PlayMode::PlayOn);
    w.trainer_move_ball(ball, ball_vel);
    for &(side, unum, _, pos, body) in players {
        w.trainer_move_player(id(side, unum), pos, Some(body), Some(Vec2::ZERO))
            .unwrap();
    }
    w
}

/// One left field player at `pos` facing `body`, ball at `ball` at rest.
pub fn solo(pos: Vec2, body: f64, ball: Vec2) -> World {
    world(
        &[(Side::Left, 1, Role::FieldPlayer, pos, body)],
        ball,
        Vec2::ZERO,
    )
}

pub fn id(side: Side, unum: u8) -> PlayerId {
    PlayerId::new(side, unum).unwrap()
}

pub fn l1() -> PlayerId {
    id(Side::Left, 1)
}

/// `actual` equals `expected` within `tol` (the values are computed by hand from the
/// formulas, so only float rounding may differ).
#[track_caller]
pub fn check_close(what: &str, actual: f64, expected: f64, tol: f64) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual}, expected {expected} (tolerance {tol})"
    );
}

#[track_caller]
pub fn check_vec(what: &str, actual: Vec2, expected: Vec2, tol: f64) {
    check_close(&format!("{what}.x"), actual.x, expected.x, tol);
    check_close(&format!("{what}.y"), actual.y, expected.y, tol);
}
