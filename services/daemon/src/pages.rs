//! The browser pages (`/play`, `/sessions`, `/rulesets`, `/stats`): the files of `viewer/web/`
//! compiled into the binary, and the few read-only JSON endpoints the pages need beyond
//! `docs/api.md` (scenario list and human-session limits, a session's recorded actions).

use crate::api::ApiError;
use crate::AppState;
use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;
use touchline_agent::runner::EpisodeSpec;
use touchline_agent::scenario::{ScenarioKind, OPPONENT_TEAM, STRIKER_TEAM};
use touchline_app::error::AppError;
use touchline_sim::landmarks::{PITCH_HALF_LENGTH_M, PITCH_HALF_WIDTH_M};
use touchline_sim::vision::VisionParams;
use touchline_sim::{PlayerType, ServerParams, ViewWidth};
use touchline_store::{read_percept_actions, ReadMode, SessionId};

/// A file served under `/` or `/web/`.
struct Asset {
    /// Name after `/web/` (or the page path without the slash).
    name: &'static str,
    /// `Content-Type` header value.
    content_type: &'static str,
    /// The file's text, compiled in.
    text: &'static str,
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";

/// The pages, by path without the leading slash.
const PAGES: &[Asset] = &[
    Asset {
        name: "play",
        content_type: HTML,
        text: include_str!("../../../viewer/web/play.html"),
    },
    Asset {
        name: "sessions",
        content_type: HTML,
        text: include_str!("../../../viewer/web/sessions.html"),
    },
    Asset {
        name: "rulesets",
        content_type: HTML,
        text: include_str!("../../../viewer/web/rulesets.html"),
    },
    Asset {
        name: "stats",
        content_type: HTML,
        text: include_str!("../../../viewer/web/stats.html"),
    },
];

/// Scripts and the style sheet, by file name under `/web/`.
const ASSETS: &[Asset] = &[
    Asset {
        name: "style.css",
        content_type: CSS,
        text: include_str!("../../../viewer/web/style.css"),
    },
    Asset {
        name: "common.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/common.js"),
    },
    Asset {
        name: "percept.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/percept.js"),
    },
    Asset {
        name: "play.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/play.js"),
    },
    Asset {
        name: "sessions.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/sessions.js"),
    },
    Asset {
        name: "rulesets.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/rulesets.js"),
    },
    Asset {
        name: "stats.js",
        content_type: JS,
        text: include_str!("../../../viewer/web/stats.js"),
    },
];

type Shared = Arc<AppState>;

/// The routes of the pages and their read-only endpoints, to be merged into the API router
/// (they add no fallback, so the API's 404 answer stays the only one).
pub fn router(state: Shared) -> Router {
    Router::new()
        .route("/", get(|| async { Redirect::to("/play") }))
        .route("/play", get(|| async { page("play") }))
        .route("/sessions", get(|| async { page("sessions") }))
        .route("/rulesets", get(|| async { page("rulesets") }))
        .route("/stats", get(|| async { page("stats") }))
        .route("/web/{file}", get(asset))
        .route("/api/pages/play-config", get(play_config_handler))
        .route("/api/pages/sessions/{id}/actions", get(session_actions))
        .with_state(state)
}

fn serve(a: &Asset) -> Response {
    (
        [
            (header::CONTENT_TYPE, a.content_type),
            // The files change with the binary only; revalidating keeps a rebuilt daemon's
            // pages from mixing with a cached older script.
            (header::CACHE_CONTROL, "no-cache"),
        ],
        a.text,
    )
        .into_response()
}

fn page(name: &str) -> Response {
    match PAGES.iter().find(|a| a.name == name) {
        Some(a) => serve(a),
        None => ApiError::NotFound(format!("page `{name}`")).into_response(),
    }
}

async fn asset(Path(file): Path<String>) -> Response {
    match ASSETS.iter().find(|a| a.name == file) {
        Some(a) => serve(a),
        None => ApiError::NotFound(format!("file `/web/{file}`")).into_response(),
    }
}

/// One scenario the play page offers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ScenarioInfo {
    /// Its name (`find-ball`, ...).
    pub name: &'static str,
    /// A trial times out after this many cycles.
    pub max_cycles: u32,
}

/// What `/play` needs to set itself up.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PlayConfig {
    /// The scenarios a human session can play.
    pub scenarios: Vec<ScenarioInfo>,
    /// The controlled player's team name as `see` messages print it.
    pub own_team: &'static str,
    /// The opponents' team name as `see` messages print it.
    pub opponent_team: &'static str,
    /// Cycle length when none is chosen, ms.
    pub default_cycle_ms: u32,
    /// Shortest cycle allowed, ms.
    pub min_cycle_ms: u32,
    /// Longest cycle allowed, ms.
    pub max_cycle_ms: u32,
    /// Messages a client may send per cycle before the socket is closed.
    pub max_messages_per_cycle: u32,
    /// True when the WebSocket needs `?token=`.
    pub auth: bool,
    /// What the page needs to draw the percept as the server produced it.
    pub vision: VisionInfo,
}

/// Vision constants of the protocol human sessions play, for the probability circles.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct VisionInfo {
    /// Full cone width per `view_mode` width, degrees (`narrow`, `normal`, `wide`).
    pub cone_deg: BTreeMap<&'static str, f64>,
    /// Objects this close are sensed outside the cone (`(B)`, `(P)`), metres.
    pub visible_distance_m: f64,
    /// The log-distance quantisation step of ball and players (`quantize_step`): a printed
    /// distance `D` stands for true distances within about `D * exp(+-step/2)`.
    pub quantize_step: f64,
    /// The final rounding of printed ball and player distances, metres.
    pub print_step_m: f64,
    /// Directions are printed rounded to this, degrees.
    pub dir_step_deg: f64,
    /// Ball radius, metres.
    pub ball_radius_m: f64,
    /// Player radius, metres.
    pub player_radius_m: f64,
    /// Pitch length and width, metres.
    pub pitch_m: [f64; 2],
    /// Goal mouth width, metres.
    pub goal_width_m: f64,
}

