//! Physics against values computed by hand from the formulas of rcssserver.md section 5 and
//! the examples of sim-script.md.

use crate::common::{check_close, check_vec, id, l1, solo, world};
use touchline_sim::{Command, CommandOutcome, PlayMode, Role, Side, Vec2, World, WorldConfig};

const TOL: f64 = 1e-12;

fn dash(power: f64, dir_deg: f64) -> Command {
    Command::Dash { power, dir_deg }
}

fn run(w: &mut World, who: touchline_sim::PlayerId, commands: &[Command]) {
    for c in commands {
        w.apply_command(who, c).unwrap();
    }
    w.step();
}

#[test]
fn dash_100_from_rest_approaches_0_4() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    let mut x = 0.0;
    for n in 1..=12 {
        run(&mut w, l1(), &[dash(100.0, 0.0)]);
        // v_n = 0.4 * (v_{n-1} + 0.6): 0.24, 0.336, 0.3744, ... -> 0.4.
        let v_before_decay = 1.0 - 0.4_f64.powi(n);
        x += v_before_decay;
        let p = w.player(l1()).unwrap();
        check_close("speed", p.vel.x, 0.4 * v_before_decay, TOL);
        check_close("x", p.pos.x, x, 1e-11);
        check_close("stamina", p.stamina, 8000.0 - 55.0 * f64::from(n), 1e-9);
    }
    let p = w.player(l1()).unwrap();
    assert_eq!(p.counts.dash, 12);
    // sim-script.md 2: row 1 of a dash 100 from rest is +0.6 m, 0.24, stamina 7945.
    let mut w = solo(Vec2::new(-3.0, 4.0), 0.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[dash(100.0, 0.0)]);
    let p = w.player(l1()).unwrap();
    check_vec("row 1 pos", p.pos, Vec2::new(-2.4, 4.0), TOL);
    check_vec("row 1 vel", p.vel, Vec2::new(0.24, 0.0), TOL);
    check_close("row 1 stamina", p.stamina, 7945.0, 0.0);
}

#[test]
fn dash_direction_rates_and_rounding() {
    // dir 0 -> 1.0, 90 -> 0.4, 135 -> 0.55, 180 -> 0.7 (rcssserver.md 5.2).
    for (dir, rate) in [
        (0.0, 1.0),
        (90.0, 0.4),
        (-90.0, 0.4),
        (135.0, 0.55),
        (180.0, 0.7),
    ] {
        let mut w = solo(Vec2::ZERO, 30.0, Vec2::new(20.0, 20.0));
        run(&mut w, l1(), &[dash(100.0, dir)]);
        let p = w.player(l1()).unwrap();
        let accel = Vec2::polar_deg(0.6 * rate, 30.0 + dir);
        check_vec(&format!("pos after dash dir {dir}"), p.pos, accel, TOL);
        check_vec(
            &format!("vel after dash dir {dir}"),
            p.vel,
            accel * 0.4,
            TOL,
        );
        // The stamina cost does not depend on the direction.
        check_close("stamina", p.stamina, 7945.0, 0.0);
    }
    // 44.6 is rounded to 45 (rint) before the rate is computed: rate 0.4 + 0.6 * 0.5 = 0.7.
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[dash(100.0, 44.6)]);
    check_vec(
        "dash 100 44.6",
        w.player(l1()).unwrap().pos,
        Vec2::polar_deg(0.6 * 0.7, 45.0),
        TOL,
    );
    // Directions beyond +-180 are clamped: 250 dashes like 180.
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[dash(100.0, 250.0)]);
    check_vec(
        "dash 100 250",
        w.player(l1()).unwrap().pos,
        Vec2::polar_deg(0.42, 180.0),
        TOL,
    );
}

#[test]
fn negative_dash_is_clamped_to_zero_but_counted() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[dash(-100.0, 0.0)]);
    let p = w.player(l1()).unwrap();
    check_vec("pos", p.pos, Vec2::ZERO, 0.0);
    check_close("stamina", p.stamina, 8000.0, 0.0);
    assert_eq!(p.counts.dash, 1);
}

