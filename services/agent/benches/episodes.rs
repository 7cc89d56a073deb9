//! Episode throughput of the agent on the embedded simulator: the text perception path (the
//! real server's: print see/sense_body, parse with touchline-protocol) against the structured
//! shortcut, with the bare simulator stepping the same number of cycles as the baseline.

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::runner::{run_episode, Controller, EpisodeSpec, NoObserver, PerceptionPath};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::StaticTeam;
use touchline_sim as sim;

const CYCLES: u32 = 500;

fn main() {
    divan::main();
}

fn episode(perception: PerceptionPath) -> u32 {
    let mut demo = Demonstrator::new(DemonstratorConfig::default());
    let mut opp = StaticTeam::new(Side::Right);
    let spec = EpisodeSpec {
        perception,
        max_cycles: Some(CYCLES),
        ..EpisodeSpec::new(ScenarioKind::DribbleStatic, 3)
    };
    let out = run_episode(
        &spec,
        Controller::Agent(&mut demo),
        Some(&mut opp),
        &mut NoObserver,
    );
    out.map(|o| o.cycles).unwrap_or(0)
}

/// Baseline: the simulator alone, 12 players, the striker dashing, for the same cycles.
#[divan::bench]
fn baseline_sim_only() -> u32 {
    let mut w = sim::World::new(sim::WorldConfig::default());
    let mut ids = Vec::new();
    for (side, n) in [(sim::Side::Left, 1u8), (sim::Side::Right, 11)] {
        for u in 1..=n {
            if let Some(id) = sim::PlayerId::new(side, u) {
                let _ = w.add_player(id, sim::Role::FieldPlayer);
                ids.push(id);
            }
        }
    }
    w.trainer_change_mode(sim::PlayMode::PlayOn);
    for _ in 0..CYCLES {
        let _ = w.apply_command(
            ids[0],
            &sim::Command::Dash {
                power: 60.0,
                dir_deg: 0.0,
            },
        );
        w.step();
    }
    w.time()
}

#[divan::bench]
fn dribble_static_text_path() -> u32 {
    episode(PerceptionPath::Text)
}

#[divan::bench]
fn dribble_static_structured_path() -> u32 {
    episode(PerceptionPath::Structured)
}
