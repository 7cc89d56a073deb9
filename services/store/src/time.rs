//! Unix-millisecond timestamps and their ISO 8601 (UTC) text, through `jiff`.

use crate::StoreError;
use jiff::civil::Date;
use jiff::tz::TimeZone;
use jiff::Timestamp;

/// Milliseconds since the Unix epoch, now.
pub fn now_ms() -> i64 {
    Timestamp::now().as_millisecond()
}

/// Formats Unix milliseconds as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn format_ms(ms: i64) -> String {
    match Timestamp::from_millisecond(ms) {
        Ok(t) => t.strftime("%Y-%m-%dT%H:%M:%SZ").to_string(),
        // Outside jiff's range (years -9999..=9999): no stored time is.
        Err(_) => format!("{ms} ms"),
    }
}

/// Parses `YYYY-MM-DD` (midnight UTC) or `YYYY-MM-DDTHH:MM:SSZ` into Unix milliseconds.
pub fn parse_date_ms(text: &str) -> Result<i64, StoreError> {
    let bad = || StoreError::BadDate(text.to_string());
    if text.contains('T') {
        // A time of day is UTC, written with its `Z`.
        if !text.ends_with('Z') {
            return Err(bad());
        }
        let t: Timestamp = text.parse().map_err(|_| bad())?;
        return Ok(t.as_millisecond());
    }
    // `2025-02-30` is no day: refused, not rolled over into March.
    let date = Date::strptime("%Y-%m-%d", text).map_err(|_| bad())?;
    let midnight = date.to_zoned(TimeZone::UTC).map_err(|_| bad())?;
    Ok(midnight.timestamp().as_millisecond())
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
        assert!(
            parse_date_ms("2026-12-12T10:00:00").is_err(),
            "a time needs its Z"
        );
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
