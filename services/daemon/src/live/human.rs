//! Human sessions over WebSocket: the percept out at each cycle's start, one discrete action
//! in per cycle (applied the next cycle), recorded as kind `human`.

use super::*;

/// The query of `GET /api/live/human` (an unknown parameter is a 400, as docs/api.md says of
/// every query).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanQuery {
    /// The scenario (default `find-ball`).
    pub scenario: Option<String>,
    /// Seed of the first trial (default 1).
    pub seed: Option<u64>,
    /// Cycle length, ms (default from the config, 100).
    pub cycle_ms: Option<u32>,
    /// Trials before the session ends by itself (default from the config).
    pub episodes: Option<u32>,
    /// The API token, for browsers that cannot set a header on a WebSocket.
    pub token: Option<String>,
}

/// A validated human-session request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanPlan {
    /// The scenario.
    pub scenario: ScenarioKind,
    /// First seed.
    pub seed: u64,
    /// Cycle length.
    pub cycle: Duration,
    /// Trials.
    pub episodes: u32,
}

/// Checks a human-session request against the config (before the upgrade, so that a bad one
/// gets a plain 400).
pub fn human_plan(state: &AppState, q: &HumanQuery) -> Result<HumanPlan, AppError> {
    let h = &state.config.human;
    let scenario = parse_scenario(q.scenario.as_deref().unwrap_or("find-ball"))?;
    let cycle_ms = q.cycle_ms.unwrap_or(h.default_cycle_ms);
    if cycle_ms < h.min_cycle_ms || cycle_ms > h.max_cycle_ms {
        return Err(AppError::BadInput(format!(
            "cycle_ms {cycle_ms}: expected {}..={}",
            h.min_cycle_ms, h.max_cycle_ms
        )));
    }
    let episodes = q.episodes.unwrap_or(h.max_episodes);
    if episodes == 0 || episodes > h.max_episodes {
        return Err(AppError::BadInput(format!(
            "episodes {episodes}: expected 1..={}",
            h.max_episodes
        )));
    }
    Ok(HumanPlan {
        scenario,
        seed: q.seed.unwrap_or(1),
        cycle: Duration::from_millis(u64::from(cycle_ms)),
        episodes,
    })
}

/// What a client sends: one discrete action.
#[derive(Debug, Clone, Deserialize)]
struct ClientMessage {
    action: String,
}

/// Why the socket is closed, as the close frame says.
#[derive(Debug, Clone, PartialEq)]
struct CloseReason {
    code: u16,
    reason: String,
}

enum ToClient {
    /// A cycle's percept: starts the cycle's window.
    Percept(String),
    /// Anything else (an episode's end).
    Event(String),
}

enum WindowEnd {
    Action(Option<AgentAction>),
    Closed,
}

type ActionSlot = Arc<Mutex<Option<AgentAction>>>;

/// The human's policy: the action of the previous cycle's window, once.
struct HumanPolicy {
    slot: ActionSlot,
}

impl Policy for HumanPolicy {
    fn name(&self) -> String {
        "human".into()
    }
    fn decide(&mut self, _percept: &Percept) -> Decision {
        // The slot holds one key press: a panic elsewhere leaves it as valid as before.
        let action = self
            .slot
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take()
            .unwrap_or(AgentAction::None);
        Decision::plain(action)
    }
}

/// The human session's clock, on the playing thread: send the percept, wait for the window.
struct HumanPacer {
    session_id: SessionId,
    to_client: mpsc::Sender<ToClient>,
    windows: mpsc::Receiver<WindowEnd>,
    slot: ActionSlot,
}

fn percept_message(
    session_id: SessionId,
    cycle: u32,
    episode: u32,
    rec: &RunnerCycle<'_>,
) -> String {
    let mut attributes = serde_json::Map::new();
    let (see, sense_body, applied) = match rec.agent {
        Some(a) => {
            for (name, v) in NAMES.iter().zip(a.percept.attributes.values()) {
                attributes.insert((*name).to_string(), serde_json::json!(v));
            }
            (
                a.see_text.clone(),
                a.sense_body_text.clone(),
                Some(a.decision.action.label()),
            )
        }
        None => (None, None, None),
    };
    serde_json::json!({
        "type": "percept",
        "session_id": session_id,
        "cycle": cycle,
        "episode": episode,
        "time": rec.time,
        "play_mode": rec.play_mode.name(),
        "goals_for": rec.goals_for,
        "goals_against": rec.goals_against,
        "applied": applied,
        "attributes": attributes,
        "see": see,
        "sense_body": sense_body,
    })
    .to_string()
}

