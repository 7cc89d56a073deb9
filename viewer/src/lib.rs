//! Turns a stored Touchline session into a rerun recording: the field and ground truth, the
//! controlled agent's vision cone and what it perceived (probability circles, ghosts), the
//! action and rule of each cycle, flaw windows, time series, and a default blueprint.
//!
//! The only crate that depends on `rerun`; its API speaks in Touchline types only, so the
//! `touchline` binary reaches rerun through [`export`] and never links it directly.
//!
//! ```text
//! SessionView::read(mcap) ──▶ recording::send_session ──▶ RecordingStream ──▶ .rrd | viewer
//!                                  (geometry, percept)        (+ blueprint)
//! ```

pub mod blueprint;
pub mod geometry;
pub mod percept;
pub mod recording;
pub mod session;

pub use recording::{paths, TIMELINE};
pub use session::{FlawWindow, SessionView};

use std::collections::BTreeMap;
use std::path::PathBuf;

/// The application id every Touchline recording uses (one blueprint for all of them).
pub const APPLICATION_ID: &str = "touchline";

/// Why a session could not be turned into a recording.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// The store could not read the session file.
    #[error(transparent)]
    Store(#[from] touchline_store::StoreError),
    /// The file has no `/session` message.
    #[error("session file {path}: no `/session` metadata message, expected one before any cycle")]
    NoMetadata {
        /// The file.
        path: PathBuf,
    },
    /// The rerun SDK refused data for an entity.
    #[error("rerun entity `{entity}`: {reason}")]
    Rerun {
        /// The entity path.
        entity: String,
        /// The SDK's message.
        reason: String,
    },
    /// The recording stream could not be created or flushed.
    #[error("rerun sink {target}: {reason}")]
    Sink {
        /// Where the recording was going.
        target: String,
        /// The SDK's message.
        reason: String,
    },
}

/// How the session is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewOptions {
    /// The controlled agent's team name as `see` messages show it; `None` learns which team
    /// is which from the ground truth.
    pub own_team: Option<String>,
    /// Ghosts fade from full to faint over this many cycles since they were last seen.
    pub ghost_fade_cycles: u32,
    /// Ghosts older than this many cycles are no longer drawn.
    pub ghost_max_age_cycles: u32,
    /// Length of the drawn cone's edges, metres (the server's is 125 m, beyond the pitch).
    pub cone_length_m: f64,
    /// Radius of the "felt" circle around the agent (`visible_distance`), metres.
    pub visible_distance_m: f64,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            own_team: None,
            ghost_fade_cycles: 100,
            ghost_max_age_cycles: 300,
            cone_length_m: 40.0,
            visible_distance_m: touchline_sim::vision::VisionParams::default().visible_distance_m,
        }
    }
}

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ViewerTarget {
    /// An `.rrd` file.
    File(PathBuf),
    /// A new viewer process (`rerun` on `PATH`), streamed to over gRPC.
    Spawn,
    /// A running viewer, e.g. `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
}

impl std::fmt::Display for ViewerTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ViewerTarget::File(path) => write!(f, "file {}", path.display()),
            ViewerTarget::Spawn => write!(f, "a spawned viewer"),
            ViewerTarget::Connect(url) => write!(f, "viewer at {url}"),
        }
    }
}

/// What an export sent.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ExportSummary {
    /// Cycles of the session.
    pub cycles: usize,
    /// Rows sent on the `cycle` timeline, by entity path (static data not counted).
    pub rows: BTreeMap<String, usize>,
}

fn sink_err(target: &ViewerTarget) -> impl Fn(String) -> ViewerError + '_ {
    move |reason| ViewerError::Sink {
        target: target.to_string(),
        reason,
    }
}

/// A recording stream for `view`'s session, with the default blueprint, going to `target`.
fn open_stream(
    view: &SessionView,
    target: &ViewerTarget,
) -> Result<rerun::RecordingStream, ViewerError> {
    let builder = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(format!("session-{}", view.metadata.session_id))
        .recording_name(format!(
            "session {} · {}",
            view.metadata.session_id, view.metadata.scenario
        ))
        .with_blueprint(blueprint::default_blueprint());
    match target {
        ViewerTarget::File(path) => builder.save(path),
        ViewerTarget::Spawn => builder.spawn(),
        ViewerTarget::Connect(url) => builder.connect_grpc_opts(url.clone()),
    }
    .map_err(|e| sink_err(target)(e.to_string()))
}

/// Sends `view` with the default blueprint to `target`, and waits until it is all out.
pub fn export(
    view: &SessionView,
    options: &ViewOptions,
    target: &ViewerTarget,
) -> Result<ExportSummary, ViewerError> {
    let rec = open_stream(view, target)?;
    let summary = recording::send_session(&rec, view, options)?;
    rec.flush_blocking()
        .map_err(|e| sink_err(target)(e.to_string()))?;
    Ok(summary)
}

/// One look at a session that may still be recording.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Every whole cycle readable now (and, once finished, the stored flaw windows).
    pub view: SessionView,
    /// The session is no longer recording: this look is the last.
    pub finished: bool,
}

/// What following a session sent.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct FollowSummary {
    /// Everything sent, over all parts.
    pub sent: ExportSummary,
    /// Parts that carried new cycles (more than one: the session was sent while it recorded).
    pub parts: usize,
}

/// Follows a session live: every `poll`, `look` reads what has been recorded so far, and the
/// cycles not yet sent go to `target`; ends after the look that says the session finished
/// (sending its flaw windows then), or when `stop` is set. `on_part` runs after each part
/// with new cycles (progress for whoever started the stream).
pub fn follow(
    target: &ViewerTarget,
    options: &ViewOptions,
    poll: std::time::Duration,
    stop: &std::sync::atomic::AtomicBool,
    mut look: impl FnMut() -> Result<Snapshot, ViewerError>,
    mut on_part: impl FnMut(&FollowSummary),
) -> Result<FollowSummary, ViewerError> {
    let mut snapshot = look()?;
    let rec = open_stream(&snapshot.view, target)?;
    let mut summary = FollowSummary::default();
    let mut last_sent: Option<u32> = None;
    let mut episodes_sent = 0;
    loop {
        let last = snapshot.view.cycles.last().map(|c| c.cycle);
        let part = recording::Part {
            after_cycle: last_sent,
            episodes_sent,
            flaws: snapshot.finished,
            // Nothing with cycles was sent yet: this is the stream's first part.
            statics: last_sent.is_none(),
        };
        if last != last_sent || snapshot.finished {
            let sent = recording::send_part(&rec, &snapshot.view, options, part)?;
            if sent.cycles > 0 {
                summary.parts += 1;
            }
            summary.sent.cycles += sent.cycles;
            for (path, rows) in sent.rows {
                *summary.sent.rows.entry(path).or_default() += rows;
            }
            rec.flush_blocking()
                .map_err(|e| sink_err(target)(e.to_string()))?;
            last_sent = last.or(last_sent);
            episodes_sent = snapshot.view.episodes.len();
            on_part(&summary);
        }
        if snapshot.finished || stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Ok(summary);
        }
        std::thread::sleep(poll);
        snapshot = look()?;
    }
}
