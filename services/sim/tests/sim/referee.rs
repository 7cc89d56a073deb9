//! The goalie's catch and the referee: goals, balls out, set plays, kick-off.

use crate::common::{check_close, check_vec, id, l1, world};
use touchline_sim::{
    Command, CommandOutcome, PlayMode, RefereeEvent, RefereeMode, Role, Side, Vec2, World,
    WorldConfig,
};

fn catch_scene() -> World {
    // sim-script.md 6.4: the right goalie at (48, 3) jumps to (47.337, 3.128).
    let ball = Vec2::new(46.959, 3.201);
    world(
        &[
            (Side::Left, 1, Role::FieldPlayer, Vec2::ZERO, 0.0),
            (Side::Right, 1, Role::Goalie, Vec2::new(48.0, 3.0), 180.0),
        ],
        ball,
        Vec2::new(-0.5, 0.1),
    )
}

#[test]
fn goalie_catch_jumps_to_the_ball_and_holds_it() {
    let r1 = id(Side::Right, 1);
    let mut w = catch_scene();
    let ball_before = w.ball().pos;
    let rel = ball_before - Vec2::new(48.0, 3.0);
    let dir = rel.dir_deg() - 180.0;
    assert_eq!(
        w.apply_command(r1, &Command::Catch { dir_deg: dir }),
        Ok(CommandOutcome::Executed)
    );
    w.step();
    let g = w.player(r1).unwrap();
    let expected = Vec2::new(48.0, 3.0) + rel.with_length(rel.length() - 0.385);
    check_vec("goalie", g.pos, expected, 1e-12);
    check_vec(
        "goalie near the sim-script spot",
        g.pos,
        Vec2::new(47.337, 3.128),
        1e-3,
    );
    check_close("body faces the ball", g.body_dir_deg, rel.dir_deg(), 1e-9);
    check_vec("goalie stopped", g.vel, Vec2::ZERO, 0.0);
    check_vec("ball stopped where it was", w.ball().pos, ball_before, 1e-9);
    check_vec("ball vel", w.ball().vel, Vec2::ZERO, 0.0);
    assert_eq!(w.ball_holder(), Some(r1));
    assert_eq!(w.play_mode(), PlayMode::FreeKick(Side::Right));
    // The held ball follows turns...
    w.apply_command(r1, &Command::Turn { moment_deg: 30.0 })
        .unwrap();
    w.step();
    let g = w.player(r1).unwrap();
    check_vec(
        "ball follows the turn",
        w.ball().pos,
        g.pos + Vec2::polar_deg(0.385, g.body_dir_deg),
        1e-12,
    );
    // ...and moves: `move -47 -2` of the right goalie lands at global (47, 2); 2 moves only.
    let out = w.apply_command(r1, &Command::Move { x: -47.0, y: -2.0 });
    assert_eq!(out, Ok(CommandOutcome::Executed));
    w.step();
    let g = w.player(r1).unwrap();
    check_vec("moved", g.pos, Vec2::new(47.0, 2.0), 0.0);
    check_vec(
        "ball follows the move",
        w.ball().pos,
        Vec2::new(47.0, 2.0) + Vec2::polar_deg(0.385, g.body_dir_deg),
        1e-12,
    );
    w.apply_command(r1, &Command::Move { x: -46.0, y: 0.0 })
        .unwrap();
    w.step();
    assert_eq!(
        w.apply_command(r1, &Command::Move { x: -45.0, y: 0.0 }),
        Ok(CommandOutcome::TooManyMoves)
    );
    w.step();
    check_vec(
        "third move refused",
        w.player(r1).unwrap().pos,
        Vec2::new(46.0, 0.0),
        0.0,
    );
    // A kick from the hands: dir_diff 0, dist_ball 0, so the full 2.7; play resumes.
    let body = w.player(r1).unwrap().body_dir_deg;
    let ball = w.ball().pos;
    w.apply_command(
        r1,
        &Command::Kick {
            power: 100.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    w.step();
    assert_eq!(w.ball_holder(), None);
    let a = Vec2::polar_deg(2.7, body);
    check_vec("kicked from the hands", w.ball().pos, ball + a, 1e-12);
}

#[test]
fn catch_fails_for_field_players_out_of_reach_and_during_the_ban() {
    let mut w = catch_scene();
    // A field player cannot catch.
    w.apply_command(l1(), &Command::Catch { dir_deg: 0.0 })
        .unwrap();
    w.step();
    let p = w.player(l1()).unwrap();
    assert!(p.flags.catch_fault);
    assert_eq!(p.counts.catch, 0);
    // Behind the goalie (outside the rectangle): fails and starts the 5-cycle ban.
    let r1 = id(Side::Right, 1);
    w.trainer_move_ball(Vec2::new(48.8, 3.0), Vec2::ZERO);
    w.trainer_move_player(r1, Vec2::new(48.0, 3.0), Some(180.0), Some(Vec2::ZERO))
        .unwrap();
    w.apply_command(r1, &Command::Catch { dir_deg: 0.0 })
        .unwrap();
    w.step();
    assert!(w.player(r1).unwrap().flags.catch_fault);
    assert_eq!(w.player(r1).unwrap().catch_ban_cycles, 4);
    // In front now, but banned.
    w.trainer_move_ball(Vec2::new(47.3, 3.0), Vec2::ZERO);
    w.apply_command(r1, &Command::Catch { dir_deg: 0.0 })
        .unwrap();
    w.step();
    assert!(w.player(r1).unwrap().flags.catch_fault);
    assert_eq!(w.ball_holder(), None);
    for _ in 0..3 {
        w.step();
    }
    w.apply_command(r1, &Command::Catch { dir_deg: 0.0 })
        .unwrap();
    w.step();
    assert_eq!(w.ball_holder(), Some(r1));
    assert_eq!(w.player(r1).unwrap().counts.catch, 2);
}

fn refereed(players: &[(Side, u8, Vec2)], ball: Vec2, ball_vel: Vec2) -> World {
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        ..WorldConfig::noiseless()
    });
    for &(side, unum, _) in players {
        w.add_player(id(side, unum), Role::FieldPlayer).unwrap();
    }
    w.trainer_change_mode(PlayMode::PlayOn);
    for &(side, unum, pos) in players {
        w.trainer_move_player(id(side, unum), pos, Some(0.0), Some(Vec2::ZERO))
            .unwrap();
    }
    w.trainer_move_ball(ball, ball_vel);
    w
}

