//! Weka's "fuzzy" double comparisons (`weka.core.Utils`), which decide ties exactly as Weka does.

/// The tolerance of every fuzzy comparison (`Utils.SMALL`).
pub const EPS: f64 = 1e-6;

/// `Utils.gr`: a is greater than b by more than EPS.
#[inline]
pub fn gr(a: f64, b: f64) -> bool {
    a - b > EPS
}

/// `Utils.sm`: a is smaller than b by more than EPS.
#[inline]
pub fn sm(a: f64, b: f64) -> bool {
    b - a > EPS
}

/// `Utils.grOrEq`: a is not smaller than b beyond EPS.
#[inline]
pub fn gr_or_eq(a: f64, b: f64) -> bool {
    b - a < EPS
}

/// `Utils.smOrEq`: a is not greater than b beyond EPS.
#[inline]
pub fn sm_or_eq(a: f64, b: f64) -> bool {
    a - b < EPS
}

/// `Utils.eq`: a and b are within EPS.
#[inline]
pub fn eq(a: f64, b: f64) -> bool {
    (a - b).abs() < EPS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_fuzzy_boundaries() {
        assert!(gr(1.0, 1.0 - 2e-6));
        assert!(!gr(1.0, 1.0 - 5e-7));
        assert!(sm_or_eq(1.0 + 5e-7, 1.0));
        assert!(!sm_or_eq(1.0 + 2e-6, 1.0));
        assert!(eq(0.0, 9e-7));
        assert!(!eq(0.0, 2e-6));
        assert!(gr_or_eq(1.0 - 5e-7, 1.0));
        assert!(sm(1.0, 1.0 + 2e-6));
    }
}
