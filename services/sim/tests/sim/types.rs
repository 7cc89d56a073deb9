//! Heterogeneous types against rcssserver 19: the 18 types of seed 42 dash, turn and coast
//! with the movement noise off as the real server moved them (`data/types/types_v19.txt`,
//! captured by `data/types/capture.py`): positions, velocities, body, stamina, effort and
//! capacity every cycle, through substitution, recovery and the types' own speed, decay,
//! dash rate, stamina increase, effort and inertia; and each type's kicks
//! (`data/types/kicks_v19.txt`): a ball 0.02 m inside its kickable area flies as on the real
//! server, one 0.02 m outside it stays.

use super::common::id;
use touchline_sim::hetero::{generate, HeteroParams};
use touchline_sim::{
    Command, NoiseConfig, PlayMode, PlayerType, RefereeMode, Role, ServerParams, Side, Vec2, World,
    WorldConfig,
};

fn numbers(text: &str) -> Vec<f64> {
    text.replace(['(', ')'], " ")
        .split_whitespace()
        .filter_map(|w| w.parse::<f64>().ok())
        .collect()
}

/// `got` agrees with `want` as printed with 6 significant digits.
fn check_close(what: &str, time: u32, got: f64, want: f64) {
    let tol = 1e-4_f64.max(want.abs() * 2e-5);
    assert!(
        (got - want).abs() <= tol,
        "{what} at time {time}: {got} here, {want} on rcssserver"
    );
}

#[test]
fn every_generated_type_moves_as_on_rcssserver() {
    let data = include_str!("../data/types/types_v19.txt");
    let params = ServerParams::v19();
    let hetero = HeteroParams {
        random_seed: 42,
        ..HeteroParams::default()
    };
    let types = generate(&PlayerType::default_type(), &params, &hetero);
    let mut w = World::new(WorldConfig {
        noise: NoiseConfig {
            player_rand: 0.0,
            ..NoiseConfig::server()
        },
        referee: RefereeMode::Off,
        ..WorldConfig::default()
    });
    w.set_player_types(types);
    let me = id(Side::Left, 1);
    w.add_player(me, Role::FieldPlayer).unwrap();
    w.trainer_change_mode(PlayMode::PlayOn);
    let (mut checked, mut types_seen) = (0, std::collections::BTreeSet::new());
    for line in data.lines().filter(|l| !l.starts_with('#')) {
        let (kind, rest) = line.split_once(' ').unwrap();
        let (t, rest) = rest.split_once(' ').unwrap();
        let t: u32 = t.parse().unwrap();
        while w.time() < t {
            w.step();
        }
        let p = w.player(me).unwrap();
        match kind {
            "G" => {
                let v = numbers(rest);
                check_close("x", t, p.pos.x, v[0]);
                check_close("y", t, p.pos.y, v[1]);
                check_close("vx", t, p.vel.x, v[2]);
                check_close("vy", t, p.vel.y, v[3]);
                assert_eq!(p.body_dir_deg.round(), v[4], "body at time {t}");
                checked += 1;
            }
            "S" => {
                let v = numbers(rest);
                check_close("stamina", t, p.stamina, v[0]);
                check_close("effort", t, p.effort, v[1]);
                check_close("capacity", t, p.capacity, v[2]);
            }
            "T" => {
                let v = numbers(rest);
                if rest.starts_with("(move (ball)") {
                    w.trainer_move_ball(Vec2::new(v[0], v[1]), Vec2::ZERO);
                } else if rest.starts_with("(change_player_type") {
                    let ty = v[1] as u32;
                    w.substitute(me, ty).unwrap();
                    types_seen.insert(ty);
                } else if rest.starts_with("(move (player") {
                    w.trainer_move_player(me, Vec2::new(v[1], v[2]), Some(v[3]), Some(Vec2::ZERO))
                        .unwrap();
                } else if rest.starts_with("(recover)") {
                    w.trainer_recover();
                }
            }
            "C" => {
                let v = numbers(rest);
                let cmd = if rest.starts_with("(dash") {
                    Command::Dash {
                        power: v[0],
                        dir_deg: 0.0,
                    }
                } else {
                    Command::Turn { moment_deg: v[0] }
                };
                w.apply_command(me, &cmd).unwrap();
            }
            other => panic!("unknown line kind {other}"),
        }
    }
    assert_eq!(types_seen.len(), 18);
    assert!(checked > 800, "{checked} cycles compared");
}

#[test]
fn every_generated_type_kicks_as_on_rcssserver() {
    let data = include_str!("../data/types/kicks_v19.txt");
    let params = ServerParams::v19();
    let hetero = HeteroParams {
        random_seed: 42,
        ..HeteroParams::default()
    };
    let mut w = World::new(WorldConfig {
        noise: NoiseConfig {
            player_rand: 0.0,
            ball_rand: 0.0,
            kick_rand_factor: 0.0,
            ..NoiseConfig::server()
        },
        referee: RefereeMode::Off,
        ..WorldConfig::default()
    });
    w.set_player_types(generate(&PlayerType::default_type(), &params, &hetero));
    let me = id(Side::Left, 1);
    w.add_player(me, Role::FieldPlayer).unwrap();
    w.trainer_change_mode(PlayMode::PlayOn);
    let (mut flying, mut checked) = (0, 0);
    for line in data.lines().filter(|l| !l.starts_with('#')) {
        let (kind, rest) = line.split_once(' ').unwrap();
        let (t, rest) = rest.split_once(' ').unwrap();
        let t: u32 = t.parse().unwrap();
        while w.time() < t {
            w.step();
        }
        let v = numbers(rest);
        match kind {
            "B" => {
                let b = w.ball();
                check_close("ball x", t, b.pos.x, v[0]);
                check_close("ball y", t, b.pos.y, v[1]);
                check_close("ball vx", t, b.vel.x, v[2]);
                check_close("ball vy", t, b.vel.y, v[3]);
                if v[2] != 0.0 {
                    flying += 1;
                }
                checked += 1;
            }
            "T" if rest.starts_with("(move (ball)") => {
                w.trainer_move_ball(Vec2::new(v[0], v[1]), Vec2::ZERO)
            }
            "T" if rest.starts_with("(change_player_type") => {
                w.substitute(me, v[1] as u32).unwrap()
            }
            "T" => w
                .trainer_move_player(me, Vec2::new(v[1], v[2]), Some(v[3]), Some(Vec2::ZERO))
                .unwrap(),
            _ => {
                w.apply_command(
                    me,
                    &Command::Kick {
                        power: v[0],
                        dir_deg: v[1],
                    },
                )
                .unwrap();
            }
        }
    }
    // Every type's kick from inside flew (5 cycles each), none from outside.
    assert_eq!(flying, 18 * 5);
    assert!(checked > 180, "{checked} cycles compared");
}
