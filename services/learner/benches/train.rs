//! Benchmark: PART training on the 24,594-instance robosoccer set and 10-fold CV, with the
//! ratio against Weka 3.6.14's times recorded in the golden summary (the comparison script
//! `scripts/compare-weka.sh` measures Weka in the same run).

use std::path::PathBuf;
use std::sync::OnceLock;
use touchline_learner::{cross_validate, learn, parse_arff, CvConfig, Dataset, PartOptions};

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn robosoccer_24594() -> &'static Dataset {
    static DATA: OnceLock<Dataset> = OnceLock::new();
    DATA.get_or_init(|| {
        let text = std::fs::read_to_string(data_dir().join("arff/robosoccer_24594.arff"))
            .unwrap_or_else(|e| panic!("reading the 24,594-instance set: {e}"));
        parse_arff(&text).unwrap_or_else(|e| panic!("{e}"))
    })
}

/// A `key=value` figure from Weka's golden summary of the default run.
fn weka_seconds(key: &str) -> Option<f64> {
    let text =
        std::fs::read_to_string(data_dir().join("golden/robosoccer_24594.default.summary.txt"))
            .ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix('=')?.parse().ok())
}

fn main() {
    divan::main();
    // Set TOUCHLINE_BENCH_SUMMARY=0 to skip the one-shot summary (e.g. when profiling).
    if std::env::var("TOUCHLINE_BENCH_SUMMARY").as_deref() == Ok("0") {
        return;
    }
    let data = robosoccer_24594();
    // One timed pass of each, printed as ratios against Weka's recorded times.
    let started = std::time::Instant::now();
    let rules = learn(data, &PartOptions::default());
    let train_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let report = cross_validate(data, &PartOptions::default(), CvConfig::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let cv_s = started.elapsed().as_secs_f64();
    println!(
        "robosoccer_24594 default: {} rules, train {train_s:.3} s, 10-fold CV {cv_s:.3} s, cv_accuracy={:.4}",
        rules.rules.len(),
        report.accuracy_pct()
    );
    if let (Some(weka_train), Some(weka_cv)) = (weka_seconds("seconds"), weka_seconds("cv_seconds"))
    {
        println!(
            "vs Weka 3.6.14 recorded (train {weka_train:.3} s, CV {weka_cv:.3} s): train {:.1}x faster, CV {:.1}x faster",
            weka_train / train_s,
            weka_cv / cv_s
        );
    }
}

/// Training PART with the default options on 24,594 instances.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn train_24594_default(bencher: divan::Bencher) {
    let data = robosoccer_24594();
    bencher.bench(|| learn(data, &PartOptions::default()));
}

/// Training with `-M 10` (25 rules).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn train_24594_m10(bencher: divan::Bencher) {
    let data = robosoccer_24594();
    let options = PartOptions {
        min_obj: 10,
        ..PartOptions::default()
    };
    bencher.bench(|| learn(data, &options));
}

/// 10-fold cross-validation with seed 1, as Weka's `-x 10 -s 1`.
#[divan::bench(sample_count = 2, sample_size = 1)]
fn cv10_24594_default(bencher: divan::Bencher) {
    let data = robosoccer_24594();
    bencher.bench(|| cross_validate(data, &PartOptions::default(), CvConfig::default()));
}
