//! Agent sessions: a registered rule set plays a scenario on a blocking thread, recorded as
//! kind `agent`, with its flaws stored when it ends.

use super::*;

/// `POST /api/live/agent`: which rule set plays what.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSessionRequest {
    /// A version number or alias (default `champion`).
    #[serde(default)]
    pub rule_set: Option<String>,
    /// The scenario.
    pub scenario: String,
    /// Seed of the first episode (default 1).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Episodes (default 1, at most 100).
    #[serde(default)]
    pub episodes: Option<u32>,
}

pub(super) fn parse_scenario(s: &str) -> Result<ScenarioKind, AppError> {
    s.parse::<ScenarioKind>()
        .map_err(|e| AppError::BadInput(e.to_string()))
}

/// Starts an agent session; returns once it is recorded and running.
pub async fn start_agent(
    state: Arc<AppState>,
    req: AgentSessionRequest,
) -> Result<LiveInfo, AppError> {
    let scenario = parse_scenario(&req.scenario)?;
    let episodes = req.episodes.unwrap_or(1);
    if episodes == 0 || episodes > 100 {
        return Err(AppError::BadInput(format!(
            "episodes {episodes}: expected 1..=100"
        )));
    }
    let slot = reserve_slot(&state)?;
    let reference: RuleSetRef = req.rule_set.as_deref().unwrap_or("champion").parse()?;
    let version = state.registry.resolve(&reference).await?;
    let registry = state.registry.clone();
    let handle = tokio::runtime::Handle::current();
    let rules = tokio::task::spawn_blocking(move || load_rules(&registry, &handle, version))
        .await
        .map_err(|e| AppError::Internal(format!("loading rules: {e}")))??;
    let seed = req.seed.unwrap_or(1);
    let mut meta = SessionMeta::new(SessionKind::Agent, scenario.name(), seed);
    meta.policy = Some(format!("rules:v{version}"));
    meta.rule_set_version = Some(version);
    meta.tags = vec!["live".into()];
    let recorder = begin(state.registry.store(), meta, RecorderConfig::default()).await?;
    let id = recorder.id();
    let info = LiveInfo {
        session_id: id,
        kind: SessionKind::Agent,
        scenario: scenario.name().to_string(),
        seed,
        episodes,
        rule_set_version: Some(version),
        cycle_ms: None,
        started_at_ms: now_ms(),
    };
    let stop = Arc::new(AtomicBool::new(false));
    state.live.insert(info.clone(), Arc::clone(&stop), slot);
    let st = Arc::clone(&state);
    let handle = tokio::runtime::Handle::current();
    let task = tokio::task::spawn_blocking(move || {
        let mut policy = RuleSetPolicy::new(format!("rules:v{version}"), rules);
        let plan = SessionPlan {
            scenario,
            first_seed: seed,
            episodes,
            perception: PerceptionPath::Text,
        };
        let flaws = FlawConfig::default();
        match play_session(
            &handle,
            Some(recorder),
            Some(version),
            &plan,
            &mut policy,
            None,
            &stop,
            &flaws,
        ) {
            Ok(played) => {
                if let Err(e) = save_flaws(&handle, st.registry.store(), id, &played.flaws) {
                    tracing::error!(session = %id, error = %e, "storing flaws failed");
                }
                tracing::info!(session = %id, cycles = played.cycles, flaws = played.flaws.len(), "agent session finished");
            }
            Err(e) => tracing::error!(session = %id, error = %e, "agent session failed"),
        }
        st.live.remove(id);
    });
    // The task may already have finished (and removed the entry); then nothing waits for it.
    state.live.set_task(id, task);
    Ok(info)
}
