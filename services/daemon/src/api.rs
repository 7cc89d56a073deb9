//! The HTTP API (axum, JSON): routes, the token check on write endpoints, the request
//! extractors that turn bad input into clear 4xx answers, and the one API error type.
//! Every endpoint is documented in `docs/api.md`.

use crate::diff::line_diff;
use crate::live::{
    human_plan, human_session, reserve_slot, start_agent, AgentSessionRequest, HumanQuery,
};
use crate::viewing::{check_viewer_url, SessionViewer, StreamJob, ViewContext, DEFAULT_VIEWER_URL};
use crate::AppState;
use axum::body::Body;
use axum::extract::rejection::{JsonRejection, QueryRejection};
use axum::extract::ws::WebSocketUpgrade;
use axum::extract::{DefaultBodyLimit, FromRequest, FromRequestParts, Path, Request, State};
use axum::http::{header, request::Parts, HeaderMap, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post, put};
use axum::{Json, Router};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use touchline_app::error::AppError;
use touchline_app::flawstore::{flaw_stats, parse_group_by};
use touchline_app::registry::{EvaluationId, JobId, JobKind, JobStatus, Page, RuleSetRef};
use touchline_app::views::SessionView;
use touchline_store::schema::SessionKind;
use touchline_store::time::parse_date_ms;
use touchline_store::{SessionFilter, SessionId, SessionStatus, StoreError};

/// The API's error: a status code and a message meant for the client. Internal causes are
/// logged where they are turned into [`ApiError::Internal`], never sent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ApiError {
    /// 400: the request is malformed (syntax, bad parameter).
    BadRequest(String),
    /// 401: a write endpoint without the right token.
    Unauthorized,
    /// 403: refused by the origin policy (a daemon without a token takes requests only for
    /// its own address, and writes only from its own pages or from non-browser clients).
    Forbidden(String),
    /// 404: no such thing.
    NotFound(String),
    /// 410: it existed but is gone (a session whose recording was deleted or moved).
    Gone(String),
    /// 409: conflicts with the current state.
    Conflict(String),
    /// 413: the body is too large.
    PayloadTooLarge(String),
    /// 415: not JSON.
    UnsupportedMediaType(String),
    /// 422: well-formed but unusable.
    Unprocessable(String),
    /// 503: shutting down or at capacity.
    Unavailable(String),
    /// 501: this daemon was started without the part that would answer.
    NotImplemented(String),
    /// 500: something broke; details are in the log only.
    Internal,
}

impl ApiError {
    fn parts(&self) -> (StatusCode, &'static str, String) {
        match self {
            ApiError::BadRequest(m) => (StatusCode::BAD_REQUEST, "bad_request", m.clone()),
            ApiError::Forbidden(m) => (StatusCode::FORBIDDEN, "forbidden", m.clone()),
            ApiError::Gone(m) => (StatusCode::GONE, "gone", m.clone()),
            ApiError::Unauthorized => (
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "this endpoint needs the API token: send `Authorization: Bearer TOKEN`".into(),
            ),
            ApiError::NotFound(m) => (StatusCode::NOT_FOUND, "not_found", m.clone()),
            ApiError::Conflict(m) => (StatusCode::CONFLICT, "conflict", m.clone()),
            ApiError::PayloadTooLarge(m) => (
                StatusCode::PAYLOAD_TOO_LARGE,
                "payload_too_large",
                m.clone(),
            ),
            ApiError::UnsupportedMediaType(m) => (
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "unsupported_media_type",
                m.clone(),
            ),
            ApiError::Unprocessable(m) => {
                (StatusCode::UNPROCESSABLE_ENTITY, "unprocessable", m.clone())
            }
            ApiError::Unavailable(m) => (StatusCode::SERVICE_UNAVAILABLE, "unavailable", m.clone()),
            ApiError::NotImplemented(m) => {
                (StatusCode::NOT_IMPLEMENTED, "not_implemented", m.clone())
            }
            ApiError::Internal => (
                StatusCode::INTERNAL_SERVER_ERROR,
                "internal",
                "internal error (see the daemon's log)".into(),
            ),
        }
    }
}

/// The JSON body of every error answer.
#[derive(Debug, Serialize, Deserialize)]
pub struct ErrorBody {
    /// The error.
    pub error: ErrorDetail,
}