/// The world `refereed` built, with `params` instead (same players, ball and mode).
fn rebuilt(w: World, params: touchline_sim::ServerParams) -> World {
    let mut out = World::new(WorldConfig {
        referee: RefereeMode::On,
        params,
        ..WorldConfig::noiseless()
    });
    for p in w.players() {
        out.add_player(p.id, p.role).unwrap();
    }
    out.trainer_change_mode(PlayMode::PlayOn);
    for p in w.players() {
        out.trainer_move_player(p.id, p.pos, Some(p.body_dir_deg), Some(Vec2::ZERO))
            .unwrap();
    }
    out.trainer_move_ball(w.ball().pos, w.ball().vel);
    out
}

#[test]
fn goal_scores_pauses_and_restarts_with_a_kick_off() {
    let mut w = refereed(
        &[
            (Side::Left, 1, Vec2::new(30.0, 0.0)),
            (Side::Right, 1, Vec2::new(-20.0, 5.0)),
        ],
        Vec2::new(50.0, 1.0),
        Vec2::new(2.0, 0.5),
    );
    w.step();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    w.step();
    assert_eq!(w.play_mode(), PlayMode::AfterGoal(Side::Left));
    assert_eq!(w.score().left, 1);
    assert_eq!(
        w.events(),
        &[
            RefereeEvent::Goal {
                side: Side::Left,
                count: 1
            },
            RefereeEvent::Mode(PlayMode::AfterGoal(Side::Left))
        ]
    );
    assert_eq!(w.events()[0].message(), "goal_l_1");
    assert_eq!(w.time(), 2);
    // The time stands still for the 50-cycle pause, then the right team kicks off.
    check_vec("the ball stops at the goal", w.ball().vel, Vec2::ZERO, 0.0);
    for _ in 0..50 {
        w.step();
        assert_eq!(w.time(), 2);
        assert_eq!(w.play_mode(), PlayMode::AfterGoal(Side::Left));
    }
    w.step();
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Right));
    check_vec("ball on the spot", w.ball().pos, Vec2::ZERO, 0.0);
    // The left player was in the right half: back to its own half, out of the circle.
    let p = w.player(l1()).unwrap();
    assert!(p.pos.x < 0.0);
    assert!(p.pos.length() >= 9.15 - 1e-9);
}

