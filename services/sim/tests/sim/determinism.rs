//! Same seed and same commands give the same trajectory bit for bit.

use touchline_sim::episode::{decide, episode_world, EpisodeConfig};
use touchline_sim::World;

/// Every f64 of the state, as bits.
fn fingerprint(w: &World, out: &mut Vec<u64>) {
    let b = w.ball();
    out.extend([b.pos.x, b.pos.y, b.vel.x, b.vel.y].map(f64::to_bits));
    for p in w.players() {
        out.extend(
            [
                p.pos.x,
                p.pos.y,
                p.vel.x,
                p.vel.y,
                p.body_dir_deg,
                p.neck_dir_deg,
                p.stamina,
                p.effort,
                p.recovery,
                p.capacity,
            ]
            .map(f64::to_bits),
        );
    }
    out.push(u64::from(w.time()));
}

fn trajectory(seed: u64, cycles: usize) -> Vec<u64> {
    let mut w = episode_world(&EpisodeConfig {
        seed,
        opponents: 4,
        ..EpisodeConfig::default()
    });
    let mut out = Vec::new();
    for _ in 0..cycles {
        let commands: Vec<_> = w
            .players()
            .iter()
            .filter_map(|p| decide(&w, p).map(|c| (p.id, c)))
            .collect();
        for (id, c) in commands {
            w.apply_command(id, &c).unwrap();
        }
        w.step();
        fingerprint(&w, &mut out);
    }
    out
}

#[test]
fn same_seed_same_commands_same_bits() {
    let a = trajectory(7, 400);
    let b = trajectory(7, 400);
    assert_eq!(a.len(), b.len());
    assert!(a == b, "two runs with seed 7 differ");
    let c = trajectory(8, 400);
    assert!(
        a != c,
        "seeds 7 and 8 gave the same trajectory: is the noise on?"
    );
}

#[test]
fn noisy_scripts_repeat_exactly() {
    let text = |seed: &str| {
        format!(
            "noise {seed}\nplace ball 0 0 1 0.5\nplace l 1 -1 0 0\nplace r 1 5 0 180\n\
             at 1 l 1 kick 100 10\nat 1 r 1 dash 100\nat 2 l 1 turn 45\nat 3 l 1 dash 100 30\nrun 40\n"
        )
    };
    let a = touchline_sim::script::parse(&text("on 5")).unwrap().csv();
    let b = touchline_sim::script::parse(&text("on 5")).unwrap().csv();
    let c = touchline_sim::script::parse(&text("on 6")).unwrap().csv();
    let quiet = touchline_sim::script::parse(&text("off")).unwrap().csv();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(a, quiet);
    assert_eq!(a.lines().count(), 1 + 40 * 3);
}
