//! Times PART training and 10-fold CV on an ARFF file, printing the same `key=value` lines as
//! `touchline train --timings` (used by `scripts/compare-weka.sh` when the binary is unavailable).
//! Usage: `part_timing FILE [-C c] [-M m] [-R] [-N n] [-Q seed] [-U] [-B]`.

use std::time::Instant;
use touchline_learner::{cross_validate, learn, parse_arff, CvConfig, PartFlags, PartOptions};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: part_timing FILE [PART options]")?;
    let mut flags = PartFlags::default();
    let mut it = args[1..].iter();
    while let Some(o) = it.next() {
        let mut value = || it.next().ok_or(format!("{o} needs a value"));
        match o.as_str() {
            "-C" => flags.confidence = Some(value()?.parse().map_err(|e| format!("-C: {e}"))?),
            "-M" => flags.min_obj = Some(value()?.parse().map_err(|e| format!("-M: {e}"))?),
            "-N" => flags.folds = Some(value()?.parse().map_err(|e| format!("-N: {e}"))?),
            "-Q" => flags.seed = Some(value()?.parse().map_err(|e| format!("-Q: {e}"))?),
            "-R" => flags.reduced_error = true,
            "-U" => flags.unpruned = true,
            "-B" => flags.binary_splits = true,
            other => return Err(format!("unknown option {other}")),
        }
    }
    let options = PartOptions::from_flags(&flags).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("reading {path}: {e}"))?;
    let data = parse_arff(&text).map_err(|e| e.to_string())?;
    let started = Instant::now();
    let rules = learn(&data, &options);
    let train_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let report = cross_validate(&data, &options, CvConfig::default()).map_err(|e| e.to_string())?;
    let cv_s = started.elapsed().as_secs_f64();
    println!("rules={}", rules.rules.len());
    println!("train_seconds={train_s:.4}");
    println!("cv_accuracy={:.4}", report.accuracy_pct());
    println!("cv_seconds={cv_s:.4}");
    println!("rules_sha256={}", rules.content_hash());
    print!("{}", rules.to_weka_text());
    Ok(())
}
