//! Evaluations and the matches that judged each rule-set version.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EvaluationsQuery {
    rule_set: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

pub(super) async fn evaluations_list(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<EvaluationsQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let of = match &q.rule_set {
        None => None,
        Some(r) => Some(state.registry.resolve(&parse_ref(r)?).await?),
    };
    let evaluations = state.registry.evaluations(of, p).await?;
    Ok(Json(
        serde_json::json!({ "evaluations": evaluations, "limit": p.limit, "offset": p.offset }),
    ))
}

pub(super) async fn evaluations_get(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Json<serde_json::Value>> {
    let id = EvaluationId(parse_id(&id, "evaluation id")?);
    let evaluation = state.registry.evaluation(id).await?;
    let matches = state
        .registry
        .matches(
            Some(id),
            None,
            Page {
                limit: 100_000,
                offset: 0,
            },
        )
        .await?;
    Ok(Json(
        serde_json::json!({ "evaluation": evaluation, "matches": matches }),
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MatchesQuery {
    rule_set: Option<String>,
    evaluation: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

pub(super) async fn matches_list(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<MatchesQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let of = match &q.rule_set {
        None => None,
        Some(r) => Some(state.registry.resolve(&parse_ref(r)?).await?),
    };
    let evaluation = match &q.evaluation {
        None => None,
        Some(e) => Some(EvaluationId(parse_id(e, "evaluation id")?)),
    };
    let matches = state.registry.matches(evaluation, of, p).await?;
    Ok(Json(
        serde_json::json!({ "matches": matches, "limit": p.limit, "offset": p.offset }),
    ))
}