/// What went wrong.
#[derive(Debug, Serialize, Deserialize)]
pub struct ErrorDetail {
    /// The HTTP status.
    pub status: u16,
    /// A stable code (`not_found`, ...).
    pub code: String,
    /// A sentence for people.
    pub message: String,
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (status, code, message) = self.parts();
        let body = ErrorBody {
            error: ErrorDetail {
                status: status.as_u16(),
                code: code.into(),
                message,
            },
        };
        (status, Json(body)).into_response()
    }
}

impl From<AppError> for ApiError {
    fn from(e: AppError) -> Self {
        match e {
            AppError::BadInput(m) => ApiError::BadRequest(m),
            AppError::NotFound(what) => ApiError::NotFound(format!("unknown {what}")),
            AppError::Conflict(m) => ApiError::Conflict(m),
            AppError::Unprocessable(m) => ApiError::Unprocessable(m),
            AppError::Unavailable(m) | AppError::Stopped(m) => ApiError::Unavailable(m),
            AppError::Store(StoreError::UnknownSession(id)) => {
                ApiError::NotFound(format!("unknown session {id}"))
            }
            AppError::Store(
                e @ (StoreError::BadSessionId(_)
                | StoreError::BadName { .. }
                | StoreError::BadDate(_)),
            ) => ApiError::BadRequest(e.to_string()),
            AppError::Store(e @ StoreError::WrongStatus { .. }) => {
                ApiError::Conflict(e.to_string())
            }
            other => {
                tracing::error!(error = %other, "request failed");
                ApiError::Internal
            }
        }
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        ApiError::from(AppError::Store(e))
    }
}

type ApiResult<T> = Result<T, ApiError>;

/// `axum::Json` whose rejections are [`ApiError`]s with the parser's message.
pub struct ApiJson<T>(pub T);

impl<S, T> FromRequest<S> for ApiJson<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        match Json::<T>::from_request(req, state).await {
            Ok(Json(v)) => Ok(ApiJson(v)),
            Err(rejection) => Err(json_rejection(rejection)),
        }
    }
}

fn json_rejection(r: JsonRejection) -> ApiError {
    let text = r.body_text();
    match r.status() {
        StatusCode::PAYLOAD_TOO_LARGE => {
            ApiError::PayloadTooLarge("the request body is larger than the daemon accepts".into())
        }
        StatusCode::UNSUPPORTED_MEDIA_TYPE => ApiError::UnsupportedMediaType(
            "expected a JSON body with `Content-Type: application/json`".into(),
        ),
        StatusCode::UNPROCESSABLE_ENTITY => ApiError::Unprocessable(text),
        _ => ApiError::BadRequest(text),
    }
}

/// `axum::extract::Query` whose rejections are [`ApiError`]s.
pub struct ApiQuery<T>(pub T);

impl<S, T> FromRequestParts<S> for ApiQuery<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        match axum::extract::Query::<T>::from_request_parts(parts, state).await {
            Ok(axum::extract::Query(v)) => Ok(ApiQuery(v)),
            Err(r) => Err(query_rejection(r)),
        }
    }
}

fn query_rejection(r: QueryRejection) -> ApiError {
    ApiError::BadRequest(r.body_text())
}

type Shared = Arc<AppState>;

fn bearer(headers: &HeaderMap) -> Option<&str> {
    headers
        .get(header::AUTHORIZATION)?
        .to_str()
        .ok()?
        .strip_prefix("Bearer ")
        .map(str::trim)
}

/// The `host:port` forms a request for the daemon bound to `addr` may name: loopback names
/// with its port and the address itself (computed once, into `AppState::own_hosts`).
pub fn own_hosts(addr: SocketAddr) -> Vec<String> {
    let port = addr.port();
    vec![
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        format!("[::1]:{port}"),
        addr.to_string(),
    ]
}

