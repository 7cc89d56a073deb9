//! collision-stuck on the embedded simulator, whose player collisions follow rcssserver.md
//! 5.5 (overlap checked after every object moved, both players pushed apart symmetrically
//! along the line between their centres, no mass, velocities × -0.1) and whose referee keeps
//! every player inside the 115 × 78 m area (rcssserver.md 9: "players outside ... are put back
//! on its edge").
//!
//! A scripted agent turns to face an opponent standing close, then dashes into it, aimed at
//! its centre. Against a free-standing opponent the v19 rules leave nothing to get stuck on:
//! the symmetric separation pushes the opponent along ahead of the agent (noise off), or,
//! with the slightest lateral offset (noise on), turns the push sideways so the agent slides
//! past. The agent does get stuck against an opponent standing on the edge of the area: the
//! referee puts the pushed opponent back on the edge every cycle, the agent squeezes past it
//! and is itself held on the edge, dashing, in contact with the opponent.

use touchline_agent::action::Action;
use touchline_agent::geometry::Vec2 as AgentVec2;
use touchline_flaws::{CycleInput, Flaw, FlawConfig, FlawKind, LiveDetectors, Truth};
use touchline_sim::{
    Command, NoiseConfig, PlayMode, PlayerId, RefereeMode, Role, Side, Vec2, World, WorldConfig,
};

/// The 115 × 78 m area's x edge (pitch half-length 52.5 + 5 m margin).
const AREA_EDGE_X_M: f64 = 57.5;

fn agent() -> PlayerId {
    PlayerId::new(Side::Left, 1).unwrap()
}

fn opponent() -> PlayerId {
    PlayerId::new(Side::Right, 1).unwrap()
}

/// A world in play_on, referee on, server noise seeded by `noise_seed` (none: noise off),
/// the ball at rest far away on the pitch, the agent at `agent_at` with its body at 90° (so
/// it must turn to face the opponent), the opponent at `opponent_at` facing the agent.
fn world(noise_seed: Option<u64>, agent_at: Vec2, opponent_at: Vec2) -> World {
    let mut config = WorldConfig {
        referee: RefereeMode::On,
        ..WorldConfig::noiseless()
    };
    if let Some(seed) = noise_seed {
        config.seed = seed;
        config.noise = NoiseConfig::server();
    }
    let mut w = World::new(config);
    w.add_player(agent(), Role::FieldPlayer).unwrap();
    w.add_player(opponent(), Role::FieldPlayer).unwrap();
    w.trainer_change_mode(PlayMode::PlayOn);
    w.trainer_move_ball(Vec2::new(0.0, -20.0), Vec2::ZERO);
    w.trainer_move_player(agent(), agent_at, Some(90.0), Some(Vec2::ZERO))
        .unwrap();
    w.trainer_move_player(opponent(), opponent_at, Some(180.0), Some(Vec2::ZERO))
        .unwrap();
    w
}

/// One cycle of the run: the state after the step, as the detectors see it.
struct Seen {
    agent_m: Vec2,
    opponent_m: Vec2,
}

/// The agent starts with its body at 90° and the opponent straight ahead along +x: nine
/// `turn -10` commands (a turn at rest is exact) face it in cycles 0..=8.
const FACE_TURNS: u32 = 9;
/// The first cycle whose action is a dash.
const FIRST_DASH: usize = FACE_TURNS as usize;
/// The last cycle of every run: 30 dashes.
const LAST: u32 = FACE_TURNS + 29;