impl Pacer for HumanPacer {
    fn after_cycle(&mut self, cycle: u32, episode: u32, record: &RunnerCycle<'_>) -> Pace {
        let text = percept_message(self.session_id, cycle, episode, record);
        if self
            .to_client
            .blocking_send(ToClient::Percept(text))
            .is_err()
        {
            return Pace::Stop;
        }
        match self.windows.blocking_recv() {
            Some(WindowEnd::Action(a)) => {
                *self
                    .slot
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = a;
                Pace::Continue
            }
            Some(WindowEnd::Closed) | None => Pace::Stop,
        }
    }

    fn episode_end(&mut self, episode: u32, outcome: &EpisodeOutcome) {
        let text = serde_json::json!({
            "type": "episode_end",
            "episode": episode,
            "result": outcome.result.name(),
            "cycles": outcome.cycles,
            "goals_for": outcome.goals_for,
            "goals_against": outcome.goals_against,
        })
        .to_string();
        let _ = self.to_client.blocking_send(ToClient::Event(text));
    }
}

fn parse_client_message(text: &str) -> Result<AgentAction, String> {
    let msg: ClientMessage =
        serde_json::from_str(text).map_err(|e| format!("expected {{\"action\": ACTION}}: {e}"))?;
    msg.action.parse::<AgentAction>().map_err(|e| e.to_string())
}

/// Truncates a close reason to the 123 bytes a close frame allows.
fn close_text(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if out.len() + c.len_utf8() > 123 {
            break;
        }
        out.push(c);
    }
    out
}

/// How long a closing socket waits for the client's answer to its close frame.
const CLOSE_LINGER: Duration = Duration::from_secs(2);

async fn close(socket: &mut WebSocket, reason: &CloseReason) {
    let frame = CloseFrame {
        code: reason.code,
        reason: close_text(&reason.reason).into(),
    };
    let _ = socket.send(Message::Close(Some(frame))).await;
}