fn vision_info() -> VisionInfo {
    let params = VisionParams::default();
    // Every scenario plays the same protocol; the first one's spec says which.
    let protocol = EpisodeSpec::new(ScenarioKind::FindBall, 1).protocol;
    let cone_deg = [
        ("narrow", ViewWidth::Narrow),
        ("normal", ViewWidth::Normal),
        ("wide", ViewWidth::Wide),
    ]
    .into_iter()
    .map(|(name, w)| (name, params.cone_width_rad(protocol, w).to_degrees()))
    .collect();
    let server = ServerParams::default();
    VisionInfo {
        cone_deg,
        visible_distance_m: params.visible_distance_m,
        quantize_step: params.quantize_step,
        print_step_m: 0.1,
        dir_step_deg: 1.0,
        ball_radius_m: server.ball_size,
        player_radius_m: PlayerType::default_type().player_size,
        pitch_m: [2.0 * PITCH_HALF_LENGTH_M, 2.0 * PITCH_HALF_WIDTH_M],
        goal_width_m: server.goal_width,
    }
}

/// The play page's settings, from the config and the agent crate's scenario list.
pub fn play_config(state: &AppState) -> PlayConfig {
    let h = &state.config.human;
    PlayConfig {
        scenarios: ScenarioKind::ALL
            .iter()
            .map(|s| ScenarioInfo {
                name: s.name(),
                max_cycles: s.max_cycles(),
            })
            .collect(),
        own_team: STRIKER_TEAM,
        opponent_team: OPPONENT_TEAM,
        default_cycle_ms: h.default_cycle_ms,
        min_cycle_ms: h.min_cycle_ms,
        max_cycle_ms: h.max_cycle_ms,
        max_messages_per_cycle: h.max_messages_per_cycle,
        auth: state.config.token.is_some(),
        vision: vision_info(),
    }
}

async fn play_config_handler(State(state): State<Shared>) -> Json<PlayConfig> {
    Json(play_config(&state))
}

/// One recorded non-`none` action.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RecordedAction {
    /// The session cycle it was recorded at.
    pub cycle: u32,
    /// Its label (`dash60`, ...).
    pub label: &'static str,
}

/// At most this many actions are listed (the counts cover every cycle).
pub const MAX_LISTED_ACTIONS: usize = 5000;

/// What a session's file says was done: every cycle's action label counted, and the cycles
/// with an action other than `none`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SessionActions {
    /// The session.
    pub session_id: SessionId,
    /// Cycles read (percept and action pairs).
    pub cycles: u64,
    /// Cycles per action label, `none` included.
    pub counts: BTreeMap<&'static str, u64>,
    /// The first [`MAX_LISTED_ACTIONS`] cycles whose action was not `none`, in cycle order.
    pub actions: Vec<RecordedAction>,
    /// True when `actions` was cut at [`MAX_LISTED_ACTIONS`].
    pub truncated: bool,
}

/// Counts the actions of a session's file (a recording one is read as far as it is flushed).
pub fn count_actions(
    id: SessionId,
    path: &std::path::Path,
    mode: ReadMode,
) -> Result<SessionActions, AppError> {
    let pairs = read_percept_actions(path, mode)?;
    let mut out = SessionActions {
        session_id: id,
        cycles: pairs.len() as u64,
        counts: BTreeMap::new(),
        actions: Vec::new(),
        truncated: false,
    };
    for p in &pairs {
        let label = p.action.label.as_str();
        *out.counts.entry(label).or_insert(0) += 1;
        if label != "none" {
            if out.actions.len() < MAX_LISTED_ACTIONS {
                out.actions.push(RecordedAction {
                    cycle: p.action.cycle,
                    label,
                });
            } else {
                out.truncated = true;
            }
        }
    }
    Ok(out)
}

async fn session_actions(
    State(state): State<Shared>,
    Path(id): Path<String>,
) -> Result<Json<SessionActions>, ApiError> {
    let id = match touchline_store::parse_positive(&id) {
        Some(v) => SessionId(v),
        None => {
            return Err(ApiError::BadRequest(format!(
                "session id `{id}`: expected a positive integer"
            )))
        }
    };
    let session = crate::api::session_with_file(&state, id).await?;
    let mode = ReadMode::for_status(session.status);
    let path = session.mcap_path.clone();
    let counted = tokio::task::spawn_blocking(move || count_actions(id, &path, mode))
        .await
        .map_err(|e| {
            tracing::error!(session = %id, error = %e, "counting actions panicked");
            ApiError::Internal
        })?
        .map_err(|e| crate::api::damaged_recording(id, &e))?;
    Ok(Json(counted))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_page_and_asset_is_compiled_in_and_names_its_scripts() {
        let names: Vec<&str> = PAGES.iter().map(|a| a.name).collect();
        assert_eq!(names, ["play", "sessions", "rulesets", "stats"]);
        for p in PAGES {
            assert!(p.text.starts_with("<!doctype html>"), "{}", p.name);
            // Every script a page loads is served.
            for src in p.text.split("src=\"/web/").skip(1) {
                let file = src.split('"').next().unwrap_or("");
                assert!(
                    ASSETS.iter().any(|a| a.name == file),
                    "{} loads /web/{file}, which is not served",
                    p.name
                );
            }
        }
        assert_eq!(
            ASSETS.iter().filter(|a| a.content_type == JS).count(),
            ASSETS.len() - 1
        );
    }
}
