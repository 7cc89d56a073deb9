//! Persisted jobs: list, enqueue, status, cancel.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JobsQuery {
    status: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

pub(super) async fn jobs_list(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<JobsQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let status = match &q.status {
        None => None,
        Some(s) => Some(JobStatus::parse(s).ok_or_else(|| {
            ApiError::BadRequest(format!(
                "status `{s}`: expected queued, running, succeeded, failed or cancelled"
            ))
        })?),
    };
    let jobs = state.registry.jobs(status, p).await?;
    Ok(Json(
        serde_json::json!({ "jobs": jobs, "limit": p.limit, "offset": p.offset }),
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JobRequest {
    kind: String,
    #[serde(default)]
    params: Option<serde_json::Value>,
}

pub(super) async fn jobs_enqueue(
    State(state): State<Shared>,
    ApiJson(req): ApiJson<JobRequest>,
) -> ApiResult<Response> {
    if state.stopping.load(Ordering::Relaxed) {
        return Err(ApiError::Unavailable("the daemon is shutting down".into()));
    }
    let kind = JobKind::parse(&req.kind).ok_or_else(|| {
        ApiError::BadRequest(format!("job kind `{}`: expected retrain", req.kind))
    })?;
    let params = req.params.unwrap_or_else(|| serde_json::json!({}));
    let job = match kind {
        JobKind::Retrain => {
            crate::jobs::enqueue_retrain(&state.registry, &state.config.retrain, &params).await?
        }
    };
    state.signals.queued.notify_one();
    Ok((StatusCode::CREATED, Json(job)).into_response())
}

pub(super) async fn jobs_get(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Json<touchline_app::registry::JobRow>> {
    let id = JobId(parse_id(&id, "job id")?);
    Ok(Json(state.registry.job(id).await?))
}

pub(super) async fn jobs_cancel(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let id = JobId(parse_id(&id, "job id")?);
    let job = state.registry.cancel_job(id).await?;
    Ok((StatusCode::ACCEPTED, Json(job)).into_response())
}