/// Runs one human session on an upgraded socket.
pub async fn human_session(
    mut socket: WebSocket,
    state: Arc<AppState>,
    plan: HumanPlan,
    slot: LiveSlot,
) {
    let mut meta = SessionMeta::new(SessionKind::Human, plan.scenario.name(), plan.seed);
    meta.policy = Some("human".into());
    meta.tags = vec!["live".into()];
    let recorder = match begin(state.registry.store(), meta, RecorderConfig::default()).await {
        Ok(r) => r,
        Err(e) => {
            tracing::error!(error = %e, "could not start recording a human session");
            close(
                &mut socket,
                &CloseReason {
                    code: 1011,
                    reason: "internal error: the session could not be recorded".into(),
                },
            )
            .await;
            return;
        }
    };
    let id = recorder.id();
    let cycle_ms = u32::try_from(plan.cycle.as_millis()).unwrap_or(u32::MAX);
    let info = LiveInfo {
        session_id: id,
        kind: SessionKind::Human,
        scenario: plan.scenario.name().to_string(),
        seed: plan.seed,
        episodes: plan.episodes,
        rule_set_version: None,
        cycle_ms: Some(cycle_ms),
        started_at_ms: now_ms(),
    };
    let stop = Arc::new(AtomicBool::new(false));
    state.live.insert(info, Arc::clone(&stop), slot);
    let hello = serde_json::json!({
        "type": "hello",
        "session_id": id,
        "scenario": plan.scenario.name(),
        "seed": plan.seed,
        "cycle_ms": cycle_ms,
        "episodes": plan.episodes,
        "actions": ["turn10", "turnminus10", "dash60", "dash99", "kick60", "kick99", "none"],
    })
    .to_string();
    let _ = socket.send(Message::Text(hello.into())).await;

    let (to_client_tx, mut to_client) = mpsc::channel::<ToClient>(4);
    let (windows_tx, windows_rx) = mpsc::channel::<WindowEnd>(1);
    let slot: ActionSlot = Arc::new(Mutex::new(None));
    let handle = tokio::runtime::Handle::current();
    let game_stop = Arc::clone(&stop);
    let game_slot = Arc::clone(&slot);
    let store = state.registry.store().clone();
    let mut game = tokio::task::spawn_blocking(move || {
        let mut policy = HumanPolicy {
            slot: game_slot.clone(),
        };
        let mut pacer = HumanPacer {
            session_id: id,
            to_client: to_client_tx,
            windows: windows_rx,
            slot: game_slot,
        };
        let plan = SessionPlan {
            scenario: plan.scenario,
            first_seed: plan.seed,
            episodes: plan.episodes,
            perception: PerceptionPath::Text,
        };
        let played = play_session(
            &handle,
            Some(recorder),
            None,
            &plan,
            &mut policy,
            Some(&mut pacer),
            &game_stop,
            &FlawConfig::default(),
        );
        if let Ok(p) = &played {
            if let Err(e) = save_flaws(&handle, &store, id, &p.flaws) {
                tracing::error!(session = %id, error = %e, "storing flaws failed");
            }
        }
        played
    });

    let h = state.config.human;
    let mut shutdown = state.shutdown.clone();
    let mut window_deadline: Option<tokio::time::Instant> = None;
    let mut pending: Option<AgentAction> = None;
    let mut received_in_window: u32 = 0;
    let mut game_result = None;
    let mut client_closed = false;
    let close_reason: Option<CloseReason> = loop {
        let deadline = window_deadline;
        tokio::select! {
            out = to_client.recv() => match out {
                Some(out) => {
                    let (is_percept, text) = match out {
                        ToClient::Percept(t) => (true, t),
                        ToClient::Event(t) => (false, t),
                    };
                    if socket.send(Message::Text(text.into())).await.is_err() {
                        break None;
                    }
                    if is_percept {
                        window_deadline = Some(tokio::time::Instant::now() + plan.cycle);
                        received_in_window = 0;
                    }
                }
                None => {
                    // The game ended by itself (all trials played).
                    break Some(CloseReason { code: 1000, reason: "session complete".into() });
                }
            },
            _ = async { match deadline { Some(d) => tokio::time::sleep_until(d).await, None => std::future::pending().await } } => {
                window_deadline = None;
                if windows_tx.send(WindowEnd::Action(pending.take())).await.is_err() {
                    break Some(CloseReason { code: 1000, reason: "session complete".into() });
                }
            },
            msg = socket.recv() => match msg {
                Some(Err(e)) if e.to_string().contains("too long") => {
                    break Some(CloseReason { code: 1009, reason: format!("message too large: at most {} bytes", h.max_message_bytes) });
                }
                Some(Err(e)) => {
                    // The peer broke the protocol (invalid UTF-8 in a text frame, a bad
                    // frame): say so with the close code for it rather than just hanging up.
                    let text = e.to_string();
                    let code = if text.contains("UTF-8") || text.contains("utf-8") { 1007 } else { 1002 };
                    break Some(CloseReason { code, reason: format!("protocol error: {text}") });
                }
                None => break None,
                Some(Ok(Message::Close(_))) => {
                    client_closed = true;
                    break None;
                }
                Some(Ok(Message::Text(text))) => {
                    received_in_window += 1;
                    if received_in_window > h.max_messages_per_cycle {
                        break Some(CloseReason { code: 1008, reason: format!("flood: more than {} messages in one cycle", h.max_messages_per_cycle) });
                    }
                    match parse_client_message(text.as_str()) {
                        Ok(a) => pending = Some(a),
                        Err(why) => break Some(CloseReason { code: 1007, reason: format!("bad message: {why}") }),
                    }
                }
                Some(Ok(Message::Binary(_))) => {
                    break Some(CloseReason { code: 1003, reason: "binary messages are not accepted: send JSON text".into() });
                }
                Some(Ok(_)) => {}
            },
            r = &mut game => {
                game_result = Some(r);
                break Some(CloseReason { code: 1000, reason: "session complete".into() });
            }
            _ = shutdown.changed() => {
                break Some(CloseReason { code: 1001, reason: "the daemon is shutting down".into() });
            }
        }
    };
    stop.store(true, Ordering::Relaxed);
    let _ = windows_tx.try_send(WindowEnd::Closed);
    drop(windows_tx);
    // Drain percepts so the playing thread never blocks on a full channel.
    let drain = async { while to_client.recv().await.is_some() {} };
    let result = match game_result {
        Some(r) => r,
        None => {
            let (r, _) = tokio::join!(&mut game, drain);
            r
        }
    };
    match result {
        Ok(Ok(played)) => {
            let bye = serde_json::json!({
                "type": "bye",
                "session_id": id,
                "cycles": played.cycles,
                "episodes": played.outcomes.len(),
                "flaws": played.flaws.len(),
                "reason": close_reason.as_ref().map(|c| c.reason.clone()).unwrap_or_else(|| "client left".into()),
            })
            .to_string();
            if close_reason.is_some() {
                let _ = socket.send(Message::Text(bye.into())).await;
            }
            tracing::info!(session = %id, cycles = played.cycles, "human session finished");
        }
        Ok(Err(e)) => tracing::error!(session = %id, error = %e, "human session failed"),
        Err(e) => tracing::error!(session = %id, error = %e, "human session panicked"),
    }
    // Recorded and its flaws stored: no longer live (a shutdown waiting for it may go on
    // while the socket says goodbye).
    state.live.remove(id);
    if let Some(reason) = &close_reason {
        if reason.code != 1000 {
            tracing::warn!(session = %id, code = reason.code, reason = %reason.reason, "closing a human session's socket");
        }
        close(&mut socket, reason).await;
        // Read on until the client answers the close (or briefly gives up): dropping the
        // socket while a flooding client still sends would reset the connection, and the
        // client would never read the close frame that says why.
        let _ = tokio::time::timeout(CLOSE_LINGER, async {
            while let Some(Ok(m)) = socket.recv().await {
                if matches!(m, Message::Close(_)) {
                    break;
                }
            }
        })
        .await;
    } else if client_closed {
        // The client closed first: answer its close frame, so it sees a clean close instead
        // of 1006 (tungstenite queued the answer; the next read on the socket sends it).
        let _ = tokio::time::timeout(CLOSE_LINGER, socket.recv()).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_messages() {
        assert_eq!(
            parse_client_message(r#"{"action":"dash60"}"#),
            Ok(AgentAction::Dash60)
        );
        assert_eq!(
            parse_client_message(r#"{"action":"kick99","cycle":12}"#),
            Ok(AgentAction::Kick99)
        );
        assert!(parse_client_message("dash60")
            .unwrap_err()
            .starts_with("expected {\"action\": ACTION}"));
        assert_eq!(
            parse_client_message(r#"{"action":"jump"}"#).unwrap_err(),
            "unknown action `jump`: expected one of turn10, turnminus10, dash60, dash99, kick60, kick99, none"
        );
        assert_eq!(close_text(&"x".repeat(200)).len(), 123);
    }

    fn info(id: i64) -> LiveInfo {
        LiveInfo {
            session_id: SessionId(id),
            kind: SessionKind::Agent,
            scenario: "match".into(),
            seed: 1,
            episodes: 1,
            rule_set_version: None,
            cycle_ms: None,
            started_at_ms: 0,
        }
    }

    #[test]
    fn concurrent_requests_never_get_more_slots_than_the_limit() {
        let live = Arc::new(LiveSessions::default());
        let max = 16;
        // 50 requests at once, each holding its slot while it "prepares".
        let barrier = Arc::new(std::sync::Barrier::new(50));
        let slots: Vec<Option<LiveSlot>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..50)
                .map(|_| {
                    let (live, barrier) = (Arc::clone(&live), Arc::clone(&barrier));
                    s.spawn(move || {
                        barrier.wait();
                        live.reserve(max).ok()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut granted: Vec<LiveSlot> = slots.into_iter().flatten().collect();
        assert_eq!(granted.len(), max);
        assert!(live.reserve(max).is_err());
        // A slot turned into a live session still counts; a dropped one frees its place.
        let first = granted.pop().unwrap();
        live.insert(info(1), Arc::new(AtomicBool::new(false)), first);
        assert_eq!(live.len(), 1);
        assert!(live.reserve(max).is_err());
        drop(granted.pop());
        let again = live.reserve(max).expect("a freed slot");
        drop(again);
        drop(granted);
        live.remove(SessionId(1));
        assert_eq!(live.reserved.load(Ordering::SeqCst), 0);
        assert!(live.is_empty());
    }
}
