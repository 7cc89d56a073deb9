//! Live sessions: agent sessions (a registered rule set plays a scenario on a blocking thread,
//! recorded as kind `agent`) and human sessions over WebSocket (percept out, one discrete action
//! in per cycle, recorded as kind `human`).
//!
//! Human timing: cycle `t`'s percept is sent when the cycle starts; the client's messages are
//! collected until the cycle's end (`cycle_ms` later); the last action received in that window
//! is the decision of cycle `t + 1`, so an action received during cycle `t` is applied at cycle
//! `t + 1` (sent to the simulator with cycle `t + 1`'s percept, recorded with it).
//!
//! `agent.rs` starts agent sessions, `human.rs` runs the WebSocket game; this file keeps the
//! list of running sessions and their slots.

use crate::AppState;
use axum::extract::ws::{CloseFrame, Message, WebSocket};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;
use touchline_agent::action::Action as AgentAction;
use touchline_agent::attributes::NAMES;
use touchline_agent::policy::{Decision, Policy, RuleSetPolicy};
use touchline_agent::runner::{CycleRecord as RunnerCycle, EpisodeOutcome, PerceptionPath};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::world::Percept;
use touchline_app::error::AppError;
use touchline_app::flawstore::save_flaws;
use touchline_app::record::{begin, play_session, Pace, Pacer, SessionPlan};
use touchline_app::registry::RuleSetRef;
use touchline_app::retrain::load_rules;
use touchline_flaws::FlawConfig;
use touchline_store::schema::SessionKind;
use touchline_store::time::now_ms;
use touchline_store::{RecorderConfig, RuleSetVersion, SessionId, SessionMeta};

mod agent;
mod human;

pub use agent::*;
pub use human::*;

/// What the API shows of a live session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveInfo {
    /// The recorded session.
    pub session_id: SessionId,
    /// `agent` or `human`.
    pub kind: SessionKind,
    /// The scenario.
    pub scenario: String,
    /// Seed of the first episode.
    pub seed: u64,
    /// Episodes planned.
    pub episodes: u32,
    /// The rule set (agent sessions).
    pub rule_set_version: Option<RuleSetVersion>,
    /// Cycle length (human sessions), ms.
    pub cycle_ms: Option<u32>,
    /// When it started, Unix ms.
    pub started_at_ms: i64,
}

struct LiveEntry {
    info: LiveInfo,
    stop: Arc<AtomicBool>,
    task: Option<JoinHandle<()>>,
}

/// The live sessions of the daemon.
#[derive(Default)]
pub struct LiveSessions {
    inner: Mutex<BTreeMap<SessionId, LiveEntry>>,
    /// Slots reserved by requests still preparing their session (loading rules, upgrading a
    /// WebSocket, creating the recording). Changed only while `inner` is locked, except by a
    /// dropped reservation, which only lowers it.
    reserved: Arc<AtomicUsize>,
    /// Woken whenever a session leaves the list (shutdown waits for the human sessions, whose
    /// socket handlers hold no task here).
    left: tokio::sync::Notify,
}

/// A slot among the daemon's live sessions, held from the capacity check until the session
/// joins the live list (`LiveSessions::insert`); dropped unused, it frees the slot.
#[derive(Debug)]
pub struct LiveSlot {
    reserved: Arc<AtomicUsize>,
    held: bool,
}

impl LiveSlot {
    fn release(&mut self) {
        if std::mem::take(&mut self.held) {
            self.reserved.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

impl Drop for LiveSlot {
    fn drop(&mut self) {
        self.release();
    }
}

impl LiveSessions {
    /// Reserves one of `max` slots, atomically with every other request: the live sessions and
    /// the reserved slots together never exceed `max`.
    pub fn reserve(&self, max: usize) -> Result<LiveSlot, AppError> {
        let m = self.map();
        if m.len() + self.reserved.load(Ordering::SeqCst) >= max {
            return Err(AppError::Unavailable(format!(
                "{max} live sessions are running already: try again when one ends"
            )));
        }
        self.reserved.fetch_add(1, Ordering::SeqCst);
        Ok(LiveSlot {
            reserved: Arc::clone(&self.reserved),
            held: true,
        })
    }

    /// The list, also after a thread panicked while holding it: each change to it is one
    /// insert or remove, so a panicking holder leaves a consistent list, and ignoring it would
    /// lose sessions that still run (nothing could stop them at shutdown).
    fn map(&self) -> std::sync::MutexGuard<'_, BTreeMap<SessionId, LiveEntry>> {
        self.inner
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The running sessions.
    pub fn list(&self) -> Vec<LiveInfo> {
        self.map().values().map(|e| e.info.clone()).collect()
    }

    /// True while session `id` runs (its flaws are stored before it stops being live).
    pub fn contains(&self, id: SessionId) -> bool {
        self.map().contains_key(&id)
    }

    /// How many are running.
    pub fn len(&self) -> usize {
        self.map().len()
    }

    /// True when none runs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn insert(&self, info: LiveInfo, stop: Arc<AtomicBool>, mut slot: LiveSlot) {
        let mut m = self.map();
        // The slot turns into the entry under the same lock: no request sees both or neither.
        slot.release();
        m.insert(
            info.session_id,
            LiveEntry {
                info,
                stop,
                task: None,
            },
        );
    }

    fn set_task(&self, id: SessionId, task: JoinHandle<()>) {
        if let Some(e) = self.map().get_mut(&id) {
            e.task = Some(task);
        }
    }

    fn remove(&self, id: SessionId) {
        self.map().remove(&id);
        self.left.notify_waiters();
    }

    /// Asks one session to stop; false when it is not live.
    pub fn stop(&self, id: SessionId) -> bool {
        match self.map().get(&id) {
            Some(e) => {
                e.stop.store(true, Ordering::Relaxed);
                true
            }
            None => false,
        }
    }

    /// Stops every session and waits (up to `grace`) for them to finish their files.
    pub async fn stop_all(&self, grace: Duration) {
        let tasks: Vec<JoinHandle<()>> = self
            .map()
            .values_mut()
            .filter_map(|e| {
                e.stop.store(true, Ordering::Relaxed);
                e.task.take()
            })
            .collect();
        let all = async {
            for t in tasks {
                let _ = t.await;
            }
            // Human sessions run in their socket's handler: they leave the list once their
            // recording is finished and their flaws stored.
            loop {
                let left = self.left.notified();
                if self.is_empty() {
                    break;
                }
                left.await;
            }
        };
        if tokio::time::timeout(grace, all).await.is_err() {
            tracing::warn!("live sessions did not finish in time: they will be found interrupted at the next start");
        }
    }
}

/// Refuses while shutting down, else reserves a live-session slot.
pub fn reserve_slot(state: &AppState) -> Result<LiveSlot, AppError> {
    if state.stopping.load(Ordering::Relaxed) {
        return Err(AppError::Unavailable("the daemon is shutting down".into()));
    }
    state
        .live
        .reserve(state.config.limits.max_live_sessions as usize)
}
