//! Flaw detection cost and the stats query, each with a baseline measured in the same run:
//! - detection over every cycle of a simulated match versus the simulation of that match
//!   (the embedded simulator, the zone team, the demonstrator, the text perception path);
//! - `flaw_stats` over 100,000 generated sessions versus a plain scan of the sessions table;
//! - what the stats totals (migration 0005's triggers) cost the writes: generating the same
//!   sessions, episodes and flaws into a catalogue at migration 0004 and into a full one.
//!
//! Run: `cargo bench -p touchline-flaws --bench detect`. The ratios print first, then
//! divan's table.

use std::sync::OnceLock;
use std::time::{Duration, Instant};
use touchline_agent::action::Action;
use touchline_agent::attributes::Attributes;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord, EpisodeSpec, NoObserver,
};
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::escape::scenario_opponents;
use touchline_flaws::{from_runner, CycleInput, FlawConfig, LiveDetectors, RuleRef, Truth};
use touchline_store::flaws::{FlawGroupBy, FlawStatsQuery};
use touchline_store::Store;

/// Cycles of the benchmarked match: one half.
const MATCH_CYCLES: u32 = 3000;
/// Sessions generated for the stats query.
const SESSIONS: u32 = 100_000;
/// Sessions generated for the write-cost comparison.
const WRITE_SESSIONS: u32 = 10_000;

/// One recorded detector input, owned.
struct OwnedInput {
    cycle: u32,
    play_on: bool,
    action: Action,
    rule: Option<RuleRef>,
    truth: Option<Truth>,
    attributes: Attributes,
}

impl OwnedInput {
    fn view(&self) -> CycleInput<'_> {
        CycleInput {
            cycle: self.cycle,
            play_on: self.play_on,
            action: self.action,
            rule: self.rule,
            truth: self.truth,
            percept: &self.attributes,
        }
    }
}

struct Capture(Vec<OwnedInput>);

impl CycleObserver for Capture {
    fn cycle(&mut self, record: &CycleRecord<'_>) {
        if let Some(i) = from_runner(record, 1) {
            self.0.push(OwnedInput {
                cycle: i.cycle,
                play_on: i.play_on,
                action: i.action,
                rule: i.rule,
                truth: i.truth,
                attributes: record
                    .agent
                    .map(|a| a.percept.attributes)
                    .unwrap_or_default(),
            });
        }
    }
}

fn spec() -> EpisodeSpec {
    EpisodeSpec {
        max_cycles: Some(MATCH_CYCLES),
        ..EpisodeSpec::new(ScenarioKind::Match, 7)
    }
}

fn simulate(observer: &mut dyn CycleObserver) {
    let mut demo = Demonstrator::new(DemonstratorConfig {
        seed: 7,
        ..DemonstratorConfig::default()
    });
    let mut team = scenario_opponents(ScenarioKind::Match);
    let result = run_episode(
        &spec(),
        Controller::Agent(&mut demo),
        team.as_mut()
            .map(|t| t.as_mut() as &mut dyn touchline_agent::team::TeamPolicy),
        observer,
    );
    divan::black_box(result.ok());
}

fn match_inputs() -> &'static [OwnedInput] {
    static INPUTS: OnceLock<Vec<OwnedInput>> = OnceLock::new();
    INPUTS.get_or_init(|| {
        let mut capture = Capture(Vec::new());
        simulate(&mut capture);
        capture.0
    })
}

fn detect_all(inputs: &[OwnedInput]) -> usize {
    let mut d = LiveDetectors::new(FlawConfig::default());
    let mut n = 0;
    for i in inputs {
        n += d.push(&i.view()).len();
    }
    n + d.finish().len()
}

/// A store of `SESSIONS` generated sessions, 1 to 3 trials each, and flaws in about one
/// trial in eight (the paper's 12 %), each with one to three rules.
struct StatsFixture {
    _dir: tempfile::TempDir,
    runtime: tokio::runtime::Runtime,
    store: Store,
}

fn fixture() -> &'static StatsFixture {
    static FIXTURE: OnceLock<StatsFixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        let store = runtime.block_on(async {
            let store = Store::open(dir.path()).await.expect("store");
            generate(store.pool(), SESSIONS).await;
            store
        });
        StatsFixture {
            _dir: dir,
            runtime,
            store,
        }
    })
}

