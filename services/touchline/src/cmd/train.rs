//! `touchline train`: learn a PART rule list from an ARFF file.

use clap::Args;
use std::path::PathBuf;

/// Arguments of `touchline train`, named as Weka's PART options.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The ARFF data set; the last attribute is the class.
    #[arg(long)]
    arff: PathBuf,
}

/// Runs `touchline train`.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    anyhow::bail!("training on {} is not available yet", args.arff.display())
}
