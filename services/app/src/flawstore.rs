//! Detected flaws into the store (`touchline_store::flaws`), and the flaw stats the API serves.

use crate::error::AppError;
use crate::views::FlawStatView;
use tokio::runtime::Handle;
use touchline_flaws::Flaw;
use touchline_store::flaws::{FlawGroupBy, FlawRuleCount, FlawStatsQuery, NewFlaw};
use touchline_store::schema::SessionKind;
use touchline_store::{RuleSetVersion, SessionId, Store};

/// A detected flaw as the store files it (the one conversion: live sessions, evaluations and
/// the binary's rescans all file through it).
pub fn new_flaw(f: &Flaw) -> NewFlaw {
    NewFlaw {
        kind: f.kind.as_str().to_string(),
        first_cycle: f.first_cycle,
        last_cycle: f.last_cycle,
        rules: f
            .rules
            .iter()
            .map(|r| FlawRuleCount {
                rule_set_version: RuleSetVersion(r.rule.rule_set_version),
                rule_index: r.rule.rule_index,
                fired_count: r.fired,
            })
            .collect(),
    }
}

/// The store's form of detected flaws.
pub fn to_new_flaws(flaws: &[Flaw]) -> Vec<NewFlaw> {
    flaws.iter().map(new_flaw).collect()
}

/// Stores the flaws of one finished session (from a blocking thread).
pub fn save_flaws(
    handle: &Handle,
    store: &Store,
    session: SessionId,
    flaws: &[Flaw],
) -> Result<(), AppError> {
    if flaws.is_empty() {
        return Ok(());
    }
    handle.block_on(store.insert_flaws(session, None, &to_new_flaws(flaws)))?;
    Ok(())
}

/// Parses `version`, `scenario`, `kind` or `rule`.
pub fn parse_group_by(s: &str) -> Option<FlawGroupBy> {
    [
        FlawGroupBy::Version,
        FlawGroupBy::Scenario,
        FlawGroupBy::Kind,
        FlawGroupBy::Rule,
    ]
    .into_iter()
    .find(|g| g.as_str() == s)
}

/// Flaw stats grouped by `by`, optionally of one session kind.
pub async fn flaw_stats(
    store: &Store,
    by: FlawGroupBy,
    session_kind: Option<SessionKind>,
) -> Result<Vec<FlawStatView>, AppError> {
    let rows = store
        .flaw_stats(&FlawStatsQuery { by, session_kind })
        .await?;
    Ok(rows
        .into_iter()
        .map(|row| FlawStatView { by, row })
        .collect())
}
