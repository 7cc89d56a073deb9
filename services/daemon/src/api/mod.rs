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

mod evaluations;
mod flaws;
mod health;
mod jobs;
mod live;
mod rulesets;
mod sessions;
mod viewer;

use evaluations::*;
use flaws::*;
use health::*;
use jobs::*;
use live::*;
use rulesets::*;
use sessions::*;
pub(crate) use sessions::{damaged_recording, session_with_file};
use viewer::*;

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
            AppError::Store(e @ (StoreError::WrongStatus { .. } | StoreError::SummaryOnly(_))) => {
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
