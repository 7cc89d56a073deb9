//! `touchline dataset ...`: build (attributes, action) data sets from stored sessions as ARFF
//! or CSV, and import ARFF data sets as sessions.

use super::sessions::{DataDirArg, KindArg, SelectArgs};
use anyhow::Context as _;
use clap::{Args, Subcommand, ValueEnum};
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
            out,
            format,
        } => {
            let filter = select.filter()?;
            let dataset = store.build_dataset(&filter, &DatasetOptions { with_memory })?;
            let format = match format {
                FormatArg::Arff => DatasetFormat::Arff,
                FormatArg::Csv => DatasetFormat::Csv,
            };
            let text = dataset.render(format);
            let tmp = out.with_extension("dataset-tmp");
            std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, &out).with_context(|| format!("writing {}", out.display()))?;
            println!(
                "wrote {} instances ({} attributes + action) from {} sessions to {} (fingerprint {})",
                dataset.instances.len(),
                dataset.attributes.len(),
                dataset.sessions.len(),
                out.display(),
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