#[test]
fn ball_out_gives_kick_in_corner_or_goal_kick() {
    let r1 = id(Side::Right, 1);
    // Over the touchline after the left player's kick: kick-in for the right team.
    let mut w = refereed(
        &[
            (Side::Left, 1, Vec2::new(10.0, 32.0)),
            (Side::Right, 1, Vec2::new(30.0, 0.0)),
        ],
        Vec2::new(10.5, 32.0),
        Vec2::ZERO,
    );
    w.apply_command(
        l1(),
        &Command::Kick {
            power: 100.0,
            dir_deg: 90.0,
        },
    )
    .unwrap();
    w.step();
    assert_eq!(w.play_mode(), PlayMode::KickIn(Side::Right));
    assert_eq!(
        w.events().last().map(|e| e.message()),
        Some("kick_in_r".to_string())
    );
    check_close("kick-in on the touchline", w.ball().pos.y, 34.0, 0.0);
    check_close("at the crossing x", w.ball().pos.x, 10.5, 1e-9);
    // The right team takes it: play on.
    w.trainer_move_player(r1, Vec2::new(10.0, 33.5), Some(0.0), Some(Vec2::ZERO))
        .unwrap();
    w.apply_command(
        r1,
        &Command::Kick {
            power: 50.0,
            dir_deg: -90.0,
        },
    )
    .unwrap();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);

    // Wide of the goal, last touched by the attacker: goal kick.
    let mut w = refereed(
        &[
            (Side::Left, 1, Vec2::new(50.0, 20.0)),
            (Side::Right, 1, Vec2::new(0.0, 0.0)),
        ],
        Vec2::new(50.6, 20.0),
        Vec2::ZERO,
    );
    w.apply_command(
        l1(),
        &Command::Kick {
            power: 100.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    w.step();
    assert_eq!(w.play_mode(), PlayMode::GoalKick(Side::Right));
    check_vec(
        "goal-area corner",
        w.ball().pos,
        Vec2::new(47.0, 9.16),
        1e-12,
    );

    // Last touched by the defender: corner kick.
    let mut w = refereed(
        &[
            (Side::Left, 1, Vec2::new(0.0, 0.0)),
            (Side::Right, 1, Vec2::new(50.0, -20.0)),
        ],
        Vec2::new(50.6, -20.0),
        Vec2::ZERO,
    );
    w.apply_command(
        r1,
        &Command::Kick {
            power: 100.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    w.step();
    assert_eq!(w.play_mode(), PlayMode::CornerKick(Side::Left));
    check_vec("corner", w.ball().pos, Vec2::new(51.5, -33.0), 1e-12);

    // Nobody touched it: drop ball, play on where it went out.
    let mut w = refereed(
        &[(Side::Left, 1, Vec2::ZERO)],
        Vec2::new(0.0, 33.5),
        Vec2::new(0.0, 1.0),
    );
    w.step();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    assert!(w.events().iter().any(|e| e.message() == "drop_ball"));
    check_vec("dropped", w.ball().pos, Vec2::new(0.0, 34.0), 0.0);
}

#[test]
fn kick_off_keeps_defenders_out_and_ends_with_the_kick() {
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        ..WorldConfig::noiseless()
    });
    let r1 = id(Side::Right, 1);
    w.add_player(l1(), Role::FieldPlayer).unwrap();
    w.add_player(r1, Role::FieldPlayer).unwrap();
    w.trainer_move_player(l1(), Vec2::new(-0.5, 0.0), Some(0.0), None)
        .unwrap();
    w.trainer_move_player(r1, Vec2::new(3.0, 0.0), Some(180.0), None)
        .unwrap();
    assert!(w.trainer_start());
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Left));
    w.step();
    assert_eq!(w.time(), 1);
    // Out of the circle plus its own radius (rcssserver's placePlayersInTheirField).
    check_close(
        "pushed out of the circle",
        w.player(r1).unwrap().pos.x,
        9.45,
        1e-12,
    );
    w.apply_command(
        l1(),
        &Command::Kick {
            power: 50.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    // The restart is announced at once and stays readable through the step.
    assert_eq!(w.events(), &[RefereeEvent::Mode(PlayMode::PlayOn)]);
    w.step();
    assert_eq!(w.events(), &[RefereeEvent::Mode(PlayMode::PlayOn)]);
    w.step();
    assert_eq!(w.events(), &[]);
}

#[test]
fn time_up_ends_the_game() {
    let mut w = refereed(
        &[(Side::Left, 1, Vec2::ZERO)],
        Vec2::new(10.0, 0.0),
        Vec2::ZERO,
    );
    // The shoot-out that follows a drawn extra time has its own tests (penalty.rs).
    let mut params = w.params().clone();
    params.penalty.penalty_shoot_outs = false;
    w = rebuilt(w, params);
    for _ in 0..2999 {
        w.step();
    }
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    w.step();
    assert_eq!(w.time(), 3000);
    assert_eq!(w.play_mode(), PlayMode::BeforeKickOff);
    assert!(w.events().contains(&RefereeEvent::HalfTime));
    assert!(w.trainer_start());
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Right));
    for _ in 0..3000 {
        w.step();
    }
    // Drawn at full time: rcssserver's two extra halves of 1000 cycles, kicked off left then
    // right (the halves alternate on), then time up whatever the score.
    assert_eq!(w.time(), 6000);
    assert_eq!(w.play_mode(), PlayMode::BeforeKickOff);
    assert!(w.events().contains(&RefereeEvent::TimeExtended));
    assert!(w.trainer_start());
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Left));
    for _ in 0..1000 {
        w.step();
    }
    assert_eq!((w.time(), w.play_mode()), (7000, PlayMode::BeforeKickOff));
    assert!(w.events().contains(&RefereeEvent::TimeExtended));
    assert!(w.trainer_start());
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Right));
    for _ in 0..1000 {
        w.step();
    }
    assert_eq!(w.time(), 8000);
    assert_eq!(w.play_mode(), PlayMode::TimeOver);
    assert!(w.events().contains(&RefereeEvent::TimeUp));
    w.step();
    assert_eq!(w.time(), 8000, "nothing moves after time up");
}

