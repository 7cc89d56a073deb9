//! The rerun endpoints: a session as an `.rrd` download, streamed to a viewer, and the streams running.

use super::*;

pub(super) fn session_viewer(state: &AppState) -> ApiResult<Arc<dyn SessionViewer>> {
    state.config.viewer.clone().ok_or_else(|| {
        ApiError::NotImplemented(
            "this daemon was started without the rerun viewer bridge (run `touchline serve`)"
                .into(),
        )
    })
}

/// `finished` for a session: not live any more (a live session's task stores its flaws
/// before it leaves the live list).
pub(super) fn finished_fn(
    state: &Shared,
    id: SessionId,
) -> impl Fn() -> bool + Sync + Send + 'static {
    let live = Arc::clone(&state.live);
    move || !live.contains(id)
}

pub(super) async fn sessions_rrd(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let id = SessionId(parse_id(&id, "session id")?);
    let viewer = session_viewer(&state)?;
    session_with_file(&state, id).await?;
    let dir = state.config.data_dir.join("tmp");
    let out = dir.join(format!(
        "session-{:06}-{}.rrd",
        id.0,
        touchline_store::time::now_ms()
    ));
    let store = state.registry.store().clone();
    let handle = tokio::runtime::Handle::current();
    let finished = finished_fn(&state, id);
    let stopping = Arc::clone(&state.stopping);
    let written = tokio::task::spawn_blocking(move || {
        std::fs::create_dir_all(&dir).map_err(|e| {
            tracing::error!(path = %dir.display(), error = %e, "cannot create the export folder");
            ApiError::Internal
        })?;
        let ctx = ViewContext {
            handle: &handle,
            store: &store,
            finished: &finished,
            stop: &stopping,
            progress: &|_| {},
        };
        let result = viewer
            .write_rrd(&ctx, id, &out)
            .map_err(|e| match e {
                crate::viewing::ViewerFailure::Failed(why) => damaged_recording(id, &why),
                other => ApiError::from(AppError::from(other)),
            })
            .and_then(|sent| {
                std::fs::read(&out).map(|b| (sent, b)).map_err(|e| {
                    tracing::error!(path = %out.display(), error = %e, "reading an exported .rrd failed");
                    ApiError::Internal
                })
            });
        let _ = std::fs::remove_file(&out);
        result
    })
    .await
    .map_err(|e| {
        tracing::error!(error = %e, "the .rrd export task failed");
        ApiError::Internal
    })?;
    let (sent, bytes) = written?;
    Ok(attachment(
        &format!("session-{:06}.rrd", id.0),
        ("x-touchline-cycles", sent.cycles.to_string()),
        bytes,
    ))
}

/// `POST /api/sessions/{id}/view`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ViewRequest {
    /// The viewer (default [`DEFAULT_VIEWER_URL`]).
    url: Option<String>,
}

pub(super) async fn sessions_view(
    State(state): State<Shared>,
    Path(id): Path<String>,
    ApiJson(req): ApiJson<ViewRequest>,
) -> ApiResult<Response> {
    let id = SessionId(parse_id(&id, "session id")?);
    let viewer = session_viewer(&state)?;
    let url = req.url.unwrap_or_else(|| DEFAULT_VIEWER_URL.to_string());
    check_viewer_url(&url)?;
    session_with_file(&state, id).await?;
    if state.stopping.load(Ordering::Relaxed) {
        return Err(ApiError::Unavailable("the daemon is stopping".into()));
    }
    let stream_id = state.streams.open(id, &url);
    let job = StreamJob {
        viewer,
        streams: Arc::clone(&state.streams),
        stream_id,
        session_id: id,
        url,
    };
    let store = state.registry.store().clone();
    let handle = tokio::runtime::Handle::current();
    let finished = finished_fn(&state, id);
    let stopping = Arc::clone(&state.stopping);
    tokio::task::spawn_blocking(move || job.run(&handle, &store, &finished, &stopping));
    let info = state.streams.get(stream_id).ok_or(ApiError::Internal)?;
    Ok((StatusCode::ACCEPTED, Json(info)).into_response())
}

pub(super) async fn viewer_streams(State(state): State<Shared>) -> Json<serde_json::Value> {
    Json(serde_json::json!({ "streams": state.streams.list() }))
}

pub(super) async fn viewer_stream(
    State(state): State<Shared>,
    Path(n): Path<String>,
) -> ApiResult<Response> {
    let n = parse_id(&n, "stream id")?;
    let info = u64::try_from(n)
        .ok()
        .and_then(|n| state.streams.get(n))
        .ok_or_else(|| ApiError::NotFound(format!("unknown stream {n}")))?;
    Ok(Json(info).into_response())
}
