//! The daemon's catalogue tables (migrations 0002 and 0004): the rule-set registry with its
//! aliases, evaluations and their matches, persisted jobs, and the evaluation episode queue
//! (migration 0007).
//!
//! The store crate owns the connection and the migrations; the queries of these tables live
//! here, one file per table family: `rule_sets`, `evaluations` (with matches), `jobs`,
//! `episodes`.

use crate::error::AppError;
use serde::{Deserialize, Serialize};
use sqlx::AnyPool;
use std::fmt;
use std::str::FromStr;
use touchline_store::time::now_ms;
use touchline_store::{RuleSetVersion, SessionId, Store};

/// The alias the best rule set so far carries.
pub const CHAMPION: &str = "champion";

mod episodes;
mod evaluations;
mod jobs;
mod rule_sets;

pub use episodes::*;
pub use evaluations::*;
pub use jobs::*;
pub use rule_sets::*;

/// Paging of list queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Page {
    /// At most this many rows.
    pub limit: u32,
    /// Skip this many first.
    pub offset: u32,
}

/// The registry over one store's catalogue.
#[derive(Debug, Clone)]
pub struct Registry {
    store: Store,
}

/// A stored version number (the column is a positive `INTEGER`).
fn version(v: i64) -> RuleSetVersion {
    RuleSetVersion(u32::try_from(v).unwrap_or(0))
}

fn db(e: sqlx::Error) -> AppError {
    AppError::Database(e)
}

fn json(v: &impl Serialize) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

impl Registry {
    /// The registry of `store`.
    pub fn new(store: Store) -> Registry {
        Registry { store }
    }

    /// The store.
    pub fn store(&self) -> &Store {
        &self.store
    }

    fn pool(&self) -> &AnyPool {
        self.store.pool()
    }

    /// Whether the catalogue answers (for `/health`).
    pub async fn ping(&self) -> Result<(), AppError> {
        sqlx::query("SELECT 1")
            .execute(self.pool())
            .await
            .map_err(db)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_set_refs_are_versions_or_aliases_that_start_with_a_letter() {
        assert_eq!(
            "7".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Version(RuleSetVersion(7)))
        );
        assert_eq!(
            "champion".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Alias("champion".into()))
        );
        assert_eq!(
            "paper-69_b".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Alias("paper-69_b".into()))
        );
        for bad in ["0", "+1", "0x10", "1e3", "007x", "", "-x", "a b"] {
            let err = bad.parse::<RuleSetRef>().unwrap_err().to_string();
            assert!(err.contains(&format!("rule set `{bad}`")), "{bad:?}: {err}");
        }
    }
}
