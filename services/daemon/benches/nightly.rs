//! The nightly job, timed: record synthetic demonstrations (~25,000 instances, setup), then
//! one retrain (PART + 10-fold CV on them, 100 evaluation matches of 6,000 cycles on two
//! threads, recorded, flaws detected). Baseline in the same run: the same matches played on
//! one thread without recording, for a few seeds, scaled to 100.
//!
//! Sizes: `NIGHTLY_INSTANCES` (25000), `NIGHTLY_MATCHES` (100), `NIGHTLY_BASELINE_MATCHES` (4).

use std::sync::atomic::AtomicBool;
use std::time::Instant;
use touchline_agent::runner::PerceptionPath;
use touchline_agent::scenario::ScenarioKind;
use touchline_app::demonstrations::{record_demonstrations, DemonstrationPlan};
use touchline_app::evaluate::{play_parallel, EpisodeTask, PlayConfig};
use touchline_app::registry::Registry;
use touchline_app::retrain::load_rules;
use touchline_app::settings::RetrainConfig;
use touchline_daemon::demo::{demo_config, retrain_now};
use touchline_flaws::FlawConfig;

mod common;
use common::{env_u64, process_cpu_s};

/// Matches of player 0 on seeds 1..=n.
fn match_tasks(n: u64) -> Vec<EpisodeTask> {
    (0..n)
        .map(|k| EpisodeTask {
            player: 0,
            scenario: ScenarioKind::Match,
            seed: 1 + k,
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let instances = env_u64("NIGHTLY_INSTANCES", 25_000);
    let matches = env_u64("NIGHTLY_MATCHES", 100) as u32;
    let baseline_matches = env_u64("NIGHTLY_BASELINE_MATCHES", 4) as usize;
    let scaling_matches = env_u64("NIGHTLY_SCALING_MATCHES", 4) as usize;
    let dir = tempfile::tempdir()?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let store = rt.block_on(touchline_store::Store::open(dir.path()))?;
    let registry = Registry::new(store.clone());

    let t = Instant::now();
    let handle = rt.handle().clone();
    let plan = DemonstrationPlan {
        target_instances: instances,
        ..DemonstrationPlan::default()
    };
    let recorded = record_demonstrations(&store, &handle, &plan)?;
    println!(
        "setup: recorded {} synthetic sessions, {} cycles in {:.1} s",
        recorded.sessions.len(),
        recorded.cycles,
        t.elapsed().as_secs_f64()
    );

    let mut config = demo_config(&RetrainConfig::default(), matches, 0);
    config.evaluation.threads = 2;
    let (t, cpu0) = (Instant::now(), process_cpu_s());
    let result = rt.block_on(retrain_now(&registry, &config))?;
    let nightly_s = t.elapsed().as_secs_f64();
    let nightly_cpu_s = process_cpu_s() - cpu0;
    println!(
        "nightly: {} instances, {} rules, CV accuracy {:.2}%, {} matches ({} cycles, {} flaws): train {:.1} s + evaluate {:.1} s = {:.1} s total",
        result.instances,
        result.rule_count,
        100.0 * result.cv_accuracy.unwrap_or(0.0),
        result.episodes_played,
        result.cycles,
        result.flaws,
        result.train_secs,
        result.evaluate_secs,
        nightly_s
    );
    println!(
        "nightly: goals {}-{}, target 120 s: {}",
        result.goals_for,
        result.goals_against,
        if nightly_s < 120.0 { "met" } else { "MISSED" }
    );
    println!(
        "nightly: process CPU {:.1} s over {:.1} s wall (CPU/wall {:.2})",
        nightly_cpu_s,
        nightly_s,
        nightly_cpu_s / nightly_s.max(1e-9)
    );

    // Baseline: one thread, no recording, a few matches, scaled.
    let rules = load_rules(&registry, &handle, result.version)?;
    let players = vec![(result.version, rules)];
    let tasks = match_tasks(baseline_matches as u64);
    let config = PlayConfig {
        threads: 1,
        record: false,
        record_cycles: false,
        perception: PerceptionPath::Text,
        flaws: FlawConfig::default(),
    };
    let stop = AtomicBool::new(false);
    let t = Instant::now();
    play_parallel(&store, &handle, &players, &tasks, &config, &stop, &|_| {
        Ok(())
    })?;
    let per_match = t.elapsed().as_secs_f64() / baseline_matches.max(1) as f64;
    let serial_s = per_match * f64::from(matches);
    println!(
        "baseline: one thread, unrecorded: {:.2} s per match, {:.1} s for {} matches",
        per_match, serial_s, matches
    );
    println!(
        "ratio: nightly evaluation (2 threads, recorded) {:.2}x the one-thread baseline; paper: 6 matches in 3600 s ({:.0}x slower per match than the nightly)",
        serial_s / result.evaluate_secs.max(1e-9),
        (3600.0 / 6.0) / (result.evaluate_secs / f64::from(matches.max(1)))
    );
    scaling(&store, &handle, &players, scaling_matches)?;
    rt.block_on(store.close());
    Ok(())
}

/// Plays the same matches on one and on two threads, unrecorded and recorded, in this run:
/// wall time, process CPU time and their ratio (≈ threads when the workers really run in
/// parallel on an otherwise idle machine).
fn scaling(
    store: &touchline_store::Store,
    handle: &tokio::runtime::Handle,
    players: &[(
        touchline_store::RuleSetVersion,
        touchline_app::rules::PlayableRules,
    )],
    matches: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    if matches == 0 {
        return Ok(());
    }
    // Calibration: what two busy threads get from this (shared) machine right now.
    let (t, cpu0) = (Instant::now(), process_cpu_s());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                let start = Instant::now();
                let mut x = 1u64;
                while start.elapsed().as_secs_f64() < 1.0 {
                    for _ in 0..10_000 {
                        x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                    }
                }
                std::hint::black_box(x);
            });
        }
    });
    println!(
        "scaling: calibration, 2 spinning threads for 1 s: CPU/wall {:.2} (2.00 on an idle 2-core machine)",
        (process_cpu_s() - cpu0) / t.elapsed().as_secs_f64()
    );
    let mut per_match = Vec::new();
    for record in [false, true] {
        for threads in [1usize, 2] {
            let tasks = match_tasks(matches as u64);
            let config = PlayConfig {
                threads,
                record,
                // As the nightly job records them: a summary per episode.
                record_cycles: false,
                perception: PerceptionPath::Text,
                flaws: FlawConfig::default(),
            };
            let stop = AtomicBool::new(false);
            let (t, cpu0) = (Instant::now(), process_cpu_s());
            play_parallel(store, handle, players, &tasks, &config, &stop, &|_| Ok(()))?;
            let wall_s = t.elapsed().as_secs_f64();
            let cpu_s = process_cpu_s() - cpu0;
            per_match.push(wall_s / matches as f64);
            println!(
                "scaling: {} matches, {} thread(s), {}: wall {:.2} s, CPU {:.2} s, CPU/wall {:.2}, {:.3} s wall per match",
                matches,
                threads,
                if record { "recorded" } else { "unrecorded" },
                wall_s,
                cpu_s,
                cpu_s / wall_s.max(1e-9),
                wall_s / matches as f64
            );
        }
    }
    if let [u1, u2, r1, r2] = per_match[..] {
        println!(
            "scaling: speed-up of 2 threads over 1: unrecorded {:.2}x, recorded {:.2}x; recorded / unrecorded speed: 1 thread {:.2}, 2 threads {:.2}",
            u1 / u2,
            r1 / r2,
            u1 / r1,
            u2 / r2
        );
    }
    Ok(())
}
