//! Number formatting exactly as Weka 3.6 prints it: `Utils.doubleToString(x, 6)` for C4.5 split
//! points, Java's `Double.toString` for counts and binary-split thresholds, `Math.round`.

/// Weka 3.6 `Utils.doubleToString(value, decimals)`: round half-up to `decimals` places via a
/// `long`, strip trailing zeros and a trailing dot; falls back to `Double.toString` when the
/// scaled value does not fit a `long`.
pub fn weka_double_to_string(value: f64, decimals: u32) -> String {
    let temp = value * 10f64.powi(decimals as i32);
    // Java compares against Long.MAX_VALUE converted to double, 2^63.
    if temp.is_nan() || temp.abs() >= i64::MAX as f64 {
        return java_double_to_string(value);
    }
    // Java's (long) cast truncates toward zero, which `as i64` does too.
    let precision: i64 = if temp > 0.0 {
        (temp + 0.5) as i64
    } else {
        -((temp.abs() + 0.5) as i64)
    };
    if decimals == 0 {
        return precision.to_string();
    }
    let negative = precision < 0;
    let mut digits = precision.unsigned_abs().to_string();
    let d = decimals as usize;
    if digits.len() <= d {
        digits = format!("{}{}", "0".repeat(d + 1 - digits.len()), digits);
    }
    let (int_part, frac_part) = digits.split_at(digits.len() - d);
    let frac = frac_part.trim_end_matches('0');
    let mut out = String::new();
    if negative {
        out.push('-');
    }
    out.push_str(int_part);
    if !frac.is_empty() {
        out.push('.');
        out.push_str(frac);
    }
    out
}

/// Java's `Double.toString(d)`: shortest round-trip digits, plain notation with at least one
/// fractional digit for 1e-3 <= |d| < 1e7, otherwise `d.dddE±n`.
pub fn java_double_to_string(value: f64) -> String {
    if value.is_nan() {
        return "NaN".to_string();
    }
    if value.is_infinite() {
        return if value > 0.0 { "Infinity" } else { "-Infinity" }.to_string();
    }
    if value == 0.0 {
        return if value.is_sign_negative() {
            "-0.0"
        } else {
            "0.0"
        }
        .to_string();
    }
    let abs = value.abs();
    let sign = if value < 0.0 { "-" } else { "" };
    // `{:e}` gives the shortest round-trip mantissa digits and the decimal exponent.
    let sci = format!("{abs:e}");
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    if (1e-3..1e7).contains(&abs) {
        let point = exp + 1; // digits before the decimal point
        let (int_part, frac_part) = if point <= 0 {
            (
                "0".to_string(),
                format!("{}{}", "0".repeat((-point) as usize), digits),
            )
        } else if point as usize >= digits.len() {
            (
                format!("{}{}", digits, "0".repeat(point as usize - digits.len())),
                String::new(),
            )
        } else {
            (
                digits[..point as usize].to_string(),
                digits[point as usize..].to_string(),
            )
        };
        let frac = if frac_part.is_empty() {
            "0".to_string()
        } else {
            frac_part
        };
        format!("{sign}{int_part}.{frac}")
    } else {
        let (first, rest) = digits.split_at(1);
        let rest = if rest.is_empty() { "0" } else { rest };
        format!("{sign}{first}.{rest}E{exp}")
    }
}

/// Java's `Math.round(x)` for finite x: the nearest integer, ties toward positive infinity.
pub fn java_round(x: f64) -> f64 {
    let f = x.floor();
    if x - f >= 0.5 {
        f + 1.0
    } else {
        f
    }
}

/// Weka's `Utils.roundDouble(x, 2)`, used for the `(n/m)` counts of a rule.
pub fn round2(x: f64) -> f64 {
    java_round(x * 100.0) / 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_weka(x: f64, expected: &str) {
        assert_eq!(weka_double_to_string(x, 6), expected, "doubleToString({x})");
    }

    fn check_java(x: f64, expected: &str) {
        assert_eq!(java_double_to_string(x), expected, "Double.toString({x})");
    }

    #[test]
    fn check_weka_double_to_string_examples_from_part_md() {
        check_weka(6.0, "6");
        check_weka(-37.0, "-37");
        check_weka(45.85, "45.85");
        check_weka(1.0 / 3.0, "0.333333");
        check_weka(4e-7, "0");
        check_weka(5e-7, "0.000001");
        check_weka(-5e-7, "-0.000001");
        check_weka(9.2e12, "9200000000000");
        check_weka(1e20, "1.0E20");
        check_weka(-0.5, "-0.5");
        check_weka(0.0, "0");
    }

    #[test]
    fn check_java_double_to_string() {
        check_java(50.0, "50.0");
        check_java(0.67, "0.67");
        check_java(253.41, "253.41");
        check_java(1e7, "1.0E7");
        check_java(1e-4, "1.0E-4");
        check_java(0.001, "0.001");
        check_java(1234567.0, "1234567.0");
        check_java(-2.5, "-2.5");
        check_java(1.25e-5, "1.25E-5");
        check_java(12345678.9, "1.23456789E7");
    }

    #[test]
    fn check_round2() {
        assert_eq!(round2(25.666666), 25.67);
        assert_eq!(round2(0.005), 0.01);
        assert_eq!(round2(3.0), 3.0);
    }
}