/// Without a token, every request must name this daemon in `Host`: a page whose name was
/// rebound to 127.0.0.1 (DNS rebinding) sends its own name and is refused, so it can neither
/// read the catalogue nor write. A request without `Host` (HTTP/1.0 tools) passes. With a
/// token the daemon may be reached under any name; the token guards the writes.
async fn check_host(State(state): State<Shared>, req: Request, next: Next) -> Response {
    if state.config.token.is_none() {
        if let Some(host) = req.headers().get(header::HOST) {
            let host = host.to_str().unwrap_or("");
            if !state.own_hosts.iter().any(|h| h.eq_ignore_ascii_case(host)) {
                return ApiError::Forbidden(format!(
                    "this daemon answers requests for http://{} only, not for host `{host}` \
                     (without a token it refuses other names, as a DNS-rebinding page would \
                     send; see docs/api.md)",
                    state.http_addr
                ))
                .into_response();
            }
        }
    }
    next.run(req).await
}

/// Without a token, a write carrying an `Origin` (a browser's page) must come from this
/// daemon's own pages: another site's form or WebSocket cannot start, stop or record
/// anything. Clients that send no `Origin` (the CLI, curl, scripts) are not browsers acting
/// for someone else's page and pass.
fn check_write_origin(state: &AppState, req: &Request) -> Result<(), ApiError> {
    let Some(origin) = req.headers().get(header::ORIGIN) else {
        return Ok(());
    };
    let origin = origin.to_str().unwrap_or("");
    let own = origin
        .get(..7)
        .is_some_and(|scheme| scheme.eq_ignore_ascii_case("http://"))
        && state
            .own_hosts
            .iter()
            .any(|h| origin[7..].eq_ignore_ascii_case(h));
    if own {
        Ok(())
    } else {
        Err(ApiError::Forbidden(format!(
            "a write from origin `{origin}` is refused: without a token this daemon takes \
             writes only from its own pages (http://{}) or from clients that send no Origin \
             (see docs/api.md)",
            state.http_addr
        )))
    }
}

/// Write endpoints: the token, when the daemon has one; else the origin policy.
async fn require_token(State(state): State<Shared>, req: Request, next: Next) -> Response {
    if state.config.token.is_none() {
        if let Err(e) = check_write_origin(&state, &req) {
            return e.into_response();
        }
    }
    if let Some(token) = &state.config.token {
        let from_header = bearer(req.headers()).is_some_and(|t| token.matches(t));
        // Browsers cannot set headers on a WebSocket: the human session also takes `?token=`.
        // The value is form-decoded first: a browser sends `/`, `+` and `=` escaped.
        let from_query = req.uri().path() == "/api/live/human"
            && axum::extract::Query::<Vec<(String, String)>>::try_from_uri(req.uri())
                .is_ok_and(|q| q.0.iter().any(|(k, v)| k == "token" && token.matches(v)));
        if !(from_header || from_query) {
            return ApiError::Unauthorized.into_response();
        }
    }
    next.run(req).await
}

/// The router over `state`.
pub fn router(state: Shared) -> Router {
    let writes = Router::new()
        .route("/api/live/agent", post(live_agent))
        .route("/api/live/human", get(live_human))
        .route("/api/live/{id}/stop", post(live_stop))
        .route("/api/jobs", post(jobs_enqueue))
        .route("/api/jobs/{id}/cancel", post(jobs_cancel))
        .route("/api/rulesets/aliases/{alias}", put(alias_set))
        .route("/api/sessions/{id}/view", post(sessions_view))
        .route_layer(middleware::from_fn_with_state(
            Arc::clone(&state),
            require_token,
        ));
    let reads = Router::new()
        .route("/health", get(health))
        .route("/api/sessions", get(sessions_list))
        .route("/api/sessions/{id}", get(sessions_get))
        .route("/api/sessions/{id}/mcap", get(sessions_mcap))
        .route("/api/sessions/{id}/rrd", get(sessions_rrd))
        .route("/api/viewer/streams", get(viewer_streams))
        .route("/api/viewer/streams/{n}", get(viewer_stream))
        .route("/api/live", get(live_list))
        .route("/api/flaws/stats", get(flaws_stats))
        .route("/api/rulesets", get(rulesets_list))
        .route("/api/rulesets/{r}", get(rulesets_get))
        .route("/api/rulesets/{r}/text", get(rulesets_text))
        .route("/api/rulesets/{r}/matches", get(rulesets_matches))
        .route("/api/rulesets/{a}/diff/{b}", get(rulesets_diff))
        .route("/api/evaluations", get(evaluations_list))
        .route("/api/evaluations/{id}", get(evaluations_get))
        .route("/api/matches", get(matches_list))
        .route("/api/jobs", get(jobs_list))
        .route("/api/jobs/{id}", get(jobs_get));
    reads
        .merge(writes)
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(state.config.limits.max_body_bytes))
        .with_state(state)
}

