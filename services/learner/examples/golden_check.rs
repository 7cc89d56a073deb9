//! Checks every case of `tests/data/golden/manifest.txt` in a release build: the printed rule
//! list against Weka's byte for byte and, with `--cv`, the 10-fold CV accuracy (seed 1, folds
//! on `--threads` threads) against Weka's, including the 16,124/24,594-instance sets that the
//! debug-build test skips. Prints one line per case with the process's CPU seconds over the
//! build (every thread of the `--threads` pool) and exits non-zero on any difference.
//! Usage: `golden_check [--cv] [--threads N] [--only SUBSTRING]`.

use std::path::PathBuf;
use touchline_learner::{cross_validate, learn, parse_arff, CvConfig, PartFlags, PartOptions};

/// CPU time (user + system) of the process in seconds, from `/proc/self/stat`.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn flags_of(options: &[&str]) -> Result<PartFlags, String> {
    let mut f = PartFlags::default();
    let mut it = options.iter();
    while let Some(o) = it.next() {
        let mut value = || it.next().ok_or(format!("{o} needs a value"));
        match *o {
            "-C" => f.confidence = Some(value()?.parse().map_err(|e| format!("-C: {e}"))?),
            "-M" => f.min_obj = Some(value()?.parse().map_err(|e| format!("-M: {e}"))?),
            "-N" => f.folds = Some(value()?.parse().map_err(|e| format!("-N: {e}"))?),
            "-Q" => f.seed = Some(value()?.parse().map_err(|e| format!("-Q: {e}"))?),
            "-R" => f.reduced_error = true,
            "-U" => f.unpruned = true,
            "-B" => f.binary_splits = true,
            other => return Err(format!("unknown option {other} in the manifest")),
        }
    }
    Ok(f)
}

fn summary_field(text: &str, key: &str) -> Option<String> {
    text.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix('='))
        .map(str::to_string)
}

fn main() -> Result<(), String> {
    let mut cv = false;
    let mut threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut only: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--cv" => cv = true,
            "--threads" => {
                threads = args
                    .next()
                    .ok_or("--threads needs a value")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?;
            }
            "--only" => only = Some(args.next().ok_or("--only needs a value")?),
            other => return Err(format!("unknown option {other}")),
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let read =
        |p: PathBuf| std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()));
    let manifest = read(dir.join("golden/manifest.txt"))?;
    let mut failures = 0;
    let mut total_cpu = 0.0;
    for line in manifest.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let parts: Vec<&str> = line.split_whitespace().collect();
        let (name, arff) = (parts[0], parts[1]);
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let options =
            PartOptions::from_flags(&flags_of(&parts[2..])?).map_err(|e| e.to_string())?;
        let data = parse_arff(&read(dir.join("arff").join(arff))?).map_err(|e| e.to_string())?;
        let expected = read(dir.join("golden").join(format!("{name}.rules.txt")))?;
        let before = process_cpu_seconds();
        let got = pool.install(|| learn(&data, &options)).to_weka_text();
        let cpu = process_cpu_seconds()
            .zip(before)
            .map_or(0.0, |(a, b)| a - b);
        total_cpu += cpu;
        let mut status = if got == expected {
            "rules=same"
        } else {
            "rules=DIFFER"
        }
        .to_string();
        if got != expected {
            failures += 1;
        }
        if cv {
            let summary = read(dir.join("golden").join(format!("{name}.summary.txt")))?;
            if let Some(weka) = summary_field(&summary, "cv_accuracy") {
                let report = pool
                    .install(|| cross_validate(&data, &options, CvConfig::default()))
                    .map_err(|e| e.to_string())?;
                let acc = format!("{:.4}", report.accuracy_pct());
                if acc == weka {
                    status.push_str(&format!(" cv={acc}=weka"));
                } else {
                    failures += 1;
                    status.push_str(&format!(" cv={acc} WEKA={weka}"));
                }
            }
        }
        println!("{name:<28} train_cpu_s={cpu:.3} {status}");
    }
    println!("total_train_cpu_s={total_cpu:.3} failures={failures}");
    if failures > 0 {
        return Err(format!("{failures} differences from Weka"));
    }
    Ok(())
}
