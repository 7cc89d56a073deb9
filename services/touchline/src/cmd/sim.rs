//! `touchline sim ...`: run the embedded simulator.

use clap::{Args, Subcommand};

/// Arguments of `touchline sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(subcommand)]
    command: SimCommand,
}

#[derive(Debug, Subcommand)]
enum SimCommand {
    /// Run one seeded simulated episode and print its summary.
    Episode {
        /// Seed of every random source of the episode.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// Runs `touchline sim`.
pub fn run(args: SimArgs) -> anyhow::Result<()> {
    match args.command {
        SimCommand::Episode { seed } => {
            anyhow::bail!("sim episode (seed {seed}) is not available yet")
        }
    }
}
