//! `touchline train`: learn a PART rule list from an ARFF file, print it exactly as Weka 3.6's
//! PART does, cross-validate it like Weka (`-x`, `-s`) and optionally save the rule set.

use anyhow::Context;
use clap::Args;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;
use touchline_learner::{cross_validate, learn, parse_arff, CvConfig, PartFlags, PartOptions};

/// Arguments of `touchline train`, named as Weka's PART options.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The ARFF data set; the last attribute is the class.
    #[arg(long)]
    arff: PathBuf,
    /// Confidence factor for pessimistic pruning, 0 < c < 1 (Weka's -C; default 0.25).
    #[arg(short = 'C', value_name = "c")]
    confidence: Option<f32>,
    /// Minimum number of instances per branch (Weka's -M; default 2).
    #[arg(short = 'M', value_name = "m")]
    min_obj: Option<u32>,
    /// Reduced-error pruning instead of pessimistic pruning (Weka's -R).
    #[arg(short = 'R')]
    reduced_error: bool,
    /// Folds for reduced-error pruning, one of which prunes (Weka's -N; default 3; needs -R).
    #[arg(short = 'N', value_name = "n")]
    folds: Option<u32>,
    /// Seed for the reduced-error pruning shuffle (Weka's -Q; default 1).
    #[arg(short = 'Q', value_name = "seed")]
    seed: Option<i64>,
    /// Unpruned decision list (Weka's -U).
    #[arg(short = 'U')]
    unpruned: bool,
    /// Binary splits on nominal attributes (Weka's -B).
    #[arg(short = 'B')]
    binary_splits: bool,
    /// Cross-validation folds (Weka's -x).
    #[arg(short = 'x', value_name = "folds", default_value_t = 10)]
    cv_folds: u32,
    /// Cross-validation seed (Weka's -s).
    #[arg(short = 's', value_name = "seed", default_value_t = 1)]
    cv_seed: i64,
    /// Skip cross-validation.
    #[arg(long)]
    no_cv: bool,
    /// Save the rule set: JSON for `.json`, C source for `.c`, Rust source for `.rs`,
    /// otherwise Weka's text.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print `train_seconds=` and `cv_seconds=` (wall time, parsing excluded) to stderr.
    #[arg(long)]
    timings: bool,
    /// Threads for training and the cross-validation folds, 1 to 64 (default: available
    /// cores); the rules and the report do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=64))]
    threads: Option<u16>,
}

/// Runs `touchline train`.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    let flags = PartFlags {
        confidence: args.confidence,
        min_obj: args.min_obj,
        reduced_error: args.reduced_error,
        folds: args.folds,
        seed: args.seed,
        unpruned: args.unpruned,
        binary_splits: args.binary_splits,
    };
    let options = PartOptions::from_flags(&flags).context("checking PART options")?;
    let text = crate::cmd::read_capped(&args.arff, crate::cmd::MAX_ARFF_BYTES, "ARFF file")?;
    let data = parse_arff(&text).with_context(|| format!("parsing {}", args.arff.display()))?;
    anyhow::ensure!(
        !data.is_empty(),
        "ARFF file {} has no instances: nothing to learn from",
        args.arff.display()
    );

    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get().min(64)),
        usize::from,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting the training threads")?;
    let started = Instant::now();
    let rules = pool.install(|| learn(&data, &options));
    let train_seconds = started.elapsed().as_secs_f64();

    let mut stdout = std::io::stdout().lock();
    stdout.write_all(rules.to_weka_text().as_bytes())?;
    if !args.no_cv {
        let started = Instant::now();
        let config = CvConfig {
            folds: args.cv_folds,
            seed: args.cv_seed,
        };
        let report = pool
            .install(|| cross_validate(&data, &options, config))
            .context("cross-validating")?;
        let cv_seconds = started.elapsed().as_secs_f64();
        writeln!(stdout)?;
        writeln!(stdout, "cv_folds={}", config.folds)?;
        writeln!(stdout, "cv_seed={}", config.seed)?;
        writeln!(stdout, "cv_accuracy={:.4}", report.accuracy_pct())?;
        writeln!(stdout, "cv_correct={}", report.correct())?;
        writeln!(stdout, "cv_total={}", report.total)?;
        writeln!(stdout)?;
        stdout.write_all(report.confusion_matrix_text().as_bytes())?;
        writeln!(stdout)?;
        stdout.write_all(report.per_class_text().as_bytes())?;
        if args.timings {
            eprintln!("cv_seconds={cv_seconds:.4}");
        }
    }
    if args.timings {
        eprintln!("train_seconds={train_seconds:.4}");
    }
    if let Some(out) = &args.out {
        let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
        let body = match ext {
            "json" => rules.to_json() + "\n",
            "c" => rules.to_c("part_classify"),
            "rs" => rules.to_rust("classify"),
            _ => rules.to_weka_text(),
        };
        std::fs::write(out, body).with_context(|| format!("writing {}", out.display()))?;
    }
    Ok(())
}
