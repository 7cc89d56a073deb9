//! Evaluation workers as real processes sharing one catalogue: a retrain whose own process
//! plays nothing (`threads = 0`) finishes with the same result and the same matches whether
//! one `touchline worker` or three play its episodes; a worker stopped with SIGTERM gives its
//! episode back at once; and a worker killed with SIGKILL while it holds an episode costs only
//! that episode, which another worker plays again once the lease runs out.

// Test code: a failed step should stop the test with its backtrace, helpers included.
#![allow(clippy::unwrap_used)]

use crate::daemon::{seed_sessions, touchline_command, Reaped};
use serde_json::Value;
use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use touchline_app::registry::{EpisodeRow, EpisodeState, Page, Registry};
use touchline_store::{testing, SessionFilter, SessionStatus, Store};

/// A generous bound for anything the tests wait for (debug builds on two busy cores).
const DEADLINE: Duration = Duration::from_secs(240);

/// Writes a config whose retrain learns from the synthetic sessions without cross-validation
/// and leaves its `matches` matches and `trials` trials to workers, which record every cycle
/// when `record_cycles` (a full recording: the match takes a second, not a tenth).
fn write_config(dir: &Path, matches: u32, trials: u32, record_cycles: bool) -> PathBuf {
    let path = dir.join("retrain.toml");
    std::fs::write(
        &path,
        format!(
            "[schedule]\nnightly = \"off\"\n[retrain]\nsession_kind = \"synthetic\"\n\
             [retrain.learner]\ncv_folds = 0\n\
             [retrain.evaluation]\nmatches = {matches}\ntrials = {trials}\nthreads = 0\n\
             record_cycles = {record_cycles}\n"
        ),
    )
    .unwrap();
    path
}

/// `touchline retrain` in its own process on `data`, printing its result as JSON.
fn spawn_retrain(data: &Path, config: &Path) -> Reaped {
    Reaped(
        touchline_command(data)
            .args(["--quiet", "retrain", "--format", "json", "--config"])
            .arg(config)
            .arg("--data-dir")
            .arg(data)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap(),
    )
}

/// `touchline worker` on `data` with one thread, exiting after a second with nothing to do.
fn spawn_worker(data: &Path, lease_secs: u32) -> Reaped {
    Reaped(
        touchline_command(data)
            .args([
                "worker",
                "--threads",
                "1",
                "--idle-exit-secs",
                "1",
                "--lease-secs",
            ])
            .arg(lease_secs.to_string())
            .arg("--data-dir")
            .arg(data)
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap(),
    )
}

