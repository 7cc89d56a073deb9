//! Evaluation workers: threads that claim queued evaluation episodes from the catalogue
//! (`registry::episodes`), play and record them as their job's parameters say, and store each
//! match together with marking its episode done. The job's own process runs a pool of them
//! on its evaluation; `touchline worker` runs one on every job's, on any machine that shares
//! the catalogue and the MCAP folder.
//!
//! Leases: a claim holds an episode until `lease_ms` from the claim; the pool's calling thread
//! renews every held lease each third of that, so a live worker keeps its episode however long
//! it plays, and a killed one loses it once the lease runs out; then any worker claims it
//! again and plays it from its seed (episodes are deterministic per seed, so the result is the
//! same). A worker that stops cleanly gives its claims back at once.

use crate::error::AppError;
use crate::evaluate::{play_one, EpisodeDone, EpisodeTask, PlayConfig};
use crate::registry::{EpisodeId, EpisodeRow, EvaluationId, JobId, NewMatch, Registry};
use crate::retrain::{evaluation_play_config, load_rules};
use crate::rules::PlayableRules;
use crate::settings::RetrainConfig;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tokio::runtime::Handle;
use touchline_agent::scenario::ScenarioKind;
use touchline_store::RuleSetVersion;

/// The lease a claim takes unless told otherwise: long enough that a busy machine renews it in
/// time (every 10 s), short enough that a killed worker's episode is played again soon.
pub const DEFAULT_LEASE_MS: i64 = 30_000;

/// How often idle worker threads look for an episode, and the pool checks on its work.
pub const DEFAULT_POLL_MS: u64 = 200;

/// How a pool of worker threads runs.
#[derive(Debug, Clone)]
pub struct PoolOptions {
    /// Threads that claim and play (0: none, the calling thread only renews and ticks).
    pub threads: usize,
    /// The lease of a claim, ms.
    pub lease_ms: i64,
    /// How often idle threads claim again and the pool ticks, ms.
    pub poll_ms: u64,
    /// Claim only this evaluation's episodes (the job's own pool), or any.
    pub evaluation: Option<EvaluationId>,
}

/// What the pool is doing, for its tick.
#[derive(Debug, Default)]
pub struct PoolState {
    /// Threads playing an episode now.
    pub busy: AtomicUsize,
    /// Episodes played and stored.
    pub played: AtomicU64,
    /// Episodes given back unplayed (stopping).
    pub released: AtomicU64,
    /// Episodes whose play failed.
    pub failed: AtomicU64,
}

/// What a pool did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PoolReport {
    /// Episodes played and stored.
    pub played: u64,
    /// Episodes given back unplayed.
    pub released: u64,
    /// Episodes whose play failed.
    pub failed: u64,
}

/// This machine's name, for lease owners (the kernel's, else `$HOSTNAME`, else `localhost`).
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|s| !s.is_empty()))
        .unwrap_or_else(|| "localhost".to_string())
}

/// The lease owner of thread `thread` of this process: `host:pid:thread`.
pub fn owner_of_thread(host: &str, thread: usize) -> String {
    format!("{host}:{}:{thread}", std::process::id())
}

