//! `touchline retrain`: build the data set, train, evaluate, compare with the champion and
//! promote when better. Runs the job in this process, or queues it for the daemon that holds
//! the data directory.

use crate::cmd::serve::{config_from, runtime};
use crate::progress::Progress;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use touchline_app::registry::Registry;
use touchline_app::settings::SessionKindName;
use touchline_app::AppError;
use touchline_daemon::demo::{retrain_now_with_progress, table3};
use touchline_daemon::jobs::enqueue_retrain_config;
use touchline_daemon::lock::DataDirLock;

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// A table like the paper's Table 3.
    Table,
    /// The job's result as JSON.
    Json,
}

/// Arguments of `touchline retrain`.
#[derive(Debug, Args)]
pub struct RetrainArgs {
    /// The data directory; default $TOUCHLINE_DATA_DIR or ./touchline-data.
    #[arg(long, value_name = "DIR")]
    data_dir: Option<PathBuf>,
    /// A TOML config file whose [retrain] section gives the defaults.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Train on synthetic sessions instead of human ones.
    #[arg(long)]
    synthetic: bool,
    /// Evaluation matches (`match`, 6,000 cycles each).
    #[arg(long)]
    matches: Option<u32>,
    /// Evaluation trials (`dribble-static`).
    #[arg(long)]
    trials: Option<u32>,
    /// Only queue the job (a running daemon will run it).
    #[arg(long)]
    enqueue_only: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

/// Runs `touchline retrain`.
pub fn run(args: RetrainArgs) -> anyhow::Result<()> {
    let config = config_from(None, args.data_dir, None, args.config)?;
    let mut retrain = config.retrain.clone();
    if args.synthetic {
        retrain.session_kind = SessionKindName::Synthetic;
    }
    if let Some(m) = args.matches {
        retrain.evaluation.matches = m;
    }
    if let Some(t) = args.trials {
        retrain.evaluation.trials = t;
    }
    let rt = runtime()?;
    rt.block_on(async {
        let lock = if args.enqueue_only {
            None
        } else {
            match DataDirLock::acquire(&config.data_dir) {
                Ok(lock) => Some(lock),
                Err(AppError::Conflict(_)) => None,
                Err(e) => return Err(e.into()),
            }
        };
        match lock {
            None => {
                let store = touchline_store::Store::open_at(&config.store_location()).await?;
                let registry = Registry::new(store);
                let job = enqueue_retrain_config(&registry, &retrain).await?;
                println!(
                    "queued retrain job {} in {}: the daemon that holds this data directory runs it (GET /api/jobs/{})",
                    job.id,
                    config.data_dir.display(),
                    job.id
                );
                registry.store().close().await;
            }
            Some(lock) => {
                drop(lock);
                let (_lock, registry) = touchline_daemon::open_data_dir(&config).await?;
                let progress = Progress::fraction("retrain");
                let result = retrain_now_with_progress(
                    &registry,
                    &retrain,
                    &|fraction, what| progress.set_fraction(fraction, what),
                )
                .await;
                progress.finish();
                let result = result?;
                match args.format {
                    Format::Table => print!("{}", table3(&result)),
                    Format::Json => println!("{}", serde_json::to_string_pretty(&result)?),
                }
                registry.store().close().await;
            }
        }
        anyhow::Ok(())
    })
}