/// Waits for `child` to exit; its exit status and stdout.
fn wait_output(child: &mut Reaped) -> (std::process::ExitStatus, String) {
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(
            start.elapsed() < DEADLINE,
            "process {} still running",
            child.id()
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut out = String::new();
    if let Some(mut stdout) = child.stdout.take() {
        stdout.read_to_string(&mut out).unwrap();
    }
    (status, out)
}

/// Polls the queue until `pred` holds of its rows; the rows then.
async fn wait_episodes(
    registry: &Registry,
    what: &str,
    pred: &dyn Fn(&[EpisodeRow]) -> bool,
) -> Vec<EpisodeRow> {
    let start = Instant::now();
    loop {
        let rows = registry.episodes(None, None).await.unwrap();
        if pred(&rows) {
            return rows;
        }
        assert!(start.elapsed() < DEADLINE, "never {what}: {rows:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The pid in a lease owner `host:pid:thread`.
fn owner_pid(owner: &str) -> u32 {
    owner.rsplit(':').nth(1).unwrap().parse().unwrap()
}

/// What an evaluation stored, without what depends on who played it (ids, sessions, times):
/// (version, scenario, seed, goals for, goals against, flaws, cycles, outcome), sorted.
type MatchKey = (u32, String, u64, u32, u32, u32, u32, Option<String>);

async fn match_keys(registry: &Registry) -> Vec<MatchKey> {
    let page = Page {
        limit: 10_000,
        offset: 0,
    };
    let mut keys: Vec<MatchKey> = registry
        .matches(None, None, page)
        .await
        .unwrap()
        .into_iter()
        .map(|m| {
            (
                m.rule_set_version.0,
                m.scenario,
                m.seed,
                m.goals_for,
                m.goals_against,
                m.flaws,
                m.cycles,
                m.outcome,
            )
        })
        .collect();
    keys.sort();
    keys
}

/// One evaluation run: the retrain on `data` (already seeded) with `workers` workers started
/// once its episodes are queued. Returns the job's result without its wall times, the stored
/// matches, and the queue's rows at the end.
async fn run_with_workers(
    data: &Path,
    config: &Path,
    workers: usize,
) -> (Value, Vec<MatchKey>, Vec<EpisodeRow>) {
    let t0 = Instant::now();
    let mut retrain = spawn_retrain(data, config);
    let store = Store::open_at(&testing::location(data)).await.unwrap();
    let registry = Registry::new(store);
    wait_episodes(&registry, "queued the episodes", &|rows| !rows.is_empty()).await;
    let mut spawned: Vec<Reaped> = (0..workers).map(|_| spawn_worker(data, 30)).collect();
    let pids: BTreeSet<u32> = spawned.iter().map(|w| w.id()).collect();
    let (status, out) = wait_output(&mut retrain);
    assert!(status.success(), "retrain: {status:?}");
    for w in &mut spawned {
        let (status, _) = wait_output(w);
        assert!(status.success(), "worker {}: {status:?}", w.id());
    }
    let mut result: Value = serde_json::from_str(&out).unwrap();
    for wall in ["train_secs", "evaluate_secs"] {
        result.as_object_mut().unwrap().remove(wall).unwrap();
    }
    let rows = registry.episodes(None, None).await.unwrap();
    for r in &rows {
        assert_eq!(r.state, EpisodeState::Done, "{r:?}");
        let pid = owner_pid(r.lease_owner.as_deref().unwrap());
        assert!(pids.contains(&pid), "{r:?} played by none of {pids:?}");
    }
    let played_by: BTreeSet<u32> = rows
        .iter()
        .map(|r| owner_pid(r.lease_owner.as_deref().unwrap()))
        .collect();
    eprintln!(
        "{workers} worker(s): {} episodes in {:.1} s, played by {} of them",
        rows.len(),
        t0.elapsed().as_secs_f64(),
        played_by.len()
    );
    let keys = match_keys(&registry).await;
    registry.store().close().await;
    (result, keys, rows)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_worker_and_three_workers_finish_an_evaluation_alike() {
    let dir = tempfile::tempdir().unwrap();
    // Seeded alike (the demonstrations are deterministic), each on a catalogue of its own: a
    // copied folder would carry a SQLite catalogue but not a PostgreSQL one.
    let (one, three) = (dir.path().join("one"), dir.path().join("three"));
    assert_eq!(
        seed_sessions(&one, 1500).await,
        seed_sessions(&three, 1500).await
    );
    let config = write_config(dir.path(), 1, 5, false);
    let (result_1, matches_1, rows_1) = run_with_workers(&one, &config, 1).await;
    let (result_3, matches_3, rows_3) = run_with_workers(&three, &config, 3).await;
    assert_eq!(result_1, result_3);
    assert_eq!(matches_1, matches_3);
    // The candidate's six episodes (no champion yet), each once, each played once.
    assert_eq!(matches_1.len(), 6, "{matches_1:?}");
    assert_eq!(result_1["episodes_played"], 6, "{result_1}");
    assert_eq!(result_1["matches"], 1);
    assert_eq!(result_1["trials"], 5);
    for rows in [&rows_1, &rows_3] {
        assert_eq!(rows.len(), 6);
        assert!(rows.iter().all(|r| r.attempts == 1), "{rows:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_worker_stopped_gives_back_its_episode_and_one_killed_costs_only_that_episode() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    seed_sessions(&data, 1500).await;
    // Every cycle recorded: the match the workers are stopped in lasts long enough to catch.
    let config = write_config(dir.path(), 1, 5, true);
    let t0 = Instant::now();
    let mut retrain = spawn_retrain(&data, &config);
    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let registry = Registry::new(store);
    wait_episodes(&registry, "queued the episodes", &|rows| !rows.is_empty()).await;
    // Each worker below starts alone, so it takes the first episode: the match, the longest.
    let lease_secs = 2;
    let held_by = |pid: u32| {
        move |r: &EpisodeRow| {
            r.state == EpisodeState::Claimed && r.lease_owner.as_deref().map(owner_pid) == Some(pid)
        }
    };
    // Mid-episode: its recording has begun (the only one, as the worker plays alone).
    let wait_recording = || async {
        let start = Instant::now();
        let recording = SessionFilter {
            status: Some(SessionStatus::Recording),
            tags: vec!["evaluation".into()],
            ..SessionFilter::default()
        };
        while registry
            .store()
            .sessions(&recording)
            .await
            .unwrap()
            .is_empty()
        {
            assert!(start.elapsed() < DEADLINE, "no worker began recording");
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    };
    // First, SIGTERM in the middle of the match: a clean exit that gives the episode back at
    // once, its attempt too.
    let mut polite = spawn_worker(&data, lease_secs);
    let polite_pid = polite.id();
    wait_episodes(&registry, "claimed by the first worker", &|rows| {
        rows.iter().any(held_by(polite_pid))
    })
    .await;
    wait_recording().await;
    let term = Command::new("kill")
        .args(["-TERM", &polite_pid.to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    let (status, _) = wait_output(&mut polite);
    assert!(status.success(), "SIGTERM: {status:?}");
    let rows = registry.episodes(None, None).await.unwrap();
    assert!(
        rows.iter()
            .all(|r| r.state == EpisodeState::Queued && r.attempts == 0 && r.lease_owner.is_none()),
        "{rows:?}"
    );
    // Then SIGKILL, in the middle of the match again.
    let mut doomed = spawn_worker(&data, lease_secs);
    let doomed_pid = doomed.id();
    let held_by_doomed = held_by(doomed_pid);
    wait_episodes(&registry, "claimed by the doomed worker", &|rows| {
        rows.iter().any(held_by_doomed)
    })
    .await;
    wait_recording().await;
    doomed.kill().unwrap();
    doomed.wait().unwrap();
    let killed_with: BTreeSet<i64> = registry
        .episodes(None, None)
        .await
        .unwrap()
        .iter()
        .filter(|r| held_by_doomed(r))
        .map(|r| r.id.0)
        .collect();
    assert_eq!(killed_with.len(), 1, "killed holding {killed_with:?}");
    let mut survivor = spawn_worker(&data, lease_secs);
    let survivor_pid = survivor.id();
    let (status, out) = wait_output(&mut retrain);
    assert!(status.success(), "retrain: {status:?}");
    let (status, _) = wait_output(&mut survivor);
    assert!(status.success(), "survivor: {status:?}");
    let result: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(result["episodes_played"], 6, "{result}");
    eprintln!(
        "killed worker: the job finished {:.1} s after it started",
        t0.elapsed().as_secs_f64()
    );
    // Every episode once; only the one the killed worker held was claimed twice, and the
    // survivor played it.
    let rows = registry.episodes(None, None).await.unwrap();
    assert_eq!(rows.len(), 6);
    let mut replayed = BTreeSet::new();
    for r in &rows {
        assert_eq!(r.state, EpisodeState::Done, "{r:?}");
        assert_eq!(
            r.lease_owner.as_deref().map(owner_pid),
            Some(survivor_pid),
            "{r:?}"
        );
        if r.attempts > 1 {
            assert_eq!(r.attempts, 2, "{r:?}");
            replayed.insert(r.id.0);
        }
    }
    assert_eq!(replayed, killed_with);
    let keys = match_keys(&registry).await;
    let episodes: BTreeSet<(u32, String, u64)> =
        keys.iter().map(|k| (k.0, k.1.clone(), k.2)).collect();
    assert_eq!(keys.len(), 6, "{keys:?}");
    assert_eq!(episodes.len(), 6, "{keys:?}");
    registry.store().close().await;
    // The recording the kill cut is kept, marked interrupted (at the next open of the store);
    // every other evaluation session is complete, the one SIGTERM stopped included (aborted).
    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let evaluation_sessions: Vec<_> = store
        .sessions(&SessionFilter {
            tags: vec!["evaluation".into()],
            limit: Some(1000),
            ..SessionFilter::default()
        })
        .await
        .unwrap();
    let cut: Vec<_> = evaluation_sessions
        .iter()
        .filter(|s| s.status != SessionStatus::Complete)
        .collect();
    assert_eq!(evaluation_sessions.len(), 8, "{evaluation_sessions:?}");
    assert_eq!(cut.len(), 1, "{cut:?}");
    assert_eq!(cut[0].status, SessionStatus::Interrupted);
    store.close().await;
}
