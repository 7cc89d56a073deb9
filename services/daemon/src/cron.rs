//! Five-field cron expressions (`minute hour day-of-month month day-of-week`, UTC) for the
//! nightly schedule, through `croner`: parsing with errors that name the field at fault and
//! its range, and the next firing time after an instant.
//!
//! The syntax is POSIX crontab's (`*`, `N`, `A-B`, `*/S`, `A-B/S`, comma lists; day of week
//! 0–7 with 0 and 7 both Sunday; names such as `MON`), with croner's extensions (`L`, `W`,
//! `#`) and nicknames (`@daily`, ...). As in Vixie cron, when both day fields are restricted a
//! day matches if either does.

use chrono::TimeZone as _;
use std::fmt;

/// A cron expression that did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cron expression `{expr}`: {reason}")]
pub struct CronError {
    /// The expression as given.
    pub expr: String,
    /// What is wrong and what was expected.
    pub reason: String,
}

/// A parsed cron schedule (UTC).
#[derive(Debug, Clone)]
pub struct CronSchedule {
    text: String,
    cron: croner::Cron,
}

impl PartialEq for CronSchedule {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Eq for CronSchedule {}

impl fmt::Display for CronSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

const FIELDS: [(&str, u32, u32); 5] = [
    ("minute", 0, 59),
    ("hour", 0, 23),
    ("day-of-month", 1, 31),
    ("month", 1, 12),
    ("day-of-week", 0, 7),
];

fn parser() -> croner::parser::CronParser {
    croner::parser::CronParser::builder().build()
}

/// Why field `part` (range `lo..=hi`) did not parse, in this module's words: croner says what
/// kind of thing is wrong, not which number or range.
fn field_reason(e: &croner::errors::CronError, part: &str, lo: u32, hi: u32) -> String {
    use croner::errors::CronError as E;
    let numbers = |text: &str| -> Option<Vec<u32>> {
        text.split(['-', '/']).map(|n| n.parse().ok()).collect()
    };
    // The first comma item croner could object to: one out of range or backwards.
    for item in part.split(',') {
        let range = item.split('/').next().unwrap_or(item);
        let Some(ns) = numbers(range) else { continue };
        if let Some(n) = ns.iter().find(|&&n| n < lo || n > hi) {
            return format!("{n} is outside {lo}..={hi}");
        }
        if let [a, b] = ns[..] {
            if a > b {
                return format!("range {a}-{b} runs backwards");
            }
        }
    }
    match e {
        E::ComponentError(m) if m.contains("Step") => "a step must be at least 1".to_string(),
        E::IllegalCharacters(_) => format!("`{part}` is not a number"),
        E::ComponentError(m) | E::InvalidPattern(m) => {
            let m = m.trim_end_matches('.');
            let mut chars = m.chars();
            match chars.next() {
                Some(c) => c.to_lowercase().chain(chars).collect(),
                None => m.to_string(),
            }
        }
        other => other.to_string(),
    }
}

impl CronSchedule {
    /// Parses a five-field expression (or a nickname such as `@daily`).
    pub fn parse(expr: &str) -> Result<CronSchedule, CronError> {
        let err = |reason: String| CronError {
            expr: expr.to_string(),
            reason,
        };
        let parts: Vec<&str> = expr.split_whitespace().collect();
        let nickname = parts.len() == 1 && parts[0].starts_with('@');
        if !nickname && parts.len() != 5 {
            return Err(err(format!(
                "expected 5 fields (minute hour day-of-month month day-of-week), got {}",
                parts.len()
            )));
        }
        if !nickname {
            // Each field alone, the others `*`: croner's error then names no position, ours
            // names the field.
            for (i, (name, lo, hi)) in FIELDS.iter().enumerate() {
                let mut probe = ["*"; 5];
                probe[i] = parts[i];
                if let Err(e) = parser().parse(&probe.join(" ")) {
                    return Err(err(format!(
                        "{name} field `{}`: {}",
                        parts[i],
                        field_reason(&e, parts[i], *lo, *hi)
                    )));
                }
            }
        }
        let text = parts.join(" ");
        let cron = parser().parse(&text).map_err(|e| err(e.to_string()))?;
        Ok(CronSchedule { text, cron })
    }

    /// The first firing time strictly after `after_ms` (Unix milliseconds, UTC), or `None`
    /// when the expression never fires (`0 0 31 2 *`) or the time is out of range.
    pub fn next_after_ms(&self, after_ms: i64) -> Option<i64> {
        let after = chrono::Utc.timestamp_millis_opt(after_ms).single()?;
        self.cron
            .find_next_occurrence(&after, false)
            .ok()
            .map(|t| t.timestamp_millis())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2026-12-12T08:00:00Z, a Saturday.
    const SAT_0800: i64 = 1_797_062_400_000;

    fn check_next(expr: &str, after_ms: i64, expected_ms: i64) {
        let s = CronSchedule::parse(expr).unwrap();
        assert_eq!(s.next_after_ms(after_ms), Some(expected_ms), "{expr}");
    }

    fn check_error(expr: &str, expected: &str) {
        assert_eq!(
            CronSchedule::parse(expr).unwrap_err().to_string(),
            expected,
            "{expr}"
        );
    }

    #[test]
    fn next_firing_times() {
        // 03:00 the next day.
        check_next("0 3 * * *", SAT_0800, SAT_0800 + 19 * 3_600_000);
        // Every 15 minutes: 08:15 (strictly after 08:00).
        check_next("*/15 * * * *", SAT_0800, SAT_0800 + 15 * 60_000);
        // Mondays at 02:30: Monday 2026-12-14.
        check_next("30 2 * * 1", SAT_0800, SAT_0800 + (42 * 60 + 30) * 60_000);
        // Sunday written as 7.
        check_next("0 0 * * 7", SAT_0800, SAT_0800 + 16 * 3_600_000);
        // The first of January.
        check_next("0 0 1 1 *", SAT_0800, 1_798_761_600_000);
        // Both day fields restricted: the 13th or a Monday, whichever is first (the 13th).
        check_next("0 0 13 * 1", SAT_0800, SAT_0800 + 16 * 3_600_000);
        assert_eq!(
            CronSchedule::parse("0 0 31 2 *").unwrap().next_after_ms(0),
            None
        );
    }

    #[test]
    fn bad_expressions_name_the_field() {
        check_error(
            "0 25 * * *",
            "cron expression `0 25 * * *`: hour field `25`: 25 is outside 0..=23",
        );
        check_error(
            "nightly",
            "cron expression `nightly`: expected 5 fields (minute hour day-of-month month day-of-week), got 1",
        );
        check_error(
            "*/0 * * * *",
            "cron expression `*/0 * * * *`: minute field `*/0`: a step must be at least 1",
        );
        check_error(
            "0 5-2 * * *",
            "cron expression `0 5-2 * * *`: hour field `5-2`: range 5-2 runs backwards",
        );
        check_error(
            "0 0 * * 8",
            "cron expression `0 0 * * 8`: day-of-week field `8`: 8 is outside 0..=7",
        );
        check_error(
            "0 x * * *",
            "cron expression `0 x * * *`: hour field `x`: `x` is not a number",
        );
    }
}
