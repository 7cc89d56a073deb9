//! Unix-millisecond timestamps and their ISO 8601 (UTC) text, without a calendar dependency.
//!
//! The day arithmetic is Howard Hinnant's `days_from_civil` / `civil_from_days` algorithms
//! (public domain, proleptic Gregorian calendar).

use crate::StoreError;

/// Milliseconds since the Unix epoch, now.
pub fn now_ms() -> i64 {
    match std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH) {
        Ok(d) => i64::try_from(d.as_millis()).unwrap_or(i64::MAX),
        Err(_) => 0,
    }
}

fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// Formats Unix milliseconds as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn format_ms(ms: i64) -> String {
    let secs = ms.div_euclid(1000);
    let (y, mo, d) = civil_from_days(secs.div_euclid(86_400));
    let sod = secs.rem_euclid(86_400);
    format!(
        "{y:04}-{mo:02}-{d:02}T{:02}:{:02}:{:02}Z",
        sod / 3600,
        (sod / 60) % 60,
        sod % 60
    )
}

/// Parses `YYYY-MM-DD` (midnight UTC) or `YYYY-MM-DDTHH:MM:SSZ` into Unix milliseconds.
pub fn parse_date_ms(text: &str) -> Result<i64, StoreError> {
    let bad = || StoreError::BadDate(text.to_string());
    let (date, time) = match text.split_once('T') {
        Some((d, t)) => (d, Some(t.strip_suffix('Z').ok_or_else(bad)?)),
        None => (text, None),
    };
    let num = |s: &str, len: usize| -> Result<i64, StoreError> {
        if s.len() != len || !s.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        s.parse::<i64>().map_err(|_| bad())
    };
    let parts: Vec<&str> = date.split('-').collect();
    let [y, mo, d] = parts.as_slice() else {
        return Err(bad());
    };
    let (y, mo, d) = (num(y, 4)?, num(mo, 2)?, num(d, 2)?);
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let month_days = match mo {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    };
    // `2025-02-30` is no day: refused, not rolled over into March.
    if !(1..=12).contains(&mo) || !(1..=month_days).contains(&d) {
        return Err(bad());
    }
    let mut secs = days_from_civil(y, mo, d) * 86_400;
    if let Some(time) = time {
        let parts: Vec<&str> = time.split(':').collect();
        let [h, mi, s] = parts.as_slice() else {
            return Err(bad());
        };
        let (h, mi, s) = (num(h, 2)?, num(mi, 2)?, num(s, 2)?);
        if h > 23 || mi > 59 || s > 60 {
            return Err(bad());
        }
        secs += h * 3600 + mi * 60 + s;
    }
    Ok(secs * 1000)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_round_trip(text: &str, ms: i64) {
        assert_eq!(parse_date_ms(text).unwrap(), ms);
        if text.contains('T') {
            assert_eq!(format_ms(ms), text);
        }
    }

    #[test]
    fn dates_round_trip() {
        check_round_trip("1970-01-01", 0);
        check_round_trip("1970-01-02T00:00:01Z", 86_401_000);
        check_round_trip("2000-03-01T12:34:56Z", 951_914_096_000);
        check_round_trip("2026-12-12", 1_797_033_600_000);
        assert!(parse_date_ms("2026-13-01").is_err());
        assert!(parse_date_ms("yesterday").is_err());
        // Days a month does not have are refused, not rolled over.
        for bad in ["2025-02-30", "2025-02-29", "2026-04-31", "1900-02-29"] {
            assert!(parse_date_ms(bad).is_err(), "{bad}");
        }
        assert_eq!(
            parse_date_ms("2024-02-29").unwrap() + 86_400_000,
            parse_date_ms("2024-03-01").unwrap()
        );
        assert!(parse_date_ms("2000-02-29").is_ok());
    }
}
