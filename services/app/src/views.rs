//! The JSON objects both front ends print for the same entity: the HTTP API answers them and
//! the binary's `--format json` prints them, so a script reads the same fields from either.
//! Each is the union of what the two once promised separately (the catalogue row's nested
//! objects and the command line's flat fields and dated times), so no reader lost a field.

use serde::ser::{Serialize, SerializeMap, Serializer};
use touchline_store::flaws::{FlawGroupBy, FlawGroupKey, FlawStatRow};
use touchline_store::{EpisodeRow, SessionRow};

/// One session: `sessions list`/`show --format json` and `GET /api/sessions[/{id}]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SessionView {
    /// The catalogue row, field for field (`server` and `controlled` nested, times in Unix ms).
    #[serde(flatten)]
    pub row: SessionRow,
    /// The start, ISO 8601 UTC.
    pub started_at: String,
    /// The end, ISO 8601 UTC.
    pub ended_at: Option<String>,
    /// The last repair, ISO 8601 UTC.
    pub repaired_at: Option<String>,
    /// `server.mode`, flat.
    pub server_mode: &'static str,
    /// `server.address`, flat.
    pub server_address: Option<String>,
    /// `server.protocol_version`, flat.
    pub protocol_version: u32,
    /// `controlled.side`, flat.
    pub controlled_side: &'static str,
    /// `controlled.unum`, flat.
    pub controlled_unum: u8,
}

impl From<SessionRow> for SessionView {
    fn from(row: SessionRow) -> Self {
        use touchline_store::time::format_ms;
        SessionView {
            started_at: format_ms(row.started_at_ms),
            ended_at: row.ended_at_ms.map(format_ms),
            repaired_at: row.repaired_at_ms.map(format_ms),
            server_mode: row.server.mode.as_str(),
            server_address: row.server.address.clone(),
            protocol_version: row.server.protocol_version,
            controlled_side: row.controlled.side.as_str(),
            controlled_unum: row.controlled.unum,
            row,
        }
    }
}

/// One session with its episodes: `sessions show --format json` (one per array item).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SessionDetail {
    /// The session.
    #[serde(flatten)]
    pub session: SessionView,
    /// Its episodes, in order.
    pub episodes: Vec<EpisodeRow>,
}

/// One group of the flaw stats: `flaws stats --format json` and `GET /api/flaws/stats`.
///
/// The group's key stands twice: under the grouping's own name (`version`, `scenario`,
/// `kind`, `rule`: a number or null, a name, or `V:I` with `rule_set_version` and
/// `rule_index` beside it) and as `key` (the number, the name, or an object
/// `{rule_set_version, rule_index}`). Rates are unrounded.
#[derive(Debug, Clone, PartialEq)]
pub struct FlawStatView {
    /// How the stats were grouped.
    pub by: FlawGroupBy,
    /// The stats row.
    pub row: FlawStatRow,
}

impl Serialize for FlawStatView {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = &self.row;
        let mut map = serializer.serialize_map(None)?;
        match &r.key {
            FlawGroupKey::Version(v) => map.serialize_entry(self.by.as_str(), &v.map(|v| v.0))?,
            FlawGroupKey::Rule {
                rule_set_version,
                rule_index,
            } => {
                map.serialize_entry(self.by.as_str(), &r.key.to_string())?;
                map.serialize_entry("rule_set_version", &rule_set_version.0)?;
                map.serialize_entry("rule_index", rule_index)?;
            }
            other => map.serialize_entry(self.by.as_str(), &other.to_string())?,
        }
        map.serialize_entry("key", &r.key)?;
        map.serialize_entry("flaws", &r.flaws)?;
        map.serialize_entry("cycles", &r.cycles)?;
        map.serialize_entry("flaws_per_1000_cycles", &r.flaws_per_1000_cycles())?;
        map.serialize_entry("trials", &r.trials)?;
        map.serialize_entry("trials_with_flaw", &r.trials_with_flaw)?;
        map.serialize_entry("share_of_trials_with_flaw", &r.share_of_trials_with_flaw())?;
        map.end()
    }
}