/// Whether `owner` (`host:pid:thread`) is a process of this machine that no longer runs.
/// Only provable on this host and where `/proc` lists processes; anything else counts as
/// alive, and its lease decides.
pub fn owner_is_dead(owner: &str) -> bool {
    let mut parts = owner.rsplitn(3, ':');
    let (Some(_thread), Some(pid), Some(host)) = (parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    let Ok(pid) = pid.parse::<u32>() else {
        return false;
    };
    if host != host_name() || pid == std::process::id() {
        return false;
    }
    let proc_dir = std::path::Path::new("/proc");
    proc_dir.join("self").exists() && !proc_dir.join(pid.to_string()).exists()
}

/// What a worker needs to play an episode, loaded once per job and per rule set.
#[derive(Default)]
struct Caches {
    play: Mutex<HashMap<JobId, PlayConfig>>,
    rules: Mutex<HashMap<RuleSetVersion, PlayableRules>>,
}

impl Caches {
    /// How `job` plays its episodes: from its stored params, so every worker plays them alike.
    fn play_config(
        &self,
        registry: &Registry,
        handle: &Handle,
        job: JobId,
    ) -> Result<PlayConfig, AppError> {
        if let Some(c) = self.play.lock().ok().and_then(|m| m.get(&job).cloned()) {
            return Ok(c);
        }
        let row = handle.block_on(registry.job(job))?;
        let config: RetrainConfig = serde_json::from_value(row.params).map_err(|e| {
            AppError::Unprocessable(format!("job {job}: stored params do not parse: {e}"))
        })?;
        let play = evaluation_play_config(&config.evaluation);
        if let Ok(mut m) = self.play.lock() {
            m.insert(job, play.clone());
        }
        Ok(play)
    }

    fn rules(
        &self,
        registry: &Registry,
        handle: &Handle,
        v: RuleSetVersion,
    ) -> Result<PlayableRules, AppError> {
        if let Some(r) = self.rules.lock().ok().and_then(|m| m.get(&v).cloned()) {
            return Ok(r);
        }
        let rules = load_rules(registry, handle, v)?;
        if let Ok(mut m) = self.rules.lock() {
            m.insert(v, rules.clone());
        }
        Ok(rules)
    }
}

/// The match a played episode adds to its evaluation.
pub fn new_match(evaluation: EvaluationId, version: RuleSetVersion, d: &EpisodeDone) -> NewMatch {
    NewMatch {
        evaluation_id: evaluation,
        rule_set_version: version,
        session_id: d.session_id,
        scenario: d.task.scenario.name().to_string(),
        seed: d.task.seed,
        goals_for: d.outcome.goals_for,
        goals_against: d.outcome.goals_against,
        flaws: d.flaws,
        cycles: u32::try_from(d.cycles).unwrap_or(u32::MAX),
        outcome: d.outcome.result.name().to_string(),
    }
}

/// Plays a claimed episode: `Some(match)` when it ran to its end, `None` when `stop` cut it.
fn play_claimed(
    registry: &Registry,
    handle: &Handle,
    caches: &Caches,
    row: &EpisodeRow,
    stop: &AtomicBool,
) -> Result<Option<NewMatch>, AppError> {
    let scenario: ScenarioKind = row.scenario.parse().map_err(|_| {
        AppError::Unprocessable(format!(
            "episode {}: unknown scenario `{}`",
            row.id, row.scenario
        ))
    })?;
    let play = caches.play_config(registry, handle, row.job_id)?;
    let rules = caches.rules(registry, handle, row.rule_set_version)?;
    let players = [(row.rule_set_version, rules)];
    let task = EpisodeTask {
        player: 0,
        scenario,
        seed: row.seed,
    };
    let done = play_one(registry.store(), handle, &players, task, &play, stop)?;
    Ok(done.map(|d| new_match(row.evaluation_id, row.rule_set_version, &d)))
}

/// Sleeps `ms` in short steps, returning early once `until` says so.
fn nap(ms: u64, until: &dyn Fn() -> bool) {
    let end = Instant::now() + Duration::from_millis(ms);
    while !until() {
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return;
        }
        std::thread::sleep(left.min(Duration::from_millis(50)));
    }
}

