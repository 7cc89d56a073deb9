//! The Touchline daemon: one tokio process that serves the HTTP API (axum), records live agent
//! and human sessions, keeps the rule-set registry with the matches that judged each version,
//! and runs persisted jobs (the retrain-and-evaluate) on demand and on a nightly schedule.
//!
//! The binary is a thin shell: `touchline serve` flags → [`ServeArgs`] → validated [`Config`]
//! → [`bind`] → [`run`]`(config, listeners, shutdown)`. Tests bind `127.0.0.1:0` and start
//! the real thing in-process.

pub mod api;
pub mod config;
pub mod conn;
pub mod cron;
pub mod demo;
pub mod diff;
pub mod jobs;
pub mod live;
pub mod lock;
pub mod pages;
pub mod viewing;

pub use config::{Config, ConfigEnv, ConfigError, ServeArgs};
pub use touchline_app::AppError;

use crate::jobs::{JobSignals, SHUTDOWN_GRACE};
use crate::live::LiveSessions;
use crate::lock::DataDirLock;
use std::future::Future;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;
use touchline_app::registry::{JobStatus, Registry};
use touchline_store::Store;

/// The sockets the daemon serves on.
#[derive(Debug)]
pub struct Listeners {
    /// The HTTP (and WebSocket) listener.
    pub http: tokio::net::TcpListener,
}

impl Listeners {
    /// The address the HTTP listener is bound to (the real port when bound to port 0).
    pub fn http_addr(&self) -> Result<SocketAddr, AppError> {
        self.http
            .local_addr()
            .map_err(|e| AppError::Internal(format!("listener address: {e}")))
    }
}

/// Binds the configured address.
pub async fn bind(config: &Config) -> Result<Listeners, AppError> {
    let http = tokio::net::TcpListener::bind(config.bind)
        .await
        .map_err(|e| AppError::Unavailable(format!("cannot listen on {}: {e}", config.bind)))?;
    Ok(Listeners { http })
}

/// What every request handler and background task shares.
pub struct AppState {
    /// The configuration.
    pub config: Arc<Config>,
    /// The address the HTTP listener is bound to (the origin policy compares `Host` and
    /// `Origin` with it).
    pub http_addr: SocketAddr,
    /// The `Host` values that name this daemon ([`api::own_hosts`] of `http_addr`).
    pub own_hosts: Vec<String>,
    /// The catalogue.
    pub registry: Registry,
    /// Running live sessions.
    pub live: Arc<LiveSessions>,
    /// Job wake-ups.
    pub signals: Arc<JobSignals>,
    /// Turns true when shutdown begins.
    pub shutdown: watch::Receiver<bool>,
    /// True once shutdown begins (for blocking code).
    pub stopping: Arc<AtomicBool>,
    /// When the daemon started, Unix ms.
    pub started_at_ms: i64,
    /// Streams to rerun viewers.
    pub streams: Arc<viewing::ViewStreams>,
}

/// Checks, before anything is announced, that the data directory can be served: its lock is
/// free, it and its catalogue are writable, and the catalogue is not a lost one beside
/// recorded MCAP files (the checks of `Store::open`). `serve` calls it before printing that
/// it listens; [`run`] opens the store again for good.
pub async fn preflight(config: &Config) -> Result<(), AppError> {
    let lock = DataDirLock::acquire(&config.data_dir)?;
    let store = Store::open_at(&config.store_location()).await?;
    store.close().await;
    drop(lock);
    Ok(())
}

/// Opens the store of `data_dir` under its lock and recovers what a crash left: sessions
/// still `recording` become `interrupted` (the store does it), jobs still `running` are queued
/// again (or failed after too many attempts).
pub async fn open_data_dir(config: &Config) -> Result<(DataDirLock, Registry), AppError> {
    let lock = DataDirLock::acquire(&config.data_dir)?;
    let store = Store::open_at(&config.store_location()).await?;
    let registry = Registry::new(store);
    let (resumed, failed) = registry.recover_jobs(config.jobs.max_attempts).await?;
    for id in &resumed {
        tracing::warn!(job = %id, "a job was running when the daemon stopped: it resumes");
    }
    for id in &failed {
        tracing::error!(job = %id, "a job crashed the daemon too often: marked failed");
    }
    Ok((lock, registry))
}

