//! Sessions into the rerun viewer: the seam through which the daemon writes `.rrd` files and
//! streams sessions to a viewer, live ones followed while they record, without linking rerun.
//! The `touchline` binary plugs in the implementation (`touchline-viewer`); a daemon started
//! without one answers these endpoints with 501.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::runtime::Handle;
use touchline_app::error::AppError;
use touchline_store::{SessionId, Store};

/// The viewer every stream goes to unless the request names another (rerun's default).
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// How often a followed session's file is read again. The recorder makes a chunk readable at
/// least once per wall-clock second, so a viewer lags a live session by at most about 1.25 s.
pub const FOLLOW_POLL: Duration = Duration::from_millis(250);

/// What the viewer side sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ViewSent {
    /// Cycles sent.
    pub cycles: u64,
    /// Rows sent on the `cycle` timeline, all entities together.
    pub rows: u64,
    /// Sends that carried new cycles (more than one: the session was followed as it recorded).
    pub parts: u64,
}

/// What the viewer side needs from the daemon to read a session.
pub struct ViewContext<'a> {
    /// The runtime, for the store's async calls from a blocking thread.
    pub handle: &'a Handle,
    /// The store.
    pub store: &'a Store,
    /// True once the session will get no more cycles or flaws (its live task has ended and
    /// stored everything); checked before each read, so the read after a `true` is complete.
    pub finished: &'a (dyn Fn() -> bool + Sync),
    /// True when the stream should end early (daemon shutting down, stream cancelled).
    pub stop: &'a AtomicBool,
    /// Runs after every part with the running totals.
    pub progress: &'a (dyn Fn(ViewSent) + Sync),
}

/// Turns stored sessions into rerun recordings. Both calls block; the daemon runs them on
/// blocking threads.
pub trait SessionViewer: Send + Sync + std::fmt::Debug {
    /// Writes session `id`, as it is stored now, as an `.rrd` file at `out`.
    fn write_rrd(
        &self,
        ctx: &ViewContext<'_>,
        id: SessionId,
        out: &Path,
    ) -> Result<ViewSent, ViewerFailure>;

    /// Streams session `id` to the viewer at `url`, following it until it is finished.
    fn stream(
        &self,
        ctx: &ViewContext<'_>,
        id: SessionId,
        url: &str,
    ) -> Result<ViewSent, ViewerFailure>;
}

/// Why the viewer side failed, in words for the client (unknown sessions are
/// [`ViewerFailure::NotFound`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewerFailure {
    /// No such session.
    #[error("unknown session {0}")]
    NotFound(SessionId),
    /// The session could not be read or sent.
    #[error("{0}")]
    Failed(String),
}

impl From<ViewerFailure> for AppError {
    fn from(e: ViewerFailure) -> Self {
        match e {
            ViewerFailure::NotFound(id) => AppError::NotFound(format!("session {id}")),
            ViewerFailure::Failed(m) => AppError::Unprocessable(m),
        }
    }
}

/// Where a stream stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StreamState {
    /// Sending (following a live session, or sending a stored one).
    Streaming,
    /// Everything was sent.
    Done,
    /// Stopped before the end (the daemon stopped).
    Stopped,
    /// It failed; `error` says why.
    Failed,
}

/// A stream to a viewer, as `GET /api/viewer/streams` shows it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct StreamInfo {
    /// The stream's number (per daemon run).
    pub stream_id: u64,
    /// The session streamed.
    pub session_id: SessionId,
    /// The viewer's URL.
    pub url: String,
    /// Where it stands.
    pub state: StreamState,
    /// What was sent so far.
    pub sent: ViewSent,
    /// Why it failed.
    pub error: Option<String>,
    /// When it started, Unix ms.
    pub started_at_ms: i64,
}

/// The daemon's streams to viewers (kept for the daemon's lifetime, newest last).
#[derive(Debug, Default)]
pub struct ViewStreams {
    next: AtomicU64,
    streams: Mutex<BTreeMap<u64, StreamInfo>>,
}

impl ViewStreams {
    /// Registers a new stream and returns its number.
    pub fn open(&self, session_id: SessionId, url: &str) -> u64 {
        let stream_id = self.next.fetch_add(1, Ordering::Relaxed) + 1;
        let info = StreamInfo {
            stream_id,
            session_id,
            url: url.to_string(),
            state: StreamState::Streaming,
            sent: ViewSent::default(),
            error: None,
            started_at_ms: touchline_store::time::now_ms(),
        };
        if let Ok(mut m) = self.streams.lock() {
            m.insert(stream_id, info);
        }
        stream_id
    }

    /// Updates a stream's totals.
    pub fn progress(&self, stream_id: u64, sent: ViewSent) {
        self.update(stream_id, |s| s.sent = sent);
    }

    /// Ends a stream.
    pub fn end(&self, stream_id: u64, state: StreamState, error: Option<String>) {
        self.update(stream_id, |s| {
            s.state = state;
            s.error = error;
        });
    }

    fn update(&self, stream_id: u64, f: impl FnOnce(&mut StreamInfo)) {
        if let Ok(mut m) = self.streams.lock() {
            if let Some(s) = m.get_mut(&stream_id) {
                f(s);
            }
        }
    }

    /// Every stream of this run, oldest first.
    pub fn list(&self) -> Vec<StreamInfo> {
        self.streams
            .lock()
            .map(|m| m.values().cloned().collect())
            .unwrap_or_default()
    }

    /// One stream.
    pub fn get(&self, stream_id: u64) -> Option<StreamInfo> {
        self.streams
            .lock()
            .ok()
            .and_then(|m| m.get(&stream_id).cloned())
    }
}