#[test]
fn ball_speed_decays_by_0_94() {
    let mut w = world(&[], Vec2::new(-10.0, 5.0), Vec2::new(1.5, -0.5));
    let mut pos = Vec2::new(-10.0, 5.0);
    let mut vel = Vec2::new(1.5, -0.5);
    for _ in 0..50 {
        w.step();
        pos += vel;
        vel *= 0.94;
        check_vec("ball pos", w.ball().pos, pos, 1e-11);
        check_vec("ball vel", w.ball().vel, vel, 1e-13);
    }
    // After n cycles the speed is v0 * 0.94^n.
    check_close(
        "speed after 50",
        w.ball().vel.length(),
        Vec2::new(1.5, -0.5).length() * 0.94_f64.powi(50),
        1e-13,
    );
}

#[test]
fn turn_is_divided_by_inertia_times_speed() {
    // At rest a turn is exact (sim-script.md 6.8: turn 60 at rest gives +60).
    let mut w = solo(Vec2::ZERO, 10.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[Command::Turn { moment_deg: 60.0 }]);
    check_close(
        "turn at rest",
        w.player(l1()).unwrap().body_dir_deg,
        70.0,
        TOL,
    );
    // At speed v a turn 90 turns 90 / (1 + 5 v), v being the previous cycle's speed.
    for v in [0.1, 0.2, 0.3, 0.4, 1.0] {
        let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
        w.trainer_move_player(l1(), Vec2::ZERO, None, Some(Vec2::new(0.0, v)))
            .unwrap();
        run(&mut w, l1(), &[Command::Turn { moment_deg: 90.0 }]);
        let p = w.player(l1()).unwrap();
        check_close(
            &format!("turn 90 at speed {v}"),
            p.body_dir_deg,
            90.0 / (1.0 + 5.0 * v),
            1e-12,
        );
        // The player keeps moving with its velocity, decayed.
        check_vec("pos", p.pos, Vec2::new(0.0, v), TOL);
        check_vec("vel", p.vel, Vec2::new(0.0, 0.4 * v), TOL);
    }
    // The moment is clamped to 180 and the body wrapped into (-180, 180].
    let mut w = solo(Vec2::ZERO, 170.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[Command::Turn { moment_deg: 30.0 }]);
    check_close("wrap", w.player(l1()).unwrap().body_dir_deg, -160.0, 1e-12);
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    run(&mut w, l1(), &[Command::Turn { moment_deg: 400.0 }]);
    check_close("clamp", w.player(l1()).unwrap().body_dir_deg, 180.0, 0.0);
}

#[test]
fn turn_neck_is_limited_and_goes_with_a_main_command() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    run(
        &mut w,
        l1(),
        &[
            Command::TurnNeck { moment_deg: 120.0 },
            Command::Turn { moment_deg: 20.0 },
            // A second turn_neck in the same cycle is ignored.
            Command::TurnNeck { moment_deg: -30.0 },
        ],
    );
    let p = w.player(l1()).unwrap();
    check_close("neck clamped to 90", p.neck_dir_deg, 90.0, 0.0);
    check_close("body turned too", p.body_dir_deg, 20.0, TOL);
    run(&mut w, l1(), &[Command::TurnNeck { moment_deg: -250.0 }]);
    // The moment is clamped to -180 first: 90 - 180 = -90.
    check_close("neck", w.player(l1()).unwrap().neck_dir_deg, -90.0, 0.0);
}

#[test]
fn only_the_first_main_command_of_a_cycle_runs() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    let first = w.apply_command(l1(), &Command::Turn { moment_deg: 30.0 });
    let second = w.apply_command(l1(), &dash(100.0, 0.0));
    assert_eq!(first, Ok(CommandOutcome::Executed));
    assert_eq!(second, Ok(CommandOutcome::Ignored));
    w.step();
    let p = w.player(l1()).unwrap();
    check_close("body", p.body_dir_deg, 30.0, TOL);
    check_vec("pos", p.pos, Vec2::ZERO, 0.0);
    // The next cycle accepts a main command again.
    run(&mut w, l1(), &[dash(100.0, 0.0)]);
    check_vec(
        "pos",
        w.player(l1()).unwrap().pos,
        Vec2::polar_deg(0.6, 30.0),
        TOL,
    );
}