/// Runs the scripted agent: cycles 0..`FACE_TURNS` turn by -10° (`turn-10`), then every
/// cycle up to `last_cycle` dashes with `action`'s power along the body. Each cycle's
/// detector input is that cycle's state (after step `c`) with the action chosen from it
/// (executed in step `c + 1`), as the runner feeds them. Returns the flaws and the states.
fn run(w: &mut World, action: Action, last_cycle: u32) -> (Vec<Flaw>, Vec<Seen>) {
    let power = match action {
        Action::Dash60 => 60.0,
        Action::Dash99 => 99.0,
        other => panic!("not a dash: {other}"),
    };
    let mut detectors = LiveDetectors::new(FlawConfig::default());
    let mut flaws = Vec::new();
    let mut seen = Vec::new();
    for cycle in 0..=last_cycle {
        let me = w.player(agent()).unwrap().pos;
        let them = w.player(opponent()).unwrap().pos;
        seen.push(Seen {
            agent_m: me,
            opponent_m: them,
        });
        let (chosen, command) = if cycle < FACE_TURNS {
            (Action::TurnMinus10, Command::Turn { moment_deg: -10.0 })
        } else {
            if cycle == FACE_TURNS {
                let body = w.player(agent()).unwrap().body_dir_deg;
                // Exact without noise; the turn noise (player_rand) leaves a few degrees.
                assert!(body.abs() < 5.0, "faces the opponent: body {body}");
            }
            (
                action,
                Command::Dash {
                    power,
                    dir_deg: 0.0,
                },
            )
        };
        let v = |p: Vec2| AgentVec2::new(p.x, p.y);
        let input = CycleInput {
            cycle,
            play_on: w.play_mode() == PlayMode::PlayOn,
            action: chosen,
            rule: None,
            truth: Some(Truth::from_positions(v(me), v(w.ball().pos), [v(them)])),
            percept: &std::collections::BTreeMap::<String, f64>::new(),
        };
        flaws.extend(detectors.push(&input));
        w.apply_command(agent(), &command).unwrap();
        w.step();
    }
    flaws.extend(detectors.finish());
    (flaws, seen)
}

fn collision_windows(flaws: &[Flaw]) -> Vec<(u32, u32)> {
    flaws
        .iter()
        .filter(|f| f.kind == FlawKind::CollisionStuck)
        .map(|f| (f.first_cycle, f.last_cycle))
        .collect()
}

#[track_caller]
fn close(what: &str, actual: f64, expected: f64) {
    assert!(
        (actual - expected).abs() < 1e-9,
        "{what}: got {actual}, expected {expected}"
    );
}

#[test]
fn an_agent_dashing_into_a_free_standing_opponent_pushes_it_along_and_is_not_stuck() {
    // Noise off, aimed exactly at the centre: each step the agent moves d into the opponent
    // and the separation puts both 0.6 m apart around their midpoint, so both advance d / 2.
    // The agent's velocity after the collision is -0.1 × 0.4 × d, so at steady state
    // d = 0.36 / (1 + 0.04) and the pair moves 0.1731 m per cycle: past 0.5 m within three
    // cycles, so no stretch of ten dashes stays near its start (checked from the tenth dash).
    let mut w = world(None, Vec2::ZERO, Vec2::new(0.7, 0.0));
    let (flaws, seen) = run(&mut w, Action::Dash60, LAST);
    assert_eq!(collision_windows(&flaws), vec![]);
    let steady = 0.36 / 1.04 / 2.0;
    for c in FIRST_DASH + 9..=LAST as usize {
        let (a, b) = (&seen[c], &seen[c - 1]);
        close(
            &format!("agent step {c}"),
            a.agent_m.x - b.agent_m.x,
            steady,
        );
        close(
            &format!("opponent step {c}"),
            a.opponent_m.x - b.opponent_m.x,
            steady,
        );
        close(
            &format!("gap {c}"),
            (a.opponent_m - a.agent_m).length(),
            0.6 + 2e-10,
        );
    }
    // Noise on (player_rand 0.1): the first lateral offset tilts the line between the
    // centres, the separation pushes the agent sideways, and it slides past the opponent.
    for seed in 1..=5 {
        let mut w = world(Some(seed), Vec2::ZERO, Vec2::new(0.7, 0.0));
        let (flaws, seen) = run(&mut w, Action::Dash99, LAST);
        assert_eq!(collision_windows(&flaws), vec![], "seed {seed}");
        let last = seen.last().unwrap();
        assert!(
            last.agent_m.x > last.opponent_m.x + 10.0,
            "the agent slid past: agent {:?}, opponent {:?}",
            last.agent_m,
            last.opponent_m
        );
    }
}

