//! `touchline sim ...`: run the embedded simulator (seeded episodes, command scripts).

use anyhow::Context;
use clap::{Args, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use touchline_sim::episode::{run_episode, EpisodeConfig};
use touchline_sim::script::{self, CSV_HEADER};

/// Arguments of `touchline sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(subcommand)]
    command: SimCommand,
}

#[derive(Debug, Subcommand)]
enum SimCommand {
    /// Run one seeded simulated episode (a chaser against a goalie and defenders, referee on)
    /// and print its summary.
    Episode {
        /// Seed of every random source of the episode.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Stop after this many steps if nobody scored.
        #[arg(long, default_value_t = 3000)]
        max_steps: u32,
        /// Right-side opponents: a goalie first, then defenders (0..=11).
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(0..=11))]
        opponents: u8,
    },
    /// Run a command script and print the state after every cycle as CSV
    /// (format: services/sim/README.md).
    Script {
        /// The script file.
        file: PathBuf,
    },
    /// Serve the simulator over the rcssserver protocol (UDP player port, trainer port + 1)
    /// to any client, in real time or synch mode (see services/net/README.md).
    Serve(super::sim_serve::ServeArgs),
}

/// Runs `touchline sim`.
pub fn run(args: SimArgs) -> anyhow::Result<()> {
    match args.command {
        SimCommand::Episode {
            seed,
            max_steps,
            opponents,
        } => {
            let summary = run_episode(&EpisodeConfig {
                seed,
                max_steps,
                opponents,
                ..EpisodeConfig::default()
            });
            println!("{summary}");
            Ok(())
        }
        SimCommand::Script { file } => {
            let text = std::fs::read_to_string(&file)
                .with_context(|| format!("reading script {}", file.display()))?;
            let parsed = script::parse(&text).with_context(|| format!("in {}", file.display()))?;
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            writeln!(out, "{CSV_HEADER}")?;
            let mut rows = String::with_capacity(1024);
            let mut failed: Option<std::io::Error> = None;
            parsed.run(|cycle, world| {
                if failed.is_some() {
                    return;
                }
                rows.clear();
                script::write_csv_rows(cycle, world, &mut rows);
                if let Err(e) = out.write_all(rows.as_bytes()) {
                    failed = Some(e);
                }
            });
            if let Some(e) = failed {
                return Err(e).context("writing the CSV to stdout");
            }
            out.flush().context("writing the CSV to stdout")?;
            Ok(())
        }
        SimCommand::Serve(args) => super::sim_serve::run(args),
    }
}