/// Effective kick power: power * 0.027 * (1 - 0.25 dir_diff/180 - 0.25 dist_ball/0.7).
fn eff_kick(power: f64, dir_diff_deg: f64, centre_dist_m: f64) -> f64 {
    power * 0.027 * (1.0 - 0.25 * dir_diff_deg / 180.0 - 0.25 * (centre_dist_m - 0.385) / 0.7)
}

#[test]
fn kick_power_is_reduced_by_direction_and_distance() {
    // (ball relative to a player at the origin facing 0, kick power, kick dir, dir_diff).
    let cases = [
        (Vec2::new(0.6, 0.0), 100.0, 0.0, 0.0),
        (Vec2::new(0.0, 0.5), 50.0, 0.0, 90.0),
        (Vec2::new(-1.0, 0.0), 100.0, 180.0, 180.0),
        (Vec2::new(0.7, -0.7), 80.0, -45.0, 45.0),
        (Vec2::new(0.4, 0.0), 100.0, 30.0, 0.0),
    ];
    for (ball, power, dir, dir_diff) in cases {
        let mut w = solo(Vec2::ZERO, 0.0, ball);
        run(
            &mut w,
            l1(),
            &[Command::Kick {
                power,
                dir_deg: dir,
            }],
        );
        let eff = eff_kick(power, dir_diff, ball.length());
        let accel = Vec2::polar_deg(eff, dir);
        check_vec(
            &format!("ball pos, kick from {ball:?}"),
            w.ball().pos,
            ball + accel,
            1e-12,
        );
        check_vec("ball vel", w.ball().vel, accel * 0.94, 1e-12);
        assert!(w.player(l1()).unwrap().flags.kick);
    }
    // rcssserver.md 5.4: ball at rest 0.6 m ahead, kick 100 0 gives 2.4927.
    check_close("eff", eff_kick(100.0, 0.0, 0.6), 2.4927, 1e-4);
}

#[test]
fn negative_kick_power_kicks_the_other_way_through_the_kicker() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(0.5, 0.0));
    run(
        &mut w,
        l1(),
        &[Command::Kick {
            power: -50.0,
            dir_deg: 0.0,
        }],
    );
    let eff = eff_kick(-50.0, 0.0, 0.5);
    // The ball ends 0.79 m behind the player: collisions are only checked at the end.
    check_vec("ball", w.ball().pos, Vec2::new(0.5 + eff, 0.0), 1e-12);
    check_vec("player", w.player(l1()).unwrap().pos, Vec2::ZERO, 0.0);
}

#[test]
fn kicks_add_up_and_are_capped() {
    // Two kicks of 2.4927 in one cycle sum to 4.99, capped at 2.7.
    let mut w = world(
        &[
            (Side::Left, 1, Role::FieldPlayer, Vec2::new(-0.6, 0.0), 0.0),
            (
                Side::Right,
                1,
                Role::FieldPlayer,
                Vec2::new(-0.3, 0.55),
                -60.0,
            ),
        ],
        Vec2::ZERO,
        Vec2::ZERO,
    );
    let r1 = id(Side::Right, 1);
    let dir_r1 = (Vec2::ZERO - Vec2::new(-0.3, 0.55)).dir_deg();
    w.apply_command(
        l1(),
        &Command::Kick {
            power: 100.0,
            dir_deg: 0.0,
        },
    )
    .unwrap();
    w.apply_command(
        r1,
        &Command::Kick {
            power: 100.0,
            dir_deg: 60.0,
        },
    )
    .unwrap();
    w.step();
    let a1 = Vec2::polar_deg(eff_kick(100.0, 0.0, 0.6), 0.0);
    let d2 = Vec2::new(-0.3, 0.55).length();
    let a2 = Vec2::polar_deg(eff_kick(100.0, (dir_r1 + 60.0).abs(), d2), 0.0);
    let sum = a1 + a2;
    assert!(sum.length() > 2.7);
    let capped = sum.with_length(2.7);
    check_vec("ball pos", w.ball().pos, capped, 1e-12);
    check_vec("ball vel", w.ball().vel, capped * 0.94, 1e-12);

    // A kick on a ball moving at 2.0 gives more than 3.0 per cycle: capped at 3.0.
    let mut w = world(
        &[(Side::Left, 1, Role::FieldPlayer, Vec2::ZERO, 0.0)],
        Vec2::new(0.6, 0.0),
        Vec2::new(2.0, 0.0),
    );
    run(
        &mut w,
        l1(),
        &[Command::Kick {
            power: 100.0,
            dir_deg: 0.0,
        }],
    );
    check_vec("capped ball", w.ball().pos, Vec2::new(3.6, 0.0), 1e-12);
    check_vec("capped vel", w.ball().vel, Vec2::new(2.82, 0.0), 1e-12);
}