#[test]
fn an_agent_dashing_into_an_opponent_on_the_edge_of_the_area_is_stuck_from_the_cycle_it_is_held() {
    // The opponent stands on the area's edge (x = 57.5), the agent 0.7 m in front of it.
    // dash60 (noise off), counting from the first dash (cycle f = 9, the agent at 56.8, the
    // gap 0.7 m: in contact): per step the agent moves 0.36 (then 0.3456,
    // 0.346176, ... as its collided velocity is -0.1 × 0.4 × its displacement), the pair is
    // separated around the midpoint, and the referee puts the opponent back on the edge:
    //   cycle f+1: agent 57.03      (anchor 56.8 + 0.23,   gap 0.47)
    //   cycle f+2: agent 57.1378    (+0.3378,              gap 0.3622)
    //   cycle f+3: agent 57.191988  (+0.391988,            gap 0.308012)
    //   cycle f+4: the agent's move takes it to 57.538141, past the opponent's centre; the
    //            separation puts it beyond the opponent, the referee back on the edge at
    //            57.5 (0.7 m from the stretch's start: the stretch restarts there), and the
    //            opponent at 57.219070.
    //   cycles f+5..: every dash carries the agent out beyond 57.5 + 0.6 gap-free, the referee
    //            puts it back on the edge: it stays at 57.5, 0.280930 m from the opponent
    //            (contact: <= 0.8 m), dashing.
    // collision-stuck's stretch therefore runs from cycle f+4 = 13 to the last dash (38); the
    // one of cycles f..=f+3 is four cycles long, under the ten of collision_min_cycles.
    let mut w = world(
        None,
        Vec2::new(AREA_EDGE_X_M - 0.7, 10.0),
        Vec2::new(AREA_EDGE_X_M, 10.0),
    );
    let (flaws, seen) = run(&mut w, Action::Dash60, LAST);
    assert_eq!(collision_windows(&flaws), vec![(13, LAST)]);
    let stuck = flaws
        .iter()
        .find(|f| f.kind == FlawKind::CollisionStuck)
        .unwrap();
    assert!(stuck.rules.is_empty());
    let f = FIRST_DASH;
    close("first dash (turned in place)", seen[f].agent_m.x, 56.8);
    close("f+1", seen[f + 1].agent_m.x, 57.03);
    close("f+2", seen[f + 2].agent_m.x, 57.1378);
    close("f+3", seen[f + 3].agent_m.x, 57.191988);
    for s in &seen[f + 1..=f + 3] {
        close("opponent on the edge", s.opponent_m.x, AREA_EDGE_X_M);
    }
    for (c, s) in seen.iter().enumerate().skip(f + 4) {
        close(
            &format!("agent held, cycle {c}"),
            s.agent_m.x,
            AREA_EDGE_X_M,
        );
        close(&format!("opponent, cycle {c}"), s.opponent_m.x, 57.21907048);
        assert!((s.agent_m.y - 10.0).abs() < 1e-12 && (s.opponent_m.y - 10.0).abs() < 1e-12);
    }
    // The other flaws: none (no kick, 90° of turning is no loop, no-effect needs percept
    // attributes).
    assert_eq!(flaws.len(), 1, "{flaws:?}");

    // dash99: 0.594 per step, so the agent is past the opponent at f+2 already (f+1:
    // 56.8 + 0.347; f+2: held on the edge): stuck from f+2 = 11 to 38.
    let mut w = world(
        None,
        Vec2::new(AREA_EDGE_X_M - 0.7, 10.0),
        Vec2::new(AREA_EDGE_X_M, 10.0),
    );
    let (flaws, seen) = run(&mut w, Action::Dash99, LAST);
    assert_eq!(collision_windows(&flaws), vec![(11, LAST)]);
    close("dash99 f+1", seen[FIRST_DASH + 1].agent_m.x, 57.147);
    close("dash99 f+2", seen[FIRST_DASH + 2].agent_m.x, AREA_EDGE_X_M);
}
