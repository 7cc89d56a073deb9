//! Checks every case of `tests/data/golden/manifest.txt` in a release build: the printed rule
//! list against Weka's byte for byte and, with `--cv`, the 10-fold CV accuracy (seed 1, folds
//! on `--threads` threads) against Weka's, including the 16,124/24,594-instance sets that the
//! debug-build test skips. Prints one line per case with the training thread's CPU seconds and
//! exits non-zero on any difference.
//! Usage: `golden_check [--cv] [--threads N] [--only SUBSTRING]`.

use std::path::PathBuf;
use touchline_learner::{learn, parse_arff, CvConfig, CvPlan, FoldResult, PartFlags, PartOptions};

/// CPU time (user + system) of the calling thread in seconds, from `/proc/thread-self/stat`.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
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
        let before = thread_cpu_seconds();
        let got = learn(&data, &options).to_weka_text();
        let cpu = thread_cpu_seconds().zip(before).map_or(0.0, |(a, b)| a - b);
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
                let plan = CvPlan::new(&data, CvConfig::default()).map_err(|e| e.to_string())?;
                let folds = plan.num_folds();
                let t = threads.clamp(1, folds);
                let mut results: Vec<Option<FoldResult>> = vec![None; folds];
                std::thread::scope(|s| {
                    let hs: Vec<_> = (0..t)
                        .map(|k| {
                            let (plan, data, options) = (&plan, &data, &options);
                            s.spawn(move || {
                                (k..folds)
                                    .step_by(t)
                                    .map(|f| (f, plan.run_fold(data, options, f)))
                                    .collect::<Vec<_>>()
                            })
                        })
                        .collect();
                    for h in hs {
                        if let Ok(done) = h.join() {
                            for (f, r) in done {
                                results[f] = Some(r);
                            }
                        }
                    }
                });
                let results: Vec<FoldResult> = results
                    .into_iter()
                    .collect::<Option<_>>()
                    .ok_or("a fold thread panicked")?;
                let acc = format!("{:.4}", plan.report(&data, &results).accuracy_pct());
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