#[test]
fn kick_fault_uses_up_the_main_command() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(1.1, 0.0));
    run(
        &mut w,
        l1(),
        &[
            Command::Kick {
                power: 100.0,
                dir_deg: 0.0,
            },
            dash(100.0, 0.0),
        ],
    );
    let p = w.player(l1()).unwrap();
    assert!(p.flags.kick && p.flags.kick_fault);
    assert_eq!(p.counts.kick, 0);
    check_vec("player did not dash", p.pos, Vec2::ZERO, 0.0);
    check_vec("ball did not move", w.ball().pos, Vec2::new(1.1, 0.0), 0.0);
}

#[test]
fn stamina_effort_and_recovery_thresholds_are_inclusive() {
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(-20.0, 20.0));
    for _ in 0..100 {
        run(&mut w, l1(), &[dash(100.0, 0.0)]);
    }
    let p = w.player(l1()).unwrap();
    check_close("stamina 100", p.stamina, 2500.0, 1e-9);
    check_close("effort 100", p.effort, 1.0, 0.0);
    check_close("recovery 100", p.recovery, 1.0, 0.0);
    check_close("capacity 100", p.capacity, 130600.0 - 4500.0, 1e-9);
    // Cycle 101: 2500 - 100 = 2400 <= 2400, so effort and recovery drop before the regain.
    run(&mut w, l1(), &[dash(100.0, 0.0)]);
    let p = w.player(l1()).unwrap();
    check_close("effort 101", p.effort, 0.995, 1e-15);
    check_close("recovery 101", p.recovery, 0.998, 1e-15);
    check_close("stamina 101", p.stamina, 2400.0 + 0.998 * 45.0, 1e-9);
    check_close(
        "capacity 101",
        p.capacity,
        130600.0 - 4500.0 - 0.998 * 45.0,
        1e-9,
    );
    // Resting: recovery never rises; effort rises by 0.01 once stamina >= 4800.
    let mut cycles = 0;
    while w.player(l1()).unwrap().stamina < 4800.0 {
        w.step();
        cycles += 1;
        assert!(cycles < 200);
        check_close(
            "effort while resting",
            w.player(l1()).unwrap().effort,
            0.995,
            1e-15,
        );
    }
    w.step();
    let p = w.player(l1()).unwrap();
    check_close("effort up, capped at effort_max", p.effort, 1.0, 0.0);
    check_close("recovery kept", p.recovery, 0.998, 1e-15);
}

