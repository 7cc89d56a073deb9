//! Times PART training and 10-fold CV on an ARFF file, printing the same `key=value` lines as
//! `touchline train --timings` (used by `scripts/compare-weka.sh` when the binary is unavailable).
//! Usage: `part_timing FILE [-C c] [-M m] [-R] [-N n] [-Q seed] [-U] [-B] [--threads N]`.
//! Training and the CV folds run on a pool of `--threads` threads (default: the available
//! cores; `--threads 1` is one core); the rules and the CV result do not depend on the thread
//! count. `--no-cv` skips the CV. `train_cpu_seconds` is the process's CPU time over the build,
//! every thread included (Linux `/proc/self/stat`), which machine load inflates far less than
//! wall time.

use std::time::Instant;
use touchline_learner::{cross_validate, learn, parse_arff, CvConfig, PartFlags, PartOptions};

/// CPU time (user + system) of the process in seconds, every thread included, from
/// `/proc/self/stat` (clock ticks of 10 ms); None where that file does not exist.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the `(comm)`: state is field 3, utime 14 and stime 15 (1-based).
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: part_timing FILE [PART options]")?;
    let mut flags = PartFlags::default();
    let mut threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut no_cv = false;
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
            "--no-cv" => no_cv = true,
            "--threads" => {
                threads = value()?.parse().map_err(|e| format!("--threads: {e}"))?;
            }
            other => return Err(format!("unknown option {other}")),
        }
    }
    let options = PartOptions::from_flags(&flags).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("reading {path}: {e}"))?;
    let data = parse_arff(&text).map_err(|e| e.to_string())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let cpu_before = process_cpu_seconds();
    let started = Instant::now();
    let rules = pool.install(|| learn(&data, &options));
    let train_s = started.elapsed().as_secs_f64();
    let train_cpu_s = process_cpu_seconds().zip(cpu_before).map(|(b, a)| b - a);
    println!("rules={}", rules.rules.len());
    println!("train_seconds={train_s:.4}");
    if let Some(cpu) = train_cpu_s {
        println!("train_cpu_seconds={cpu:.4}");
    }
    if !no_cv {
        let started = Instant::now();
        let report = pool
            .install(|| cross_validate(&data, &options, CvConfig::default()))
            .map_err(|e| e.to_string())?;
        let cv_s = started.elapsed().as_secs_f64();
        println!("cv_accuracy={:.4}", report.accuracy_pct());
        println!("cv_seconds={cv_s:.4}");
        println!("cv_threads={threads}");
    }
    println!("rules_sha256={}", rules.content_hash());
    // A closed pipe (e.g. `| head`) ends the output quietly.
    use std::io::Write as _;
    let _ = std::io::stdout().write_all(rules.to_weka_text().as_bytes());
    Ok(())
}
