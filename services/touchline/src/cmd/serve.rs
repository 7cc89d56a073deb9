//! `touchline serve`: run the daemon (HTTP API, live sessions, jobs, nightly retrain) until
//! SIGTERM or Ctrl-C.

use anyhow::Context;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use touchline_daemon::{Config, ConfigEnv, ServeArgs as DaemonArgs};

/// Arguments of `touchline serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on; anything but loopback needs --token-file.
    #[arg(long, value_name = "ADDR:PORT")]
    bind: Option<String>,
    /// The data directory (catalogue and MCAP files); default $TOUCHLINE_DATA_DIR or
    /// ./touchline-data.
    #[arg(long, value_name = "DIR")]
    data_dir: Option<PathBuf>,
    /// A file holding the API token that write endpoints require.
    #[arg(long, value_name = "FILE")]
    token_file: Option<PathBuf>,
    /// A TOML config file (schedule, retrain, human sessions, limits; see docs/api.md).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

/// The validated config of `serve`-like commands.
pub fn config_from(
    bind: Option<String>,
    data_dir: Option<PathBuf>,
    token_file: Option<PathBuf>,
    config: Option<PathBuf>,
) -> anyhow::Result<Config> {
    let args = DaemonArgs {
        bind,
        data_dir: crate::cmd::data_dir_flag(data_dir),
        token_file,
        config_file: config,
        catalogue: crate::cmd::catalogue_flag(),
        mcap_dir: crate::cmd::mcap_dir_flag(),
    };
    Ok(Config::from_args_and_env(
        &args,
        &ConfigEnv::from_process(),
    )?)
}

/// A multi-threaded runtime with one worker per core (tokio's default), not a fixed count
/// that fits one machine.
pub fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")
}

/// Completes at SIGTERM or Ctrl-C.
pub(crate) async fn shutdown_signal() {
    let ctrl_c = async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::error!(error = %e, "cannot listen for Ctrl-C");
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

/// The second line `serve` prints: when the nightly retrain fires next, or that it is off.
fn nightly_line(schedule: Option<&touchline_daemon::cron::CronSchedule>) -> String {
    match schedule {
        None => "nightly retrain off ([schedule] nightly = \"off\")".to_string(),
        Some(s) => match s.next_after_ms(touchline_store::time::now_ms()) {
            Some(next) => format!(
                "nightly retrain `{s}` (UTC), next at {}",
                touchline_store::time::format_ms(next)
            ),
            None => format!("nightly retrain `{s}` (UTC) never fires"),
        },
    }
}

/// Runs `touchline serve`.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let mut config = config_from(args.bind, args.data_dir, args.token_file, args.config)?;
    config.viewer = Some(std::sync::Arc::new(crate::cmd::view::RerunBridge));
    let rt = runtime()?;
    let result = rt.block_on(async {
        // Refuse a data directory that cannot be served before saying anything listens.
        touchline_daemon::preflight(&config).await?;
        let listeners = touchline_daemon::bind(&config).await?;
        let addr = listeners.http_addr()?;
        // The first stdout line names the real address (useful with port 0), the second the
        // nightly schedule. A reader that stops after the first line (`| head -1`, a test)
        // must not take the daemon down: write errors on stdout are ignored.
        let mut out = std::io::stdout().lock();
        let _ = writeln!(
            out,
            "touchline: listening on http://{addr} (data: {})",
            config.data_dir.display()
        );
        let _ = writeln!(out, "touchline: {}", nightly_line(config.nightly.as_ref()));
        let _ = out.flush();
        drop(out);
        touchline_daemon::run(config, listeners, shutdown_signal()).await?;
        anyhow::Ok(())
    });
    // Everything recorded is finished and the catalogue closed by now; a blocking thread still
    // streaming to a viewer that stopped answering must not keep the process alive (dropping
    // the runtime would wait for it forever).
    rt.shutdown_timeout(VIEWER_SHUTDOWN_BOUND);
    result
}

/// How long the exiting daemon waits for viewer streams still running.
const VIEWER_SHUTDOWN_BOUND: std::time::Duration = std::time::Duration::from_secs(5);
