//! `touchline dataset ...`: build (attributes, action) data sets from stored sessions as ARFF
//! or CSV, and import ARFF data sets as sessions.

use super::sessions::{DataDirArg, KindArg, SelectArgs};
use crate::progress::Progress;
use anyhow::Context as _;
use clap::{ArgAction, Args, Subcommand, ValueEnum};
use std::path::PathBuf;
use touchline_store::dataset::{DatasetFormat, DatasetOptions};
use touchline_store::schema::SessionKind;
use touchline_store::SessionMeta;

/// Arguments of `touchline dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    #[command(flatten)]
    data_dir: DataDirArg,
    #[command(subcommand)]
    command: DatasetCommand,
}

/// Data set file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Weka's ARFF, header as the reference robosoccer files.
    Arff,
    /// CSV with a header line.
    Csv,
}

#[derive(Debug, Subcommand)]
enum DatasetCommand {
    /// Build the instances of the selected complete and interrupted sessions.
    Build {
        #[command(flatten)]
        select: SelectArgs,
        /// Add the memory attributes present in the percepts.
        #[arg(long)]
        with_memory: bool,
        /// Pair each action with the percept this many cycles before it in the same episode
        /// (a person reacts to what they saw a moment ago); actions with no percept that far
        /// back in their episode are left out.
        #[arg(long = "lag", value_name = "CYCLES", default_value_t = 0)]
        lag_cycles: u32,
        /// With --lag, read the lagged percept as recorded, not turned by the player's own
        /// turn10/turnminus10 in between (the efference copy, on by default).
        #[arg(long)]
        no_efference_copy: bool,
        /// Leave out the cycles where the player's commands cannot act: every play mode but
        /// play_on, drop_ball and its own side's set plays (on by default;
        /// `--play-on-only=false` keeps every cycle).
        #[arg(
            long,
            action = ArgAction::Set,
            value_name = "BOOL",
            num_args = 0..=1,
            default_value_t = true,
            default_missing_value = "true"
        )]
        play_on_only: bool,
        /// Output file (written whole or not at all).
        #[arg(long)]
        out: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = FormatArg::Arff)]
        format: FormatArg,
    },
    /// Import an ARFF data set (numeric attributes, nominal action class last) as a session.
    Import {
        /// The ARFF file.
        file: PathBuf,
        /// Kind of the new session.
        #[arg(long, value_enum, default_value_t = KindArg::Human)]
        kind: KindArg,
        /// Scenario of the new session.
        #[arg(long, default_value = "imported")]
        scenario: String,
        /// Tags (repeatable).
        #[arg(long = "tag", value_name = "TAG")]
        tags: Vec<String>,
    },
}

/// Runs `touchline dataset`.
pub fn run(args: DatasetArgs) -> anyhow::Result<()> {
    let store = args.data_dir.open()?;
    match args.command {
        DatasetCommand::Build {
            select,
            with_memory,
            lag_cycles,
            no_efference_copy,
            play_on_only,
            out,
            format,
        } => {
            let filter = select.filter()?;
            let options = DatasetOptions {
                with_memory,
                lag_cycles,
                play_on_only,
                efference_copy: !no_efference_copy,
            };
            let progress = Progress::new("dataset build", 0, "sessions");
            let dataset =
                store.build_dataset_with_progress(&filter, &options, &|done, total| {
                    progress.set_total(total as u64);
                    progress.set(done as u64, "reading sessions");
                })?;
            progress.finish();
            let format = match format {
                FormatArg::Arff => DatasetFormat::Arff,
                FormatArg::Csv => DatasetFormat::Csv,
            };
            let text = dataset.render(format);
            let tmp = out.with_extension("dataset-tmp");
            std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, &out).with_context(|| format!("writing {}", out.display()))?;
            println!(
                "wrote {} instances ({} attributes + action) from {} sessions to {} (lag {} cycles, play-on only {}, efference copy {}; fingerprint {})",
                dataset.instances.len(),
                dataset.attributes.len(),
                dataset.sessions.len(),
                out.display(),
                lag_cycles,
                play_on_only,
                lag_cycles > 0 && !no_efference_copy,
                dataset.fingerprint()
            );
        }
        DatasetCommand::Import {
            file,
            kind,
            scenario,
            tags,
        } => {
            let mut meta = SessionMeta::new(SessionKind::from(kind), scenario, 0);
            meta.policy = Some("imported-arff".into());
            meta.tags = tags;
            let row = store.import_arff(&file, meta)?;
            println!(
                "imported {} as session {} ({} cycles)",
                file.display(),
                row.id,
                row.cycles
            );
        }
    }
    store.close();
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        dataset: DatasetArgs,
    }

    /// `(lag_cycles, play_on_only)` of a `dataset build` command line.
    fn build_flags(extra: &[&str]) -> (u32, bool) {
        let mut argv = vec!["dataset", "build", "--out", "x.arff"];
        argv.extend_from_slice(extra);
        match Cli::try_parse_from(argv).unwrap().dataset.command {
            DatasetCommand::Build {
                lag_cycles,
                play_on_only,
                ..
            } => (lag_cycles, play_on_only),
            DatasetCommand::Import { .. } => panic!("parsed as import"),
        }
    }

    #[test]
    fn lag_and_play_on_only_flags() {
        assert_eq!(build_flags(&[]), (0, true));
        assert_eq!(build_flags(&["--lag", "2"]), (2, true));
        assert_eq!(build_flags(&["--play-on-only"]), (0, true));
        assert_eq!(build_flags(&["--play-on-only=false"]), (0, false));
        assert_eq!(
            build_flags(&["--play-on-only", "false", "--lag=1"]),
            (1, false)
        );
        assert!(Cli::try_parse_from(["dataset", "build", "--out", "x", "--lag", "-1"]).is_err());
    }
}