/// Checks a viewer URL the way rerun's SDK expects it (`rerun://`, `rerun+http://` or
/// `rerun+https://`, path `/proxy`), so a typo is a 400 and not a failed stream.
pub fn check_viewer_url(url: &str) -> Result<(), AppError> {
    let rest = ["rerun://", "rerun+http://", "rerun+https://"]
        .iter()
        .find_map(|scheme| url.strip_prefix(scheme))
        .ok_or_else(|| {
            AppError::BadInput(format!(
                "viewer url `{url}`: expected rerun://, rerun+http:// or rerun+https://, e.g. {DEFAULT_VIEWER_URL}"
            ))
        })?;
    match rest.split_once('/') {
        Some((host, "proxy")) if !host.is_empty() => Ok(()),
        _ => Err(AppError::BadInput(format!(
            "viewer url `{url}`: expected HOST:PORT/proxy after the scheme, e.g. {DEFAULT_VIEWER_URL}"
        ))),
    }
}

/// How long [`viewer_reachable`] waits for the viewer to accept a connection.
pub const VIEWER_CONNECT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(3);

/// Whether something accepts TCP connections at the viewer URL's `HOST:PORT` (a checked URL,
/// [`check_viewer_url`]). rerun's SDK connects lazily and keeps retrying a viewer that is not
/// there, so a stream to nobody would stay `streaming` with nothing sent (and its sender
/// threads would hold up the daemon's exit); asked first, it fails at once, saying why.
pub fn viewer_reachable(url: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let host_port = ["rerun://", "rerun+http://", "rerun+https://"]
        .iter()
        .find_map(|scheme| url.strip_prefix(scheme))
        .and_then(|rest| rest.split_once('/'))
        .map(|(host, _)| host)
        .ok_or_else(|| format!("viewer url `{url}`: no HOST:PORT"))?;
    let addrs: Vec<std::net::SocketAddr> = host_port
        .to_socket_addrs()
        .map_err(|e| format!("no rerun viewer at {host_port}: cannot resolve it: {e}"))?
        .collect();
    let mut last = None;
    for addr in &addrs {
        match std::net::TcpStream::connect_timeout(addr, VIEWER_CONNECT_TIMEOUT) {
            Ok(_) => return Ok(()),
            Err(e) => last = Some(e),
        }
    }
    Err(match last {
        Some(e) => format!("no rerun viewer at {host_port}: {e}"),
        None => format!("no rerun viewer at {host_port}: it resolves to no address"),
    })
}

/// One stream to run: which session goes to which viewer, and where its progress is kept.
pub struct StreamJob {
    /// The viewer side.
    pub viewer: Arc<dyn SessionViewer>,
    /// The registry of streams.
    pub streams: Arc<ViewStreams>,
    /// This stream's number in `streams`.
    pub stream_id: u64,
    /// The session.
    pub session_id: SessionId,
    /// The viewer's URL.
    pub url: String,
}

impl StreamJob {
    /// Runs the stream to its end on the calling (blocking) thread.
    pub fn run(
        self,
        handle: &Handle,
        store: &Store,
        finished: &(dyn Fn() -> bool + Sync),
        stop: &AtomicBool,
    ) {
        let (streams, stream_id) = (&self.streams, self.stream_id);
        let progress = |sent: ViewSent| streams.progress(stream_id, sent);
        let ctx = ViewContext {
            handle,
            store,
            finished,
            stop,
            progress: &progress,
        };
        let (id, url) = (self.session_id, self.url.as_str());
        if let Err(why) = viewer_reachable(url) {
            tracing::warn!(session = %id, %url, error = %why, "stream to the viewer failed");
            streams.end(stream_id, StreamState::Failed, Some(why));
            return;
        }
        match self.viewer.stream(&ctx, id, url) {
            Ok(sent) => {
                streams.progress(stream_id, sent);
                let state = if stop.load(Ordering::Relaxed) && !finished() {
                    StreamState::Stopped
                } else {
                    StreamState::Done
                };
                tracing::info!(session = %id, %url, cycles = sent.cycles, parts = sent.parts, "stream to the viewer ended");
                streams.end(stream_id, state, None);
            }
            Err(e) => {
                tracing::warn!(session = %id, %url, error = %e, "stream to the viewer failed");
                streams.end(stream_id, StreamState::Failed, Some(e.to_string()));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_viewer_nobody_listens_for_is_unreachable_and_says_where() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        assert_eq!(viewer_reachable(&url), Ok(()));
        drop(listener);
        let why = viewer_reachable(&url).unwrap_err();
        assert!(
            why.starts_with(&format!("no rerun viewer at 127.0.0.1:{port}: ")),
            "{why}"
        );
    }

    #[test]
    fn check_viewer_urls() {
        for ok in [
            DEFAULT_VIEWER_URL,
            "rerun://10.0.0.2:9876/proxy",
            "rerun+https://viewer.example:443/proxy",
        ] {
            assert!(check_viewer_url(ok).is_ok(), "{ok}");
        }
        for (bad, says) in [
            ("http://127.0.0.1:9876/proxy", "expected rerun://"),
            ("rerun+http://127.0.0.1:9876", "expected HOST:PORT/proxy"),
            ("rerun+http:///proxy", "expected HOST:PORT/proxy"),
            ("rerun+http://h:1/other", "expected HOST:PORT/proxy"),
        ] {
            let e = check_viewer_url(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(says), "{bad}: {e}");
        }
    }
}
