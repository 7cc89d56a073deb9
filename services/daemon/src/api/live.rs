//! Live sessions: list, start an agent session, stop one, a human session over WebSocket.

use super::*;

pub(super) async fn live_list(State(state): State<Shared>) -> Json<serde_json::Value> {
    Json(serde_json::json!({ "live": state.live.list() }))
}

pub(super) async fn live_agent(
    State(state): State<Shared>,
    ApiJson(req): ApiJson<AgentSessionRequest>,
) -> ApiResult<Response> {
    let info = start_agent(state, req).await?;
    Ok((StatusCode::ACCEPTED, Json(info)).into_response())
}

pub(super) async fn live_stop(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let id = SessionId(parse_id(&id, "session id")?);
    if state.live.stop(id) {
        Ok((
            StatusCode::ACCEPTED,
            Json(serde_json::json!({ "session_id": id, "stopping": true })),
        )
            .into_response())
    } else {
        Err(ApiError::NotFound(format!(
            "live session {id} (it is not running)"
        )))
    }
}

pub(super) async fn live_human(
    State(state): State<Shared>,
    ApiQuery(q): ApiQuery<HumanQuery>,
    ws: Result<WebSocketUpgrade, axum::extract::ws::rejection::WebSocketUpgradeRejection>,
) -> ApiResult<Response> {
    let ws = ws.map_err(|r| {
        ApiError::BadRequest(format!("this endpoint is a WebSocket: {}", r.body_text()))
    })?;
    let plan = human_plan(&state, &q)?;
    // Reserved before the upgrade and held until the session is live: concurrent WebSockets
    // cannot all pass the check.
    let slot = reserve_slot(&state)?;
    let max = state.config.human.max_message_bytes;
    Ok(ws
        .max_message_size(max)
        .max_frame_size(max)
        .on_upgrade(move |socket| human_session(socket, state, plan, slot)))
}
