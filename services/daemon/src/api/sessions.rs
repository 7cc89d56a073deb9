//! The session endpoints: list with filters and paging, one session with its episodes, its MCAP file.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SessionsQuery {
    kind: Option<String>,
    scenario: Option<String>,
    status: Option<String>,
    since: Option<String>,
    until: Option<String>,
    tag: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

pub(super) fn time_param(text: &str) -> ApiResult<i64> {
    if let Ok(ms) = text.parse::<i64>() {
        return Ok(ms);
    }
    parse_date_ms(text).map_err(|_| {
        ApiError::BadRequest(format!(
            "time `{text}`: expected Unix milliseconds, YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ"
        ))
    })
}

pub(super) async fn sessions_list(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<SessionsQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = page(q.limit, q.offset, &state)?;
    let filter = SessionFilter {
        kind: q.kind.as_deref().map(SessionKind::parse).transpose()?,
        scenario: q.scenario.clone(),
        status: q.status.as_deref().map(SessionStatus::parse).transpose()?,
        since_ms: q.since.as_deref().map(time_param).transpose()?,
        until_ms: q.until.as_deref().map(time_param).transpose()?,
        tags: q.tag.iter().cloned().collect(),
        limit: Some(p.limit),
        offset: Some(p.offset),
    };
    let sessions: Vec<SessionView> = state
        .registry
        .store()
        .sessions(&filter)
        .await?
        .into_iter()
        .map(SessionView::from)
        .collect();
    Ok(Json(serde_json::json!({
        "sessions": sessions,
        "limit": p.limit,
        "offset": p.offset,
    })))
}

pub(super) async fn sessions_get(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Json<serde_json::Value>> {
    let id = SessionId(parse_id(&id, "session id")?);
    let store = state.registry.store();
    let session = store.session(id).await?;
    let episodes = store.episodes(id).await?;
    let live = state.live.list().into_iter().any(|l| l.session_id == id);
    Ok(Json(serde_json::json!({
        "session": SessionView::from(session),
        "episodes": episodes,
        "live": live,
    })))
}

/// The session whose file an endpoint serves: 404 when unknown or purged.
/// A session whose recording can be served: 404 for an unknown or purged one, 410 when its
/// file is missing (deleted or moved behind the daemon's back). Paths stay in the log.
pub(crate) async fn session_with_file(
    state: &AppState,
    id: SessionId,
) -> ApiResult<touchline_store::SessionRow> {
    let session = state.registry.store().session(id).await?;
    if session.purged {
        return Err(ApiError::NotFound(format!(
            "session {id}'s MCAP file (it was purged)"
        )));
    }
    if !session.mcap_path.exists() {
        tracing::warn!(session = %id, path = %session.mcap_path.display(), "a session's recording is missing");
        return Err(ApiError::Gone(format!(
            "session {id}'s recording is missing: its file was deleted or moved"
        )));
    }
    Ok(session)
}

/// The answer for a recording that exists but cannot be read: 422, the details (paths, the
/// operating system's or the reader's words) in the log only.
pub(crate) fn damaged_recording(id: SessionId, detail: &dyn std::fmt::Display) -> ApiError {
    tracing::warn!(session = %id, error = %detail, "a session's recording cannot be read");
    ApiError::Unprocessable(format!(
        "session {id}'s recording is damaged and cannot be read (the daemon's log has the details)"
    ))
}

/// A file download: `name` as the attachment's file name, plus one header of our own.
pub(super) fn attachment(name: &str, extra: (&'static str, String), bytes: Vec<u8>) -> Response {
    (
        [
            (header::CONTENT_TYPE, "application/octet-stream".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
            (header::HeaderName::from_static(extra.0), extra.1),
        ],
        Body::from(bytes),
    )
        .into_response()
}

pub(super) async fn sessions_mcap(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let id = SessionId(parse_id(&id, "session id")?);
    let session = session_with_file(&state, id).await?;
    let bytes = match tokio::fs::read(&session.mcap_path).await {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(ApiError::Gone(format!(
                "session {id}'s recording is missing: its file was deleted or moved"
            )));
        }
        Err(e) => {
            tracing::error!(session = %id, path = %session.mcap_path.display(), error = %e, "reading an MCAP file failed");
            return Err(ApiError::Internal);
        }
    };
    Ok(attachment(
        &format!("session-{:06}.mcap", id.0),
        (
            "x-touchline-session-status",
            session.status.as_str().to_string(),
        ),
        bytes,
    ))
}