#[test]
fn exhausted_two_leg_dash_turns_the_body() {
    // sim-script.md 6.1: dashing backwards (dash 100 180) until the stamina runs out, the
    // body turns +0.02 deg at cycle 144, then about 1.35 deg/cycle, reaching 78.6 at 200;
    // dashing forwards after that it reaches -77.4 at 260.
    let mut w = solo(Vec2::new(50.0, 0.0), 0.0, Vec2::new(0.0, 30.0));
    let mut body = Vec::new();
    for cycle in 1..=260 {
        let dir = if cycle <= 200 { 180.0 } else { 0.0 };
        if cycle == 144 {
            // The leg split, computed by hand from the state of cycle 143.
            let p = w.player(l1()).unwrap().clone();
            let c = p.stamina + 50.0;
            assert!(c < 100.0);
            let left = c / 2.0;
            let right = c * 50.0 / (left + 50.0);
            let acc = |share: f64| p.effort * 2.0 * share * 0.7 * 0.006;
            let omega_deg = ((acc(right) - acc(left)) / 0.6).to_degrees();
            let vel = (p.vel + Vec2::new(-(acc(left) + acc(right)) / 2.0, 0.0)) * 0.4;
            run(&mut w, l1(), &[dash(100.0, dir)]);
            let q = w.player(l1()).unwrap();
            check_close("omega at 144", q.body_dir_deg, omega_deg, 1e-12);
            check_vec("vel at 144", q.vel, vel, 1e-12);
            check_close(
                "stamina at 144",
                q.stamina,
                (p.recovery - 0.002) * 45.0,
                1e-9,
            );
        } else {
            run(&mut w, l1(), &[dash(100.0, dir)]);
        }
        body.push(w.player(l1()).unwrap().body_dir_deg);
    }
    check_close("body 143", body[142], 0.0, 0.0);
    check_close("body 144", body[143], 0.02, 0.005);
    check_close("deg/cycle", body[145] - body[144], 1.35, 0.05);
    check_close("body 200", body[199], 78.6, 0.05);
    check_close("body 260", body[259], -77.4, 0.05);
    // The leg powers of the sim-script example: P = 100, c = 90 give 90 and 94.7.
    let (c, p) = (90.0, 100.0);
    let right = c * (p / 2.0) / (c / 2.0 + p / 2.0);
    check_close("right leg power", 2.0 * right, 94.7, 0.05);
}

#[test]
fn ball_into_a_standing_player_bounces_with_minus_0_1() {
    // Ball at 1.0/cycle towards l1 standing 1.2 m away: after the step the centres are 0.2 m
    // apart; both are pushed from their midpoint to 0.385 + 2e-10 (play_on).
    let mut w = world(
        &[(Side::Left, 1, Role::FieldPlayer, Vec2::new(1.2, 0.0), 180.0)],
        Vec2::ZERO,
        Vec2::new(1.0, 0.0),
    );
    w.step();
    let half = (0.385 + 2e-10) / 2.0;
    check_vec("ball", w.ball().pos, Vec2::new(1.1 - half, 0.0), 1e-15);
    check_vec("ball vel", w.ball().vel, Vec2::new(-0.094, 0.0), 1e-12);
    let p = w.player(l1()).unwrap();
    check_vec("player displaced", p.pos, Vec2::new(1.1 + half, 0.0), 1e-15);
    check_vec("player vel stays 0", p.vel, Vec2::ZERO, 0.0);
    assert!(p.flags.ball_collision);

    // A fast ball passes straight through: collisions are checked at end-of-step only.
    let mut w = world(
        &[(Side::Left, 1, Role::FieldPlayer, Vec2::new(1.2, 0.0), 180.0)],
        Vec2::ZERO,
        Vec2::new(2.5, 0.0),
    );
    w.step();
    check_vec("ball through", w.ball().pos, Vec2::new(2.5, 0.0), 1e-12);
    assert!(!w.player(l1()).unwrap().flags.ball_collision);
}

#[test]
fn players_running_into_each_other() {
    let r1 = id(Side::Right, 1);
    let mut w = world(
        &[
            (Side::Left, 1, Role::FieldPlayer, Vec2::ZERO, 0.0),
            (
                Side::Right,
                1,
                Role::FieldPlayer,
                Vec2::new(0.7, 0.0),
                180.0,
            ),
        ],
        Vec2::new(0.0, 20.0),
        Vec2::ZERO,
    );
    w.apply_command(l1(), &dash(100.0, 0.0)).unwrap();
    w.apply_command(r1, &dash(100.0, 0.0)).unwrap();
    w.step();
    // Both moved 0.6: l1 at 0.6, r1 at 0.1, now crossed; pushed apart from 0.35 to 0.6 + 2e-10.
    let half = (0.6 + 2e-10) / 2.0;
    check_vec(
        "l1",
        w.player(l1()).unwrap().pos,
        Vec2::new(0.35 + half, 0.0),
        1e-12,
    );
    check_vec(
        "r1",
        w.player(r1).unwrap().pos,
        Vec2::new(0.35 - half, 0.0),
        1e-12,
    );
    check_vec(
        "l1 vel",
        w.player(l1()).unwrap().vel,
        Vec2::new(-0.024, 0.0),
        1e-12,
    );
    check_vec(
        "r1 vel",
        w.player(r1).unwrap().vel,
        Vec2::new(0.024, 0.0),
        1e-12,
    );
    assert!(w.player(l1()).unwrap().flags.player_collision);
}