async fn generate(pool: &sqlx::AnyPool, sessions: u32) {
    let kinds = ["kick-forever", "turn-cycle", "collision-stuck", "no-effect"];
    let scenarios = ["find-ball", "dribble-static", "match"];
    let session_kinds = ["agent", "agent", "synthetic", "human"];
    let mut tx = pool.begin().await.expect("begin");
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut flaw_id: i64 = 0;
    for id in 1..=i64::from(sessions) {
        let kind = session_kinds[(next() % 4) as usize];
        let version = (kind == "agent").then(|| 1 + (next() % 20) as i64);
        let trials = 1 + (next() % 3) as i64;
        let cycles = trials * 1000;
        sqlx::query(
            "INSERT INTO sessions (id, kind, scenario, seed, rule_set_version, server_mode, \
             protocol_version, controlled_side, controlled_unum, started_at_ms, cycles, status, \
             mcap_path) VALUES (?, ?, ?, ?, ?, 'embedded', 19, 'l', 1, ?, ?, 'complete', '')",
        )
        .bind(id)
        .bind(kind)
        .bind(scenarios[(next() % 3) as usize])
        .bind(id)
        .bind(version)
        .bind(id * 1000)
        .bind(cycles)
        .execute(&mut *tx)
        .await
        .expect("session");
        for t in 0..trials {
            sqlx::query(
                "INSERT INTO episodes (session_id, episode_index, first_cycle, last_cycle, result) \
                 VALUES (?, ?, ?, ?, 'timeout')",
            )
            .bind(id)
            .bind(t)
            .bind(t * 1000)
            .bind(t * 1000 + 999)
            .execute(&mut *tx)
            .await
            .expect("episode");
            if next() % 8 != 0 {
                continue;
            }
            flaw_id += 1;
            let first = t * 1000 + (next() % 900) as i64;
            sqlx::query(
                "INSERT INTO flaws (id, session_id, episode_index, kind, first_cycle, last_cycle, \
                 detected_at_ms) VALUES (?, ?, ?, ?, ?, ?, 0)",
            )
            .bind(flaw_id)
            .bind(id)
            .bind(t)
            .bind(kinds[(next() % 4) as usize])
            .bind(first)
            .bind(first + 20)
            .execute(&mut *tx)
            .await
            .expect("flaw");
            if let Some(v) = version {
                for r in 0..1 + (next() % 3) as i64 {
                    sqlx::query(
                        "INSERT OR IGNORE INTO flaw_rules (flaw_id, rule_set_version, rule_index, \
                         fired_count) VALUES (?, ?, ?, ?)",
                    )
                    .bind(flaw_id)
                    .bind(v)
                    .bind((next() % 40) as i64 + r)
                    .bind(1 + (next() % 20) as i64)
                    .execute(&mut *tx)
                    .await
                    .expect("flaw rule");
                }
            }
        }
    }
    tx.commit().await.expect("commit");
    sqlx::query("ANALYZE").execute(pool).await.expect("analyze");
}

/// Generating `WRITE_SESSIONS` sessions into a catalogue migrated up to 0004 only (no stats
/// triggers) and into a full store: (without, with).
fn write_cost() -> (Duration, Duration) {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    runtime.block_on(async {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../migrations");
        let first_four = tempfile::tempdir().expect("temp dir");
        for entry in std::fs::read_dir(&root).expect("migrations") {
            let path = entry.expect("entry").path();
            let name = path
                .file_name()
                .expect("name")
                .to_string_lossy()
                .to_string();
            if name.as_str() < "0005" {
                std::fs::copy(&path, first_four.path().join(&name)).expect("copy");
            }
        }
        let without_dir = tempfile::tempdir().expect("temp dir");
        // The store's own settings (WAL, synchronous NORMAL, foreign keys), through the Any
        // driver its pool uses.
        sqlx::any::install_default_drivers();
        let url = format!(
            "sqlite://{}?mode=rwc",
            without_dir
                .path()
                .join(touchline_store::CATALOGUE_FILE)
                .display()
        );
        let pool = sqlx::any::AnyPoolOptions::new()
            .after_connect(|conn, _| {
                Box::pin(async move {
                    sqlx::Executor::execute(
                        &mut *conn,
                        "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL; \
                         PRAGMA foreign_keys = ON;",
                    )
                    .await?;
                    Ok(())
                })
            })
            .connect(&url)
            .await
            .expect("pool");
        sqlx::migrate::Migrator::new(first_four.path())
            .await
            .expect("migrator")
            .run(&pool)
            .await
            .expect("migrate to 0004");
        let start = Instant::now();
        generate(&pool, WRITE_SESSIONS).await;
        let without = start.elapsed();
        pool.close().await;
        let with_dir = tempfile::tempdir().expect("temp dir");
        let store = Store::open(with_dir.path()).await.expect("store");
        let start = Instant::now();
        generate(store.pool(), WRITE_SESSIONS).await;
        let with = start.elapsed();
        store.close().await;
        (without, with)
    })
}

