//! Typed ids of catalogue rows, so a session id is never confused with a cycle or a version.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A positive integer written as people write ids: ASCII digits only (no sign, no spaces
/// inside, no `0x`), at least 1, within `i64`. `str::parse` alone takes `+1`.
pub fn parse_positive(text: &str) -> Option<i64> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    text.parse::<i64>().ok().filter(|v| *v > 0)
}

/// The catalogue id of one recorded session (`sessions.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SessionId(pub i64);

impl fmt::Display for SessionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl FromStr for SessionId {
    type Err = crate::StoreError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        parse_positive(text.trim())
            .map(SessionId)
            .ok_or_else(|| crate::StoreError::BadSessionId(text.to_string()))
    }
}

/// The version number of a trained rule set (`rule_sets.version`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RuleSetVersion(pub u32);

impl fmt::Display for RuleSetVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_digits_only() {
        assert_eq!(parse_positive("1"), Some(1));
        assert_eq!(parse_positive("42"), Some(42));
        for bad in [
            "",
            "0",
            "+1",
            "-1",
            "0x10",
            "1e3",
            " 1",
            "1.0",
            "99999999999999999999",
        ] {
            assert_eq!(parse_positive(bad), None, "{bad:?}");
        }
        assert_eq!(" 7 ".parse::<SessionId>().ok(), Some(SessionId(7)));
        assert!("+1".parse::<SessionId>().is_err());
    }
}
