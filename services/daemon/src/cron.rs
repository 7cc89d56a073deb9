//! Five-field cron expressions (`minute hour day-of-month month day-of-week`, UTC) for the
//! nightly schedule: parsing with clear errors, and the next firing time after an instant.
//!
//! The syntax is POSIX crontab's (`*`, `N`, `A-B`, `*/S`, `A-B/S`, comma lists; day of week
//! 0–7 with 0 and 7 both Sunday). As in Vixie cron, when both day fields are restricted a day
//! matches if either does. Calendar dates come from `jiff` (UTC).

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

/// One parsed field: the allowed values as a bit set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Field {
    bits: u64,
    /// True when written `*` (or `*/1`): matters for the day-of-month/day-of-week rule.
    star: bool,
}

impl Field {
    fn has(self, v: u32) -> bool {
        v < 64 && self.bits & (1u64 << v) != 0
    }
}

/// A parsed cron schedule (UTC).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CronSchedule {
    text: String,
    minute: Field,
    hour: Field,
    dom: Field,
    month: Field,
    dow: Field,
}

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

fn parse_field(text: &str, name: &str, lo: u32, hi: u32) -> Result<Field, String> {
    let bad = |what: &str| format!("{name} field `{text}`: {what}");
    let number = |s: &str| -> Result<u32, String> {
        let v: u32 = s
            .parse()
            .map_err(|_| bad(&format!("`{s}` is not a number")))?;
        if v < lo || v > hi {
            return Err(bad(&format!("{v} is outside {lo}..={hi}")));
        }
        Ok(v)
    };
    let mut bits = 0u64;
    let mut star = false;
    for part in text.split(',') {
        if part.is_empty() {
            return Err(bad("empty list element"));
        }
        let (range, step) = match part.split_once('/') {
            Some((r, s)) => {
                let step: u32 = s
                    .parse()
                    .map_err(|_| bad(&format!("step `{s}` is not a number")))?;
                if step == 0 {
                    return Err(bad("a step must be at least 1"));
                }
                (r, step)
            }
            None => (part, 1),
        };
        let (from, to) = if range == "*" {
            if step == 1 {
                star = true;
            }
            (lo, hi)
        } else if let Some((a, b)) = range.split_once('-') {
            let (a, b) = (number(a)?, number(b)?);
            if a > b {
                return Err(bad(&format!("range {a}-{b} runs backwards")));
            }
            (a, b)
        } else {
            let a = number(range)?;
            // `N/S` means N, N+S, ... up to the field's maximum, as Vixie cron reads it.
            (a, if step > 1 { hi } else { a })
        };
        let mut v = from;
        while v <= to {
            bits |= 1u64 << v;
            v += step;
        }
    }
    Ok(Field { bits, star })
}

impl CronSchedule {
    /// Parses a five-field expression.
    pub fn parse(expr: &str) -> Result<CronSchedule, CronError> {
        let err = |reason: String| CronError {
            expr: expr.to_string(),
            reason,
        };
        let parts: Vec<&str> = expr.split_whitespace().collect();
        if parts.len() != 5 {
            return Err(err(format!(
                "expected 5 fields (minute hour day-of-month month day-of-week), got {}",
                parts.len()
            )));
        }
        let mut fields = [Field {
            bits: 0,
            star: false,
        }; 5];
        for (i, (name, lo, hi)) in FIELDS.iter().enumerate() {
            fields[i] = parse_field(parts[i], name, *lo, *hi).map_err(err)?;
        }
        let mut dow = fields[4];
        // 7 is Sunday too.
        if dow.has(7) {
            dow.bits |= 1;
        }
        Ok(CronSchedule {
            text: parts.join(" "),
            minute: fields[0],
            hour: fields[1],
            dom: fields[2],
            month: fields[3],
            dow,
        })
    }

    fn day_matches(&self, month: u32, day: u32, weekday: u32) -> bool {
        if !self.month.has(month) {
            return false;
        }
        match (self.dom.star, self.dow.star) {
            (true, true) => true,
            (false, true) => self.dom.has(day),
            (true, false) => self.dow.has(weekday),
            (false, false) => self.dom.has(day) || self.dow.has(weekday),
        }
    }

    /// The first firing time strictly after `after_ms` (Unix milliseconds, UTC), or `None`
    /// when the expression never fires within eight years (`0 0 31 2 *`).
    pub fn next_after_ms(&self, after_ms: i64) -> Option<i64> {
        const MINUTE_MS: i64 = 60_000;
        const DAY_MS: i64 = 86_400_000;
        // The next whole minute after `after_ms`.
        let start_min = after_ms.div_euclid(MINUTE_MS) + 1;
        let first_day = (start_min * MINUTE_MS).div_euclid(DAY_MS);
        let first_minute = (start_min * MINUTE_MS - first_day * DAY_MS) / MINUTE_MS;
        for day in first_day..first_day + 8 * 366 {
            let (_, month, dom) = civil_from_days(day);
            // 1970-01-01 was a Thursday (4).
            let weekday = (day + 4).rem_euclid(7) as u32;
            if !self.day_matches(month, dom, weekday) {
                continue;
            }
            let from = if day == first_day { first_minute } else { 0 };
            for minute_of_day in from..1440 {
                let (h, m) = ((minute_of_day / 60) as u32, (minute_of_day % 60) as u32);
                if self.hour.has(h) && self.minute.has(m) {
                    return Some(day * DAY_MS + minute_of_day * MINUTE_MS);
                }
            }
        }
        None
    }
}

/// Year, month (1–12) and day (1–31) of a day count since 1970-01-01 (UTC); days outside
/// `jiff`'s years (-9999..=9999) are 1970-01-01's.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let date = jiff::Timestamp::from_second(days.saturating_mul(86_400))
        .map(|t| t.to_zoned(jiff::tz::TimeZone::UTC).date())
        .unwrap_or(jiff::civil::date(1970, 1, 1));
    (
        i64::from(date.year()),
        u32::try_from(date.month()).unwrap_or(1),
        u32::try_from(date.day()).unwrap_or(1),
    )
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
        assert_eq!(civil_from_days(SAT_0800 / 86_400_000), (2026, 12, 12));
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
            "0 x * * *",
            "cron expression `0 x * * *`: hour field `x`: `x` is not a number",
        );
    }
}