/// Wraps the whole app (API and pages) in the `Host` check of a daemon without a token.
pub fn with_host_check(app: Router, state: Shared) -> Router {
    app.layer(middleware::from_fn_with_state(state, check_host))
}

async fn not_found() -> ApiError {
    ApiError::NotFound("no such endpoint (see docs/api.md)".into())
}

async fn method_not_allowed() -> Response {
    let body = ErrorBody {
        error: ErrorDetail {
            status: 405,
            code: "method_not_allowed".into(),
            message: "this endpoint does not take that method (see docs/api.md)".into(),
        },
    };
    (StatusCode::METHOD_NOT_ALLOWED, Json(body)).into_response()
}

fn page(limit: Option<u32>, offset: Option<u32>, state: &AppState) -> ApiResult<Page> {
    let max = state.config.limits.max_page_size;
    let limit = limit.unwrap_or(100.min(max));
    if limit == 0 || limit > max {
        return Err(ApiError::BadRequest(format!(
            "limit {limit}: expected 1..={max}"
        )));
    }
    Ok(Page {
        limit,
        offset: offset.unwrap_or(0),
    })
}

fn parse_id(text: &str, what: &str) -> ApiResult<i64> {
    touchline_store::parse_positive(text).ok_or_else(|| {
        ApiError::BadRequest(format!("{what} `{text}`: expected a positive integer"))
    })
}

fn parse_ref(text: &str) -> ApiResult<RuleSetRef> {
    text.parse::<RuleSetRef>().map_err(ApiError::from)
}

// ---- health --------------------------------------------------------------------------------

