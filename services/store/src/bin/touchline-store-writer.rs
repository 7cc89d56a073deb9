//! Test helper: records a synthetic session into a data directory, printing `flushed N` after
//! every flush, so that a test can `kill -9` it mid-recording. Not for users: the `touchline`
//! binary's `sessions record-synthetic` is the real command.
//!
//! Usage: `touchline-store-writer DATA_DIR SEED [CYCLES|forever] [FLUSH_EVERY_CYCLES]`

use std::io::Write as _;
use std::process::ExitCode;
use touchline_store::synthetic::{record_synthetic, SyntheticRun};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(dir), Some(seed)) = (args.first(), args.get(1).and_then(|s| s.parse().ok())) else {
        eprintln!(
            "usage: touchline-store-writer DATA_DIR SEED [CYCLES|forever] [FLUSH_EVERY_CYCLES]"
        );
        return ExitCode::FAILURE;
    };
    let cycles = match args.get(2).map(String::as_str) {
        None | Some("forever") => None,
        Some(n) => match n.parse() {
            Ok(n) => Some(n),
            Err(_) => {
                eprintln!("bad cycle count `{n}`");
                return ExitCode::FAILURE;
            }
        },
    };
    let mut run = SyntheticRun::new(seed, cycles);
    run.flush_every_cycles = Some(args.get(3).and_then(|s| s.parse().ok()).unwrap_or(100));
    run.tags = vec!["writer-helper".into()];
    // The catalogue of the test that started it (PostgreSQL when the tests run on it).
    let location = touchline_store::testing::location(std::path::Path::new(dir));
    let store = match touchline_store::blocking::Store::open_at(&location) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut stdout = std::io::stdout();
    let result = record_synthetic(&store, &run, |n| {
        let _ = writeln!(stdout, "flushed {n}");
        let _ = stdout.flush();
    });
    match result {
        Ok(row) => {
            println!("complete {} {}", row.id, row.cycles);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