#[test]
fn outside_play_on_only_the_player_is_pushed() {
    let mut w = world(
        &[(Side::Left, 1, Role::FieldPlayer, Vec2::new(1.6, 0.0), 180.0)],
        Vec2::new(1.0, 0.0),
        Vec2::ZERO,
    );
    w.trainer_change_mode(PlayMode::FreeKick(Side::Left));
    w.trainer_move_player(l1(), Vec2::new(1.6, 0.0), None, Some(Vec2::new(-0.5, 0.0)))
        .unwrap();
    w.step();
    // The player coasts to 1.1, 0.1 m into the ball; the ball stays, the player is pushed.
    check_vec("ball stays", w.ball().pos, Vec2::new(1.0, 0.0), 0.0);
    let p = w.player(l1()).unwrap();
    check_vec("player", p.pos, Vec2::new(1.0 + 0.385 + 1e-10, 0.0), 1e-15);
    check_vec("player vel", p.vel, Vec2::new(0.02, 0.0), 1e-12);
}

#[test]
fn ball_bounces_off_a_goal_post() {
    // The post at (52.44, 7.07), radius 0.06; the ball (radius 0.085) hits it head-on.
    let post = Vec2::new(52.44, 7.07);
    let mut w = world(&[], Vec2::new(50.0, 7.07), Vec2::new(2.0, 0.0));
    w.step();
    check_vec(
        "before the post",
        w.ball().pos,
        Vec2::new(52.0, 7.07),
        1e-12,
    );
    w.step();
    let v = 1.88;
    let contact_x = post.x - 0.145;
    let t = (contact_x - 52.0) / v;
    check_vec(
        "bounced",
        w.ball().pos,
        Vec2::new(contact_x - v * (1.0 - t), 7.07),
        1e-9,
    );
    check_vec("reflected", w.ball().vel, Vec2::new(-v * 0.94, 0.0), 1e-9);
}

#[test]
fn move_is_mirrored_and_only_allowed_in_some_modes() {
    let mut w = World::new(WorldConfig::noiseless());
    let r1 = id(Side::Right, 1);
    w.add_player(l1(), Role::FieldPlayer).unwrap();
    w.add_player(r1, Role::FieldPlayer).unwrap();
    // Off-pitch waiting spots: (-3 unum s, -37).
    check_vec(
        "l1 waits",
        w.player(l1()).unwrap().pos,
        Vec2::new(-3.0, -37.0),
        0.0,
    );
    check_vec(
        "r1 waits",
        w.player(r1).unwrap().pos,
        Vec2::new(3.0, -37.0),
        0.0,
    );
    // before_kick_off: allowed, mirrored for the right side.
    run(&mut w, r1, &[Command::Move { x: -10.0, y: 5.0 }]);
    check_vec(
        "r1 moved",
        w.player(r1).unwrap().pos,
        Vec2::new(10.0, -5.0),
        0.0,
    );
    assert_eq!(w.time(), 0, "time stays 0 in before_kick_off");
    // In play_on a move is ignored and does not use up the main command.
    w.trainer_change_mode(PlayMode::PlayOn);
    let out = w.apply_command(l1(), &Command::Move { x: -20.0, y: 0.0 });
    assert_eq!(out, Ok(CommandOutcome::Ignored));
    run(&mut w, l1(), &[dash(100.0, 0.0)]);
    check_vec(
        "l1 dashed",
        w.player(l1()).unwrap().pos,
        Vec2::new(-2.4, -37.0),
        1e-12,
    );
    assert_eq!(w.time(), 1);
}