async fn health(State(state): State<Shared>) -> Response {
    let store_ok = state.registry.ping().await;
    // Answering reads is not enough: a store that cannot record is degraded.
    let writable = match &store_ok {
        Ok(_) => state.registry.store().check_writable().await,
        Err(_) => Ok(()),
    };
    let status = match (&store_ok, &writable) {
        (Err(_), _) => "unavailable",
        (Ok(_), Err(_)) => "degraded",
        (Ok(_), Ok(())) => "ok",
    };
    if let Err(e) = &store_ok {
        tracing::error!(error = %e, "health check: the catalogue does not answer");
    }
    if let Err(e) = &writable {
        tracing::error!(error = %e, "health check: the store cannot record");
    }
    let problem = writable.as_ref().err().map(|e| e.to_string());
    let body = serde_json::json!({
        "status": if status == "ok" && !state.stopping.load(Ordering::Relaxed) { "ok" } else { "degraded" },
        "version": env!("CARGO_PKG_VERSION"),
        "store": {
            "status": status,
            "problem": problem,
            "data_dir": state.registry.store().data_dir(),
        },
        "live_sessions": state.live.len(),
        "started_at_ms": state.started_at_ms,
        "auth": state.config.token.is_some(),
        "nightly": state.config.nightly.as_ref().map(|c| c.to_string()),
        "nightly_next": state
            .config
            .nightly
            .as_ref()
            .and_then(|c| c.next_after_ms(touchline_store::time::now_ms()))
            .map(touchline_store::time::format_ms),
    });
    let code = if store_ok.is_ok() {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (code, Json(body)).into_response()
}

// ---- sessions ------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SessionsQuery {
    kind: Option<String>,
    scenario: Option<String>,
    status: Option<String>,
    since: Option<String>,
    until: Option<String>,
    tag: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

fn time_param(text: &str) -> ApiResult<i64> {
    if let Ok(ms) = text.parse::<i64>() {
        return Ok(ms);
    }
    parse_date_ms(text).map_err(|_| {
        ApiError::BadRequest(format!(
            "time `{text}`: expected Unix milliseconds, YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ"
        ))
    })
}

async fn sessions_list(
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

async fn sessions_get(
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
fn attachment(name: &str, extra: (&'static str, String), bytes: Vec<u8>) -> Response {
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

async fn sessions_mcap(State(state): State<Shared>, Path(id): Path<String>) -> ApiResult<Response> {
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

// ---- rerun viewer ----------------------------------------------------------------------------

fn session_viewer(state: &AppState) -> ApiResult<Arc<dyn SessionViewer>> {
    state.config.viewer.clone().ok_or_else(|| {
        ApiError::NotImplemented(
            "this daemon was started without the rerun viewer bridge (run `touchline serve`)"
                .into(),
        )
    })
}

/// `finished` for a session: not live any more (a live session's task stores its flaws
/// before it leaves the live list).
fn finished_fn(state: &Shared, id: SessionId) -> impl Fn() -> bool + Sync + Send + 'static {
    let live = Arc::clone(&state.live);
    move || !live.contains(id)
}

async fn sessions_rrd(State(state): State<Shared>, Path(id): Path<String>) -> ApiResult<Response> {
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
struct ViewRequest {
    /// The viewer (default [`DEFAULT_VIEWER_URL`]).
    url: Option<String>,
}

async fn sessions_view(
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

async fn viewer_streams(State(state): State<Shared>) -> Json<serde_json::Value> {
    Json(serde_json::json!({ "streams": state.streams.list() }))
}

async fn viewer_stream(State(state): State<Shared>, Path(n): Path<String>) -> ApiResult<Response> {
    let n = parse_id(&n, "stream id")?;
    let info = u64::try_from(n)
        .ok()
        .and_then(|n| state.streams.get(n))
        .ok_or_else(|| ApiError::NotFound(format!("unknown stream {n}")))?;
    Ok(Json(info).into_response())
}

// ---- live ----------------------------------------------------------------------------------

async fn live_list(State(state): State<Shared>) -> Json<serde_json::Value> {
    Json(serde_json::json!({ "live": state.live.list() }))
}

async fn live_agent(
    State(state): State<Shared>,
    ApiJson(req): ApiJson<AgentSessionRequest>,
) -> ApiResult<Response> {
    let info = start_agent(state, req).await?;
    Ok((StatusCode::ACCEPTED, Json(info)).into_response())
}

async fn live_stop(State(state): State<Shared>, Path(id): Path<String>) -> ApiResult<Response> {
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

async fn live_human(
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

// ---- flaws ---------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlawStatsQuery {
    by: Option<String>,
    session_kind: Option<String>,
}

async fn flaws_stats(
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

// ---- rule sets -----------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PageQuery {
    limit: Option<u32>,
    offset: Option<u32>,
}

async fn rulesets_list(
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

async fn rulesets_get(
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

async fn rulesets_text(State(state): State<Shared>, Path(r): Path<String>) -> ApiResult<Response> {
    let v = state.registry.resolve(&parse_ref(&r)?).await?;
    let (text, _) = state.registry.rule_set_rules(v).await?;
    Ok(([(header::CONTENT_TYPE, "text/plain; charset=utf-8")], text).into_response())
}

async fn rulesets_matches(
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

async fn rulesets_diff(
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
struct AliasRequest {
    version: u32,
}

async fn alias_set(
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

// ---- evaluations and matches ---------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluationsQuery {
    rule_set: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

async fn evaluations_list(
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

async fn evaluations_get(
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
struct MatchesQuery {
    rule_set: Option<String>,
    evaluation: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

async fn matches_list(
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

// ---- jobs ----------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JobsQuery {
    status: Option<String>,
    limit: Option<u32>,
    offset: Option<u32>,
}

async fn jobs_list(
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
struct JobRequest {
    kind: String,
    #[serde(default)]
    params: Option<serde_json::Value>,
}

async fn jobs_enqueue(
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

async fn jobs_get(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> ApiResult<Json<touchline_app::registry::JobRow>> {
    let id = JobId(parse_id(&id, "job id")?);
    Ok(Json(state.registry.job(id).await?))
}

async fn jobs_cancel(State(state): State<Shared>, Path(id): Path<String>) -> ApiResult<Response> {
    let id = JobId(parse_id(&id, "job id")?);
    let job = state.registry.cancel_job(id).await?;
    Ok((StatusCode::ACCEPTED, Json(job)).into_response())
}