/// One worker thread: claims, plays, stores, until `finish` or `stop`.
#[allow(clippy::too_many_arguments)]
fn work(
    registry: &Registry,
    handle: &Handle,
    options: &PoolOptions,
    owner: &str,
    caches: &Caches,
    held: &Mutex<HashMap<EpisodeId, String>>,
    state: &PoolState,
    stop: &AtomicBool,
    finish: &AtomicBool,
) {
    let quit = || stop.load(Ordering::Relaxed) || finish.load(Ordering::Relaxed);
    while !quit() {
        let row = match handle.block_on(registry.claim_episode(
            owner,
            options.lease_ms,
            options.evaluation,
        )) {
            Ok(Some(row)) => row,
            Ok(None) => {
                nap(options.poll_ms, &quit);
                continue;
            }
            Err(e) => {
                tracing::warn!(%owner, error = %e, "claiming an evaluation episode failed");
                nap(options.poll_ms, &quit);
                continue;
            }
        };
        state.busy.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut h) = held.lock() {
            h.insert(row.id, owner.to_string());
        }
        tracing::info!(%owner, episode = %row.id, job = %row.job_id, evaluation = %row.evaluation_id,
            version = %row.rule_set_version, scenario = %row.scenario, seed = row.seed,
            attempt = row.attempts, "playing an evaluation episode");
        let t0 = Instant::now();
        let outcome = play_claimed(registry, handle, caches, &row, stop);
        let stored = match outcome {
            Ok(Some(m)) => handle
                .block_on(registry.finish_episode(row.id, &m))
                .map(|()| {
                    state.played.fetch_add(1, Ordering::Relaxed);
                    tracing::info!(%owner, episode = %row.id, secs = t0.elapsed().as_secs_f64(),
                        goals_for = m.goals_for, goals_against = m.goals_against, flaws = m.flaws,
                        "evaluation episode stored");
                }),
            Ok(None) | Err(AppError::Stopped(_)) => handle
                .block_on(registry.release_episode(row.id, owner))
                .map(|()| {
                    state.released.fetch_add(1, Ordering::Relaxed);
                }),
            Err(e) => {
                tracing::error!(%owner, episode = %row.id, error = %e, "an evaluation episode failed");
                state.failed.fetch_add(1, Ordering::Relaxed);
                handle.block_on(registry.fail_episode(row.id, &e.to_string()))
            }
        };
        if let Err(e) = stored {
            // The claim stays as it is: its lease runs out and another worker plays it again.
            tracing::warn!(%owner, episode = %row.id, error = %e, "recording an episode's end failed");
        }
        if let Ok(mut h) = held.lock() {
            h.remove(&row.id);
        }
        state.busy.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Runs `options.threads` worker threads until `tick` (called on this thread every
/// `options.poll_ms`) returns true, then lets them finish the episode in hand and returns.
/// `stop` set stops them at once instead (a cut episode is given back, queued). Meanwhile this
/// thread renews the leases the threads hold.
pub fn run_pool(
    registry: &Registry,
    handle: &Handle,
    options: &PoolOptions,
    stop: &AtomicBool,
    tick: &mut dyn FnMut(&PoolState) -> Result<bool, AppError>,
) -> Result<PoolReport, AppError> {
    let host = host_name();
    let caches = Caches::default();
    let held: Mutex<HashMap<EpisodeId, String>> = Mutex::new(HashMap::new());
    let state = PoolState::default();
    let finish = AtomicBool::new(false);
    let alive = AtomicUsize::new(options.threads);
    let renew_every =
        Duration::from_millis(u64::try_from(options.lease_ms / 3).unwrap_or(1).max(1));
    let result = std::thread::scope(|scope| {
        for t in 0..options.threads {
            let owner = owner_of_thread(&host, t);
            let (caches, held, state, finish, alive) = (&caches, &held, &state, &finish, &alive);
            scope.spawn(move || {
                work(
                    registry, handle, options, &owner, caches, held, state, stop, finish,
                );
                alive.fetch_sub(1, Ordering::Relaxed);
            });
        }
        let mut last_renew = Instant::now();
        let mut outcome = Ok(());
        loop {
            let done = finish.load(Ordering::Relaxed) || stop.load(Ordering::Relaxed);
            if done && alive.load(Ordering::Relaxed) == 0 {
                break;
            }
            nap(options.poll_ms, &|| {
                stop.load(Ordering::Relaxed) || (done && alive.load(Ordering::Relaxed) == 0)
            });
            if last_renew.elapsed() >= renew_every {
                last_renew = Instant::now();
                let leases: Vec<(EpisodeId, String)> = held
                    .lock()
                    .map(|h| h.iter().map(|(k, v)| (*k, v.clone())).collect())
                    .unwrap_or_default();
                for (id, owner) in leases {
                    match handle.block_on(registry.renew_episode_lease(
                        id,
                        &owner,
                        options.lease_ms,
                    )) {
                        Ok(true) => {}
                        Ok(false) => tracing::warn!(%owner, episode = %id,
                            "lost the lease of an episode in play (it ran out, or the job was cancelled): its match still counts once"),
                        Err(e) => {
                            tracing::warn!(%owner, episode = %id, error = %e, "renewing a lease failed")
                        }
                    }
                }
            }
            if !finish.load(Ordering::Relaxed) {
                match tick(&state) {
                    Ok(true) => finish.store(true, Ordering::Relaxed),
                    Ok(false) => {}
                    Err(e) => {
                        outcome = Err(e);
                        finish.store(true, Ordering::Relaxed);
                    }
                }
            }
        }
        outcome
    });
    result?;
    Ok(PoolReport {
        played: state.played.load(Ordering::Relaxed),
        released: state.released.load(Ordering::Relaxed),
        failed: state.failed.load(Ordering::Relaxed),
    })
}

/// When a `touchline worker` stops by itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdleExit {
    /// Never: it runs until stopped.
    Never,
    /// Once nothing has been queued or claimed anywhere (and it played nothing) for this long.
    After(Duration),
}

/// A `touchline worker`: a pool on every job's episodes until `stop`, or idle as `idle` says.
pub fn run_worker(
    registry: &Registry,
    handle: &Handle,
    threads: usize,
    lease_ms: i64,
    idle: IdleExit,
    stop: &AtomicBool,
) -> Result<PoolReport, AppError> {
    let options = PoolOptions {
        threads,
        lease_ms,
        poll_ms: DEFAULT_POLL_MS,
        evaluation: None,
    };
    let mut idle_since: Option<Instant> = None;
    let mut tick = |state: &PoolState| -> Result<bool, AppError> {
        let IdleExit::After(limit) = idle else {
            return Ok(false);
        };
        // Pending work anywhere (claims other workers hold included: their leases may run
        // out and need playing again) keeps the worker up.
        let pending = match handle.block_on(registry.pending_episodes()) {
            Ok(n) => n,
            Err(e) => {
                tracing::warn!(error = %e, "counting pending episodes failed");
                1
            }
        };
        if pending > 0 || state.busy.load(Ordering::Relaxed) > 0 {
            idle_since = None;
            return Ok(false);
        }
        let since = *idle_since.get_or_insert_with(Instant::now);
        Ok(since.elapsed() >= limit)
    };
    run_pool(registry, handle, &options, stop, &mut tick)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owners_name_host_pid_and_thread_and_only_gone_local_processes_are_dead() {
        let host = host_name();
        let me = owner_of_thread(&host, 3);
        assert_eq!(me, format!("{host}:{}:3", std::process::id()));
        assert!(!owner_is_dead(&me));
        // Another machine's worker: only its lease can tell.
        assert!(!owner_is_dead("elsewhere.example:1:0"));
        assert!(!owner_is_dead("garbage"));
        if std::path::Path::new("/proc/self").exists() {
            // Beyond the kernel's largest pid (4194304): no such process.
            assert!(owner_is_dead(&format!("{host}:999999999:0")));
        }
    }
}
