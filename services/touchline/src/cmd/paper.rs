//! `touchline paper table3`: the paper's protocol end to end on an empty or existing store,
//! printed as its Table 3 with the paper's figures beside Touchline's.

use crate::cmd::serve::{config_from, runtime};
use crate::cmd::sessions::DataDirArg;
use crate::progress::Progress;
use clap::{Args, Subcommand, ValueEnum};
use touchline_app::paper::{render, run_table3, Demonstrations, PaperOptions};

/// Arguments of `touchline paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    #[command(flatten)]
    data_dir: DataDirArg,
    #[command(subcommand)]
    command: PaperCommand,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// The table, with the paper's rows beside ours.
    Table,
    /// `{"rows": [...], ...}`.
    Json,
}

/// Where the demonstrations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DemonstrationsArg {
    /// The scripted demonstrator's sessions (recorded when the store has too few).
    Synthetic,
    /// People's sessions from `/play`.
    Human,
}

#[derive(Debug, Subcommand)]
enum PaperCommand {
    /// Demonstrations -> data sets of 16,124 and 24,594 instances -> the paper's three rule
    /// sets and Touchline's beyond rows -> six matches and 20 judged trials each -> Table 3.
    Table3 {
        /// Matches are played on seeds S..S+5, trials on S..S+19.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Where the demonstrations come from.
        #[arg(long, value_enum, default_value_t = DemonstrationsArg::Synthetic)]
        demonstrations: DemonstrationsArg,
    },
}

/// Runs `touchline paper`.
pub fn run(args: PaperArgs) -> anyhow::Result<()> {
    let PaperCommand::Table3 {
        seed,
        format,
        demonstrations,
    } = args.command;
    let config = config_from(None, args.data_dir.data_dir, None, None)?;
    let opts = PaperOptions {
        seed,
        demonstrations: match demonstrations {
            DemonstrationsArg::Synthetic => Demonstrations::Synthetic,
            DemonstrationsArg::Human => Demonstrations::Human,
        },
        rules_dir: Some(
            config
                .data_dir
                .join("paper")
                .join(format!("table3-seed-{seed}")),
        ),
        ..PaperOptions::default()
    };
    let rt = runtime()?;
    let table = rt.block_on(async {
        let (_lock, registry) = touchline_daemon::open_data_dir(&config).await?;
        let store = registry.store().clone();
        let handle = tokio::runtime::Handle::current();
        let s = store.clone();
        let table = tokio::task::spawn_blocking(move || {
            let bar = Progress::fraction("paper table3");
            let progress = |fraction: f64, what: &str| bar.set_fraction(fraction, what);
            let table = run_table3(&s, &handle, &opts, &progress);
            bar.finish();
            table
        })
        .await??;
        store.close().await;
        anyhow::Ok(table)
    })?;
    match format {
        Format::Table => print!("{}", render(&table)),
        Format::Json => println!("{}", serde_json::to_string_pretty(&table)?),
    }
    Ok(())
}
