//! The store issue's second bench target: a recorded match against the zone defence, played
//! on one thread, against the same match unrecorded, in the same run. The rules are PART's
//! on the reference 5,370-instance trace; each round plays the same seeds unrecorded and
//! recorded, interleaved, and the best round of each counts. Figures are process CPU time
//! (the recorder's writer thread included, so "one core" means all the work) and wall time.
//!
//! Three modes: unrecorded; recorded as a summary (the evaluation default: the session, its
//! episode and the flaws found live, no per-cycle messages); recorded with every cycle.
//!
//! Run: `cargo bench -p touchline-daemon --bench recorded_match` (`RECORDED_MATCHES`, default
//! 4 matches per round; `RECORDED_ROUNDS`, default 3; `RECORDED_MODES=unrecorded`, `summary`
//! or `recorded` plays only that one, e.g. to count instructions of each under valgrind).
//! Under `taskset -c 0` the wall figures are one core's too.

use std::sync::atomic::AtomicBool;
use std::time::Instant;
use touchline_agent::runner::PerceptionPath;
use touchline_agent::scenario::ScenarioKind;
use touchline_app::evaluate::{play_parallel, EpisodeTask, PlayConfig};
use touchline_app::rules::PlayableRules;
use touchline_flaws::FlawConfig;
use touchline_learner::{learn, parse_arff, PartOptions};
use touchline_store::RuleSetVersion;

mod common;
use common::{env_u64, process_cpu_s};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let matches = env_u64("RECORDED_MATCHES", 4);
    let rounds = env_u64("RECORDED_ROUNDS", 3);
    let modes = std::env::var("RECORDED_MODES").unwrap_or_else(|_| "all".into());
    let arff = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../learner/tests/data/arff/robosoccer_5370.arff"
    );
    let text = std::fs::read_to_string(arff)?;
    let data = parse_arff(&text).map_err(|e| format!("{arff}: {e}"))?;
    let rules = PlayableRules::new(learn(&data, &PartOptions::default()))?;
    let players = vec![(RuleSetVersion(1), rules)];
    let tasks: Vec<EpisodeTask> = (0..matches)
        .map(|k| EpisodeTask {
            player: 0,
            scenario: ScenarioKind::Match,
            seed: 1 + k,
        })
        .collect();

    let dir = tempfile::tempdir()?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()?;
    let store = rt.block_on(touchline_store::Store::open(dir.path()))?;
    let handle = rt.handle().clone();
    // (wall, cpu) best per mode.
    const MODES: [(&str, bool, bool); 3] = [
        ("unrecorded", false, false),
        ("summary", true, false),
        ("recorded", true, true),
    ];
    let mut best = [(f64::INFINITY, f64::INFINITY); 3];
    let mut cycles = 0u64;
    for round in 0..rounds {
        for (mode, &(name, record, record_cycles)) in MODES.iter().enumerate() {
            if modes != "all" && modes != name {
                continue;
            }
            let config = PlayConfig {
                threads: 1,
                record,
                record_cycles,
                perception: PerceptionPath::Text,
                flaws: FlawConfig::default(),
            };
            let stop = AtomicBool::new(false);
            let played = std::sync::atomic::AtomicU64::new(0);
            let (t, cpu0) = (Instant::now(), process_cpu_s());
            play_parallel(&store, &handle, &players, &tasks, &config, &stop, &|d| {
                played.fetch_add(d.cycles, std::sync::atomic::Ordering::Relaxed);
                Ok(())
            })?;
            let (wall, cpu) = (t.elapsed().as_secs_f64(), process_cpu_s() - cpu0);
            cycles = played.into_inner();
            println!(
                "round {round}: {name}: {matches} matches, {cycles} cycles, wall {wall:.3} s, CPU {cpu:.3} s",
            );
            best[mode] = (best[mode].0.min(wall), best[mode].1.min(cpu));
        }
    }
    let per = |s: f64| 1e6 * s / cycles.max(1) as f64;
    let (u_wall, u_cpu) = best[0];
    println!(
        "unrecorded: {:.2} us/cycle CPU, {:.2} us/cycle wall",
        per(u_cpu),
        per(u_wall)
    );
    for (&(name, ..), &(wall, cpu)) in MODES.iter().zip(&best).skip(1) {
        if !cpu.is_finite() {
            continue;
        }
        println!(
            "{name}: {:.2} us/cycle CPU, {:.2} us/cycle wall (recording adds {:.2} us/cycle CPU)",
            per(cpu),
            per(wall),
            per(cpu - u_cpu)
        );
        println!(
            "{name} match speed / unrecorded: {:.2} on CPU time (one core), {:.2} on wall time; target >= 0.70",
            u_cpu / cpu,
            u_wall / wall
        );
    }
    rt.block_on(store.close());
    Ok(())
}
