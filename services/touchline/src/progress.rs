//! Progress of long commands on stderr: an indicatif bar with rate and ETA on a terminal, a
//! line every few seconds when stderr is not a terminal (a log, CI), nothing with `--quiet`.
//! stdout is never touched, so what a command prints there stays scriptable.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet` (accepted at every level): no progress at all.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// How often a progress line is written when stderr is not a terminal.
pub const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// The steps of a [`Progress::fraction`].
const FRACTION_STEPS: u64 = 1000;

/// Progress towards `total` units of one piece of work.
pub struct Progress {
    shown: Shown,
}

enum Shown {
    Quiet,
    Bar(ProgressBar),
    Lines(Arc<LineState>, Mutex<Option<std::thread::JoinHandle<()>>>),
}

/// Line mode: the state, and the ticker thread's wake-up (set at finish).
struct LineState {
    lines: Mutex<Lines>,
    done: Mutex<bool>,
    wake: Condvar,
}

impl LineState {
    /// The ticker: a line every interval until finished, then a last one if any was written.
    fn tick(&self) {
        let mut wrote = false;
        loop {
            let Ok(done) = self.done.lock() else { return };
            let Ok((done, _)) = self.wake.wait_timeout_while(done, LINE_INTERVAL, |d| !*d) else {
                return;
            };
            let finished = *done;
            drop(done);
            let Ok(mut l) = self.lines.lock() else { return };
            if finished {
                if wrote {
                    l.pos = l.total;
                    l.message = "done".into();
                    let _ = writeln!(std::io::stderr(), "{}", l.line());
                }
                return;
            }
            let _ = writeln!(std::io::stderr(), "{}", l.line());
            wrote = true;
        }
    }
}

struct Lines {
    what: String,
    unit: &'static str,
    total: u64,
    pos: u64,
    message: String,
    started: Instant,
}

impl Lines {
    fn line(&self) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = if elapsed > 0.0 {
            self.pos as f64 / elapsed
        } else {
            0.0
        };
        let pct = if self.total == 0 {
            100.0
        } else {
            100.0 * self.pos as f64 / self.total as f64
        };
        let eta = if rate > 0.0 && self.pos < self.total {
            format!(", ETA {:.0} s", (self.total - self.pos) as f64 / rate)
        } else {
            String::new()
        };
        let message = if self.message.is_empty() {
            String::new()
        } else {
            format!(": {}", self.message)
        };
        if self.unit.is_empty() {
            return format!("{}: {pct:.0} %{eta}{message}", self.what);
        }
        format!(
            "{}: {}/{} {} ({pct:.0} %), {rate:.1} {}/s{eta}{message}",
            self.what, self.pos, self.total, self.unit, self.unit
        )
    }
}

impl Progress {
    /// Progress of `what`, counted in `unit`s out of `total`.
    pub fn new(what: &str, total: u64, unit: &'static str) -> Progress {
        let shown = if QUIET.load(Ordering::Relaxed) {
            Shown::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            let template = if unit.is_empty() {
                "{prefix} [{bar:30}] {percent:>3}% ETA {eta} {wide_msg}".to_string()
            } else {
                format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{per_sec}} ETA {{eta}} {{wide_msg}}")
            };
            let style = ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("#>.");
            bar.set_style(style);
            bar.set_prefix(what.to_string());
            Shown::Bar(bar)
        } else {
            let state = Arc::new(LineState {
                lines: Mutex::new(Lines {
                    what: what.to_string(),
                    unit,
                    total,
                    pos: 0,
                    message: String::new(),
                    started: Instant::now(),
                }),
                done: Mutex::new(false),
                wake: Condvar::new(),
            });
            let ticker = Arc::clone(&state);
            let handle = std::thread::spawn(move || ticker.tick());
            Shown::Lines(state, Mutex::new(Some(handle)))
        };
        Progress { shown }
    }

    /// Progress of `what` as a fraction done (work whose steps are not countable units).
    pub fn fraction(what: &str) -> Progress {
        Progress::new(what, FRACTION_STEPS, "")
    }

    /// Sets the fraction done, [0, 1], of a [`Progress::fraction`].
    pub fn set_fraction(&self, fraction: f64, message: &str) {
        let steps = (fraction.clamp(0.0, 1.0) * FRACTION_STEPS as f64).round() as u64;
        self.set(steps, message);
    }

    /// Sets the total, once it is known.
    pub fn set_total(&self, total: u64) {
        match &self.shown {
            Shown::Quiet => {}
            Shown::Bar(bar) => bar.set_length(total),
            Shown::Lines(state, _) => {
                if let Ok(mut l) = state.lines.lock() {
                    l.total = total;
                }
            }
        }
    }

    /// Sets the position (units done) and what is being done now.
    pub fn set(&self, pos: u64, message: &str) {
        match &self.shown {
            Shown::Quiet => {}
            Shown::Bar(bar) => {
                bar.set_position(pos);
                bar.set_message(message.to_string());
            }
            Shown::Lines(state, _) => {
                if let Ok(mut l) = state.lines.lock() {
                    l.pos = pos.min(l.total);
                    l.message = message.to_string();
                }
            }
        }
    }

    /// Prints `line` on stdout without tearing the bar (it is drawn again below it).
    pub fn println(&self, line: &str) {
        match &self.shown {
            Shown::Bar(bar) => bar.suspend(|| println!("{line}")),
            _ => println!("{line}"),
        }
    }

    /// Ends the progress: the bar is cleared; in line mode a last line is written if any
    /// was.
    pub fn finish(&self) {
        match &self.shown {
            Shown::Quiet => {}
            Shown::Bar(bar) => bar.finish_and_clear(),
            Shown::Lines(..) => self.stop_ticker(),
        }
    }

    /// Wakes the line ticker and waits for its last line, so it comes before whatever the
    /// command prints next.
    fn stop_ticker(&self) {
        if let Shown::Lines(state, handle) = &self.shown {
            if let Ok(mut done) = state.done.lock() {
                *done = true;
            }
            state.wake.notify_all();
            if let Some(h) = handle.lock().ok().and_then(|mut h| h.take()) {
                let _ = h.join();
            }
        }
    }
}

impl Drop for Progress {
    /// A command that fails half way still clears its bar and stops its ticker.
    fn drop(&mut self) {
        match &self.shown {
            Shown::Bar(bar) if !bar.is_finished() => bar.finish_and_clear(),
            Shown::Lines(..) => self.stop_ticker(),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_a_progress_line_says_count_share_rate_and_eta() {
        let l = Lines {
            what: "run".into(),
            unit: "episodes",
            total: 100,
            pos: 25,
            message: "seed 26".into(),
            started: Instant::now() - Duration::from_secs(10),
        };
        let line = l.line();
        assert!(
            line.starts_with("run: 25/100 episodes (25 %), 2.5 episodes/s, ETA 30 s: seed 26"),
            "{line}"
        );
        let f = Lines {
            what: "retrain".into(),
            unit: "",
            total: FRACTION_STEPS,
            pos: 500,
            message: "evaluating".into(),
            started: Instant::now() - Duration::from_secs(20),
        };
        assert_eq!(f.line(), "retrain: 50 %, ETA 20 s: evaluating");
    }
}