/// Runs the daemon until `shutdown` completes, then stops live sessions (their files are
/// finished), puts the running job back in the queue, and closes the store.
pub async fn run(
    config: Config,
    listeners: Listeners,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), AppError> {
    let config = Arc::new(config);
    let (_lock, registry) = open_data_dir(&config).await?;
    let (shutdown_tx, shutdown_rx) = watch::channel(false);
    let stopping = Arc::new(AtomicBool::new(false));
    let signals = Arc::new(JobSignals::default());
    let addr = listeners.http_addr()?;
    let state = Arc::new(AppState {
        config: Arc::clone(&config),
        http_addr: addr,
        own_hosts: api::own_hosts(addr),
        registry: registry.clone(),
        live: Arc::new(LiveSessions::default()),
        signals: Arc::clone(&signals),
        shutdown: shutdown_rx.clone(),
        stopping: Arc::clone(&stopping),
        started_at_ms: touchline_store::time::now_ms(),
        streams: Arc::new(viewing::ViewStreams::default()),
    });
    let worker = tokio::spawn(jobs::worker(
        registry.clone(),
        Arc::clone(&config),
        Arc::clone(&signals),
        shutdown_rx.clone(),
        Arc::clone(&stopping),
    ));
    let scheduler = config.nightly.clone().map(|schedule| {
        tokio::spawn(jobs::scheduler(
            registry.clone(),
            schedule,
            config.retrain.clone(),
            Arc::clone(&signals),
            shutdown_rx.clone(),
        ))
    });
    tracing::info!(%addr, data_dir = %config.data_dir.display(), auth = config.token.is_some(), "touchline daemon listening");
    let app = api::with_host_check(
        api::router(Arc::clone(&state)).merge(pages::router(Arc::clone(&state))),
        Arc::clone(&state),
    );
    let stop_flag = Arc::clone(&stopping);
    let graceful = async move {
        shutdown.await;
        tracing::info!("shutting down: stopping live sessions and jobs");
        stop_flag.store(true, Ordering::Relaxed);
        let _ = shutdown_tx.send(true);
    };
    let limits = conn::ConnectionLimits {
        max_connections: config.limits.max_connections as usize,
        header_timeout: Duration::from_secs(u64::from(config.limits.header_timeout_s)),
        idle_timeout: Duration::from_secs(u64::from(config.limits.idle_timeout_s)),
    };
    let served = axum::serve(conn::GuardedListener::new(listeners.http, limits), app)
        .with_graceful_shutdown(graceful)
        .await;
    stopping.store(true, Ordering::Relaxed);
    state.live.stop_all(SHUTDOWN_GRACE).await;
    if tokio::time::timeout(SHUTDOWN_GRACE, worker).await.is_err() {
        tracing::warn!("the running job did not reach a checkpoint in time: it is queued again");
    }
    for job in registry
        .jobs(
            Some(JobStatus::Running),
            touchline_app::registry::Page {
                limit: 100,
                offset: 0,
            },
        )
        .await
        .unwrap_or_default()
    {
        if let Err(e) = registry.requeue_after_shutdown(job.id).await {
            // The job stays `running`; the next start resumes it from its checkpoint
            // (`Registry::recover_jobs`), counting one more attempt.
            tracing::warn!(job = %job.id, error = %e, "a running job could not be requeued at shutdown");
        }
    }
    if let Some(s) = scheduler {
        s.abort();
    }
    registry.store().close().await;
    tracing::info!("touchline daemon stopped");
    served.map_err(|e| AppError::Internal(format!("serving: {e}")))
}
