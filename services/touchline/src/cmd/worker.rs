//! `touchline worker`: an evaluation worker. Claims queued evaluation episodes of any job from
//! the catalogue, plays and records them with the job's own settings, and stores their
//! matches; as many run as there are machines (and cores) sharing the catalogue and the MCAP
//! folder, the job's own process being one more. SIGINT or SIGTERM stops it cleanly, giving
//! back the episodes in play; SIGKILL costs only those, played again once their leases run out.

use crate::cmd::serve::{config_from, runtime, shutdown_signal};
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use touchline_app::registry::Registry;
use touchline_app::worker::{host_name, run_worker, IdleExit, DEFAULT_LEASE_MS};

/// Arguments of `touchline worker`.
#[derive(Debug, Args)]
pub struct WorkerArgs {
    /// The data directory whose catalogue holds the queue and whose MCAP folder takes the
    /// recordings; default $TOUCHLINE_DATA_DIR or ./touchline-data.
    #[arg(long, value_name = "DIR")]
    data_dir: Option<PathBuf>,
    /// Episodes played at once (one per thread); default: one per core.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=64))]
    threads: Option<u16>,
    /// How long a claim holds an episode without renewal; the worker renews its claims every
    /// third of it, and a killed worker's episodes are played again once it is past.
    #[arg(long, value_name = "S", default_value_t = (DEFAULT_LEASE_MS / 1000) as u64,
          value_parser = clap::value_parser!(u64).range(1..=86_400))]
    lease_secs: u64,
    /// Exit once no episode has been queued or claimed anywhere for S seconds (default: run
    /// until SIGINT or SIGTERM).
    #[arg(long, value_name = "S")]
    idle_exit_secs: Option<u64>,
}

/// Runs `touchline worker`.
pub fn run(args: WorkerArgs) -> anyhow::Result<()> {
    let config = config_from(None, args.data_dir, None, None)?;
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let lease_ms = i64::try_from(args.lease_secs.saturating_mul(1000)).unwrap_or(i64::MAX);
    let idle = args
        .idle_exit_secs
        .map_or(IdleExit::Never, |s| IdleExit::After(Duration::from_secs(s)));
    let rt = runtime()?;
    let store = rt
        .block_on(touchline_store::Store::open_at(&config.store_location()))
        .with_context(|| format!("opening the catalogue of {}", config.data_dir.display()))?;
    let registry = Registry::new(store);
    let stop = Arc::new(AtomicBool::new(false));
    let on_signal = Arc::clone(&stop);
    rt.spawn(async move {
        shutdown_signal().await;
        eprintln!("worker: stopping: giving back the episodes in play");
        on_signal.store(true, Ordering::Relaxed);
    });
    let name = format!("{}:{}", host_name(), std::process::id());
    eprintln!(
        "worker {name}: {threads} thread(s), lease {} s, catalogue {}",
        args.lease_secs,
        registry.store().catalogue()
    );
    let handle = rt.handle().clone();
    let report = run_worker(&registry, &handle, threads, lease_ms, idle, &stop);
    rt.block_on(registry.store().close());
    let report = report.context("evaluation worker")?;
    eprintln!(
        "worker {name}: stopped: {} episode(s) played, {} given back, {} failed",
        report.played, report.released, report.failed
    );
    Ok(())
}