#[test]
fn before_kick_off_nothing_moves() {
    let mut w = World::new(WorldConfig::noiseless());
    w.add_player(l1(), Role::FieldPlayer).unwrap();
    w.trainer_move_ball(Vec2::ZERO, Vec2::new(1.0, 0.0));
    run(&mut w, l1(), &[dash(100.0, 0.0)]);
    check_vec("ball", w.ball().pos, Vec2::ZERO, 0.0);
    check_vec("ball vel zeroed", w.ball().vel, Vec2::ZERO, 0.0);
    check_vec(
        "player",
        w.player(l1()).unwrap().pos,
        Vec2::new(-3.0, -37.0),
        0.0,
    );
    assert_eq!(w.time(), 0);
}

#[test]
fn sim_script_collision_example_1_508_becomes_minus_0_1508() {
    // sim-script.md 6.3: at cycle 10 the ball goes from 1.508 to -0.1508 and the standing l3
    // keeps velocity 0 but is displaced.
    let v0 = 1.508 / 0.94_f64.powi(10);
    let x10 = v0 * (1.0 - 0.94_f64.powi(10)) / 0.06;
    let l3_pos = Vec2::new(-20.0 + x10 + 0.2, 0.0);
    let mut w = world(
        &[
            (
                Side::Left,
                1,
                Role::FieldPlayer,
                Vec2::new(-30.0, 10.0),
                0.0,
            ),
            (
                Side::Left,
                2,
                Role::FieldPlayer,
                Vec2::new(-30.0, -10.0),
                0.0,
            ),
            (Side::Left, 3, Role::FieldPlayer, l3_pos, 180.0),
        ],
        Vec2::new(-20.0, 0.0),
        Vec2::new(v0, 0.0),
    );
    let l3 = id(Side::Left, 3);
    for _ in 0..9 {
        w.step();
        assert!(!w.player(l3).unwrap().flags.ball_collision);
    }
    w.step();
    check_close("ball vel", w.ball().vel.x, -0.1508, 1e-12);
    let p = w.player(l3).unwrap();
    assert!(p.flags.ball_collision);
    check_vec("l3 keeps velocity 0", p.vel, Vec2::ZERO, 0.0);
    let half = 0.385 / 2.0 + 1e-10;
    let mid = (-20.0 + x10 + l3_pos.x) / 2.0;
    check_close("l3 displaced", p.pos.x, mid + half, 1e-12);
    check_close("ball pushed back", w.ball().pos.x, mid - half, 1e-12);
}

#[test]
fn two_leg_form_drives_each_leg() {
    // Both legs alike: the same as the one-power dash.
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    let both = Command::DashLegs {
        left_power: 100.0,
        left_dir_deg: 0.0,
        right_power: 100.0,
        right_dir_deg: 0.0,
    };
    run(&mut w, l1(), &[both]);
    check_vec("pos", w.player(l1()).unwrap().pos, Vec2::new(0.6, 0.0), TOL);
    check_close("stamina", w.player(l1()).unwrap().stamina, 7945.0, 0.0);
    // Only the left leg: half the stamina, half the acceleration, and the body turns by
    // (0.6 - 0) / (2 * 0.3) = 1 rad, clockwise on screen.
    let mut w = solo(Vec2::ZERO, 0.0, Vec2::new(20.0, 20.0));
    let left_only = Command::DashLegs {
        left_power: 100.0,
        left_dir_deg: 0.0,
        right_power: 0.0,
        right_dir_deg: 0.0,
    };
    run(&mut w, l1(), &[left_only]);
    let p = w.player(l1()).unwrap();
    check_vec("pos", p.pos, Vec2::new(0.3, 0.0), TOL);
    check_close("stamina", p.stamina, 8000.0 - 50.0 + 45.0, 0.0);
    check_close("body", p.body_dir_deg, 1.0_f64.to_degrees(), 1e-12);
}