#[test]
fn without_extra_halves_time_up_comes_at_full_time() {
    let mut params = touchline_sim::ServerParams::v19();
    params.nr_extra_halfs = 0;
    params.penalty.penalty_shoot_outs = false;
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        params,
        ..WorldConfig::noiseless()
    });
    w.add_player(id(Side::Left, 1), Role::FieldPlayer).unwrap();
    w.trainer_change_mode(PlayMode::PlayOn);
    for _ in 0..3000 {
        w.step();
    }
    assert!(w.trainer_start());
    for _ in 0..3000 {
        w.step();
    }
    assert_eq!((w.time(), w.play_mode()), (6000, PlayMode::TimeOver));
    assert!(w.events().contains(&RefereeEvent::TimeUp));
}

#[test]
fn a_stuck_ball_is_dropped_after_drop_ball_time() {
    let mut w = refereed(
        &[(Side::Left, 1, Vec2::ZERO)],
        Vec2::new(10.0, 0.0),
        Vec2::ZERO,
    );
    // The first step records the spot; 100 more steps within 3 m of it drop the ball.
    for _ in 0..101 {
        assert!(w.events().iter().all(|e| e.message() != "drop_ball"));
        w.step();
    }
    assert!(w.events().iter().any(|e| e.message() == "drop_ball"));
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
    check_vec(
        "dropped where it was",
        w.ball().pos,
        Vec2::new(10.0, 0.0),
        0.0,
    );
}

