//! The rule-set registry: list, one version, its text, its matches, a diff of two, aliases.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PageQuery {
    limit: Option<u32>,
    offset: Option<u32>,
}

pub(super) async fn rulesets_list(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<PageQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let rule_sets = state.registry.rule_sets(p).await?;
    let champion = state
        .registry
        .alias(touchline_app::registry::CHAMPION)
        .await?;
    Ok(Json(serde_json::json!({
        "rule_sets": rule_sets,
        "champion": champion,
        "limit": p.limit,
        "offset": p.offset,
    })))
}

pub(super) async fn rulesets_get(
    State(state): State<Shared>,
    Path(r): Path<String>,
) -> ApiResult<Json<serde_json::Value>> {
    let v = state.registry.resolve(&parse_ref(&r)?).await?;
    let row = state.registry.rule_set(v).await?;
    let (text, _) = state.registry.rule_set_rules(v).await?;
    let evaluations = state
        .registry
        .evaluations(
            Some(v),
            Page {
                limit: 100,
                offset: 0,
            },
        )
        .await?;
    Ok(Json(serde_json::json!({
        "rule_set": row,
        "rules_text": text,
        "evaluations": evaluations,
    })))
}

pub(super) async fn rulesets_text(
    State(state): State<Shared>,
    Path(r): Path<String>,
) -> ApiResult<Response> {
    let v = state.registry.resolve(&parse_ref(&r)?).await?;
    let (text, _) = state.registry.rule_set_rules(v).await?;
    Ok(([(header::CONTENT_TYPE, "text/plain; charset=utf-8")], text).into_response())
}

pub(super) async fn rulesets_matches(
    State(state): State<Shared>,
    Path(r): Path<String>,
    ApiQuery(q): ApiQuery<PageQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let v = state.registry.resolve(&parse_ref(&r)?).await?;
    let matches = state.registry.matches(None, Some(v), p).await?;
    Ok(Json(
        serde_json::json!({ "rule_set_version": v, "matches": matches, "limit": p.limit, "offset": p.offset }),
    ))
}

pub(super) async fn rulesets_diff(
    State(state): State<Shared>,
    Path((a, b)): Path<(String, String)>,
) -> ApiResult<Json<serde_json::Value>> {
    let va = state.registry.resolve(&parse_ref(&a)?).await?;
    let vb = state.registry.resolve(&parse_ref(&b)?).await?;
    let (ta, _) = state.registry.rule_set_rules(va).await?;
    let (tb, _) = state.registry.rule_set_rules(vb).await?;
    let diff = line_diff(&ta, &tb);
    Ok(Json(serde_json::json!({
        "from": va,
        "to": vb,
        "unified": diff.unified(&format!("v{va}"), &format!("v{vb}")),
        "added": diff.added,
        "removed": diff.removed,
    })))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AliasRequest {
    version: u32,
}

pub(super) async fn alias_set(
    State(state): State<Shared>,
    Path(alias): Path<String>,
    ApiJson(req): ApiJson<AliasRequest>,
) -> ApiResult<Json<serde_json::Value>> {
    let RuleSetRef::Alias(alias) = parse_ref(&alias)? else {
        return Err(ApiError::BadRequest(format!(
            "alias `{alias}`: an alias cannot be a number"
        )));
    };
    let v = touchline_store::RuleSetVersion(req.version);
    state.registry.set_alias(&alias, v).await?;
    Ok(Json(
        serde_json::json!({ "alias": alias, "rule_set_version": v }),
    ))
}
