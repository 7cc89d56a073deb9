//! `GET /api/flaws/stats`: the flaw stats grouped by version, scenario, kind or rule.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FlawStatsQuery {
    by: Option<String>,
    session_kind: Option<String>,
}

pub(super) async fn flaws_stats(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<FlawStatsQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let by_text = q.by.as_deref().unwrap_or("version");
    let by = parse_group_by(by_text).ok_or_else(|| {
        ApiError::BadRequest(format!(
            "by `{by_text}`: expected version, scenario, kind or rule"
        ))
    })?;
    let kind = q
        .session_kind
        .as_deref()
        .map(SessionKind::parse)
        .transpose()?;
    let stats = flaw_stats(state.registry.store(), by, kind).await?;
    Ok(Json(serde_json::json!({ "by": by_text, "stats": stats })))
}