fn stats(by: FlawGroupBy) -> usize {
    let f = fixture();
    f.runtime
        .block_on(f.store.flaw_stats(&FlawStatsQuery {
            by,
            session_kind: None,
        }))
        .expect("stats")
        .len()
}

fn scan_sessions() -> i64 {
    let f = fixture();
    f.runtime
        .block_on(async {
            sqlx::query_as::<_, (i64,)>(
                "SELECT SUM(cycles) FROM sessions WHERE status <> 'deleted'",
            )
            .fetch_one(f.store.pool())
            .await
        })
        .expect("scan")
        .0
}

/// The best of `runs` timings of `f`.
fn best_of(runs: u32, mut f: impl FnMut()) -> Duration {
    (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn report() {
    let inputs = match_inputs();
    let sim = best_of(3, || simulate(&mut NoObserver));
    let detect = best_of(10, || {
        divan::black_box(detect_all(inputs));
    });
    println!(
        "detection: {} cycles of a match in {:.3} ms; simulating them (baseline) {:.1} ms; \
         detection is {:.3} % of the simulation ({:.0} ns per cycle)",
        inputs.len(),
        detect.as_secs_f64() * 1e3,
        sim.as_secs_f64() * 1e3,
        100.0 * detect.as_secs_f64() / sim.as_secs_f64(),
        detect.as_secs_f64() * 1e9 / inputs.len().max(1) as f64,
    );
    let start = Instant::now();
    fixture();
    println!(
        "stats fixture: {SESSIONS} sessions generated in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    let scan = best_of(5, || {
        divan::black_box(scan_sessions());
    });
    for by in [
        FlawGroupBy::Version,
        FlawGroupBy::Scenario,
        FlawGroupBy::Kind,
        FlawGroupBy::Rule,
    ] {
        let t = best_of(5, || {
            divan::black_box(stats(by));
        });
        println!(
            "stats --by {}: {:.2} ms over {SESSIONS} sessions (baseline scan of sessions {:.1} ms, \
             ratio {:.4}x, i.e. the scan takes {:.0}x as long)",
            by.as_str(),
            t.as_secs_f64() * 1e3,
            scan.as_secs_f64() * 1e3,
            t.as_secs_f64() / scan.as_secs_f64(),
            scan.as_secs_f64() / t.as_secs_f64()
        );
    }
    let (without, with) = write_cost();
    println!(
        "writes: {WRITE_SESSIONS} sessions with their episodes, flaws and rule counts in {:.0} ms \
         with the stats triggers against {:.0} ms at migration 0004 (baseline): ratio {:.2}x",
        with.as_secs_f64() * 1e3,
        without.as_secs_f64() * 1e3,
        with.as_secs_f64() / without.as_secs_f64()
    );
}

fn main() {
    report();
    divan::main();
}

/// Baseline: simulating one half of a match.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn simulate_match_half() {
    simulate(&mut NoObserver);
}

/// Detection over every cycle of that half.
#[divan::bench(sample_count = 20)]
fn detect_match_half() -> usize {
    detect_all(match_inputs())
}

/// Baseline: one scan of the sessions table.
#[divan::bench(sample_count = 10)]
fn scan_100k_sessions() -> i64 {
    scan_sessions()
}

/// `flaw_stats` by each grouping over 100,000 sessions.
#[divan::bench(sample_count = 10, args = ["version", "scenario", "kind", "rule"])]
fn stats_100k_sessions(by: &str) -> usize {
    let by = match by {
        "version" => FlawGroupBy::Version,
        "scenario" => FlawGroupBy::Scenario,
        "kind" => FlawGroupBy::Kind,
        _ => FlawGroupBy::Rule,
    };
    stats(by)
}
