//! A stored session as the viewer needs it: metadata, every whole cycle, episode ends, and
//! the flaw windows the catalogue holds for it.

use crate::ViewerError;
use std::path::Path;
use touchline_store::flaws::{for_each_session_item, SessionItem};
use touchline_store::schema::{CycleRecord, EpisodeEnd, SessionMetadata};
use touchline_store::{ReadMode, SessionId, Store};

/// One flaw window to annotate (a stored `flaws` row, without catalogue ids).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FlawWindow {
    /// The flaw kind (`kick-forever`, `turn-cycle`, ...).
    pub kind: String,
    /// First cycle of the window.
    pub first_cycle: u32,
    /// Last cycle of the window (inclusive).
    pub last_cycle: u32,
    /// `(rule_index, cycles it fired)` inside the window.
    pub rules: Vec<(u32, u32)>,
}

/// Everything drawn for one session.
#[derive(Debug, Clone)]
pub struct SessionView {
    /// The `/session` message.
    pub metadata: SessionMetadata,
    /// Every whole cycle, in file order.
    pub cycles: Vec<CycleRecord>,
    /// The `/episode` messages.
    pub episodes: Vec<EpisodeEnd>,
    /// Flaw windows to annotate.
    pub flaws: Vec<FlawWindow>,
    /// Why a tolerant read stopped early, if it did.
    pub stopped_early: Option<String>,
}

impl SessionView {
    /// Reads a session's MCAP file (`Strict` for complete sessions, `Tolerant` otherwise).
    pub fn read(path: &Path, mode: ReadMode) -> Result<SessionView, ViewerError> {
        let mut metadata = None;
        let mut cycles = Vec::new();
        let mut episodes = Vec::new();
        let summary = for_each_session_item(path, mode, |item| {
            match item {
                SessionItem::Metadata(m) => metadata = Some(m),
                SessionItem::Cycle(c) => cycles.push(c),
                SessionItem::EpisodeEnd(e) => episodes.push(e),
            }
            Ok(())
        })?;
        let metadata = metadata.ok_or_else(|| ViewerError::NoMetadata {
            path: path.to_path_buf(),
        })?;
        Ok(SessionView {
            metadata,
            cycles,
            episodes,
            flaws: Vec::new(),
            stopped_early: summary.stopped_early,
        })
    }

    /// Reads a catalogued session: its file (strictly when complete, tolerantly otherwise)
    /// and its stored flaw windows.
    pub async fn load(store: &Store, id: SessionId) -> Result<SessionView, ViewerError> {
        let row = store.session(id).await?;
        let flaws = store
            .flaws(id)
            .await?
            .into_iter()
            .map(|f| FlawWindow {
                kind: f.kind,
                first_cycle: f.first_cycle,
                last_cycle: f.last_cycle,
                rules: f
                    .rules
                    .iter()
                    .map(|r| (r.rule_index, r.fired_count))
                    .collect(),
            })
            .collect();
        let view = SessionView::read(&row.mcap_path, ReadMode::for_status(row.status))?;
        Ok(view.with_flaws(flaws))
    }

    /// The same view with these flaw windows.
    pub fn with_flaws(mut self, flaws: Vec<FlawWindow>) -> SessionView {
        self.flaws = flaws;
        self
    }
}