#[test]
fn catch_outside_the_penalty_area_is_a_catch_fault() {
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        ..WorldConfig::noiseless()
    });
    w.add_player(l1(), Role::Goalie).unwrap();
    w.trainer_change_mode(PlayMode::PlayOn);
    w.trainer_move_player(l1(), Vec2::new(-20.0, 0.0), Some(0.0), Some(Vec2::ZERO))
        .unwrap();
    w.trainer_move_ball(Vec2::new(-19.2, 0.0), Vec2::ZERO);
    w.apply_command(l1(), &Command::Catch { dir_deg: 0.0 })
        .unwrap();
    w.step();
    assert_eq!(w.play_mode(), PlayMode::CatchFault(Side::Left));
    assert_eq!(w.ball_holder(), None);
    for _ in 0..30 {
        w.step();
    }
    assert_eq!(w.play_mode(), PlayMode::FreeKick(Side::Right));
}

/// rcssserver 19.0.0 `src/referee.cpp`: `OffsideRef::analyse` calls
/// `Referee::placePlayersInTheirField` every cycle of a kick-off when
/// `server::forbid_kick_off_offside` is on (its default, `src/serverparam.cpp`); with the play
/// mode `kick_off_*` a left player with x > 0 is moved to `(-player_size, y)`, keeping its y,
/// and a player of the other side inside `KICK_OFF_CLEAR_DISTANCE + player_size` (9.15 + 0.3)
/// of the centre is moved to that circle's nearest edge.
#[test]
fn kick_off_offside_puts_the_kicker_back_beside_the_ball() {
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        ..WorldConfig::noiseless()
    });
    let r2 = id(Side::Right, 2);
    w.add_player(l1(), Role::FieldPlayer).unwrap();
    w.add_player(r2, Role::FieldPlayer).unwrap();
    w.trainer_move_player(l1(), Vec2::new(-3.0, 0.4), Some(0.0), None)
        .unwrap();
    w.trainer_move_player(r2, Vec2::new(20.0, 0.0), Some(180.0), None)
        .unwrap();
    assert!(w.trainer_start());
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Left));
    // The kicker runs at the ball and past it; the defender runs into the circle.
    let mut crossed = false;
    for _ in 0..12 {
        w.apply_command(
            l1(),
            &Command::Dash {
                power: 100.0,
                dir_deg: 0.0,
            },
        )
        .unwrap();
        w.apply_command(
            r2,
            &Command::Dash {
                power: 100.0,
                dir_deg: 0.0,
            },
        )
        .unwrap();
        w.step();
        let p = w.player(l1()).unwrap().pos;
        assert!(p.x <= 0.0, "the kicker stays in its own half: {p:?}");
        if p.x == -0.3 {
            crossed = true;
            check_close("its y is kept", p.y, 0.4, 0.05);
        }
        let d = w.player(r2).unwrap().pos;
        assert!(d.length() >= 9.15 - 1e-9, "the defender stays out: {d:?}");
    }
    assert!(crossed, "the kicker was put back at x = -player_size");
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Left));
    // Still beside the ball: the kick-off is taken.
    assert!(w.player(l1()).unwrap().pos.dist(w.ball().pos) < 1.085);
    w.apply_command(
        l1(),
        &Command::Kick {
            power: 50.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    assert_eq!(w.play_mode(), PlayMode::PlayOn);
}

/// After a goal (`TouchRef::analyseImpl`, rcssserver 19.0.0): the ball goes to the centre, the
/// mode to the conceding side's kick-off, then `placePlayersInTheirField` in that kick-off
/// mode: the scorer, deep in the opponents' half, comes back to x = -player_size at its y and
/// then out of the centre circle (9.45 m), not to a random spot.
#[test]
fn after_a_goal_the_scorer_is_put_back_on_the_halfway_line() {
    let mut w = refereed(
        &[
            (Side::Left, 1, Vec2::new(48.0, 20.0)),
            (Side::Right, 1, Vec2::new(20.0, 5.0)),
        ],
        Vec2::new(50.0, 1.0),
        Vec2::new(2.0, 0.0),
    );
    for _ in 0..60 {
        w.step();
        if w.play_mode() == PlayMode::KickOff(Side::Right) {
            break;
        }
    }
    assert_eq!(w.play_mode(), PlayMode::KickOff(Side::Right));
    check_vec(
        "scorer",
        w.player(l1()).unwrap().pos,
        Vec2::new(-0.3, 20.0),
        1e-9,
    );
    let r1 = w.player(id(Side::Right, 1)).unwrap().pos;
    check_vec("the kicking side stays", r1, Vec2::new(20.0, 5.0), 1e-9);
}
