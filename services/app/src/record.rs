//! Playing sessions on the embedded simulator and recording them: the agent runner's cycles
//! become the store's [`CycleRecord`]s, flaws are detected on the way, and an optional
//! [`Pacer`] (the human session's clock) runs after every cycle.
//!
//! Everything here runs on a blocking thread; the store's async calls (begin, end of episode,
//! finish) are driven through a runtime [`Handle`].

use crate::convert::{action_label, outcome_of, store_side, store_vec};
use crate::error::AppError;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use tokio::runtime::Handle;
use touchline_agent::action::Action as AgentAction;
use touchline_agent::action::Command;
use touchline_agent::attributes::{NAMES, TABLE2_COUNT};
use touchline_agent::policy::{Decision, Policy};
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord as RunnerCycle, EpisodeInfo,
    EpisodeOutcome, EpisodeSpec, PerceptionPath,
};
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::{Flaw, FlawConfig, FlawObserver};
use touchline_store::schema::{
    Action, ActionLabel, BallState, CycleRecord, Outcome, Percept, PlayEvent, PlayEventKind,
    PlayerState, RuleFired, Vec2, WorldState,
};
use touchline_store::{
    EpisodeSummary, Recorder, RecorderConfig, RuleSetVersion, SessionMeta, SessionRow, Store,
    StoreError,
};

/// What a pacer says after a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    /// Go on with the next cycle.
    Continue,
    /// Stop the session (the client left, or the daemon is stopping).
    Stop,
}

/// Runs after every recorded cycle, on the playing thread: the human session's clock.
pub trait Pacer: Send {
    /// Cycle `cycle` (the session's numbering) of episode `episode` was just recorded.
    fn after_cycle(&mut self, cycle: u32, episode: u32, record: &RunnerCycle<'_>) -> Pace;
    /// Episode `episode` ended.
    fn episode_end(&mut self, _episode: u32, _outcome: &EpisodeOutcome) {}
}

/// How a session is played.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionPlan {
    /// The scenario.
    pub scenario: ScenarioKind,
    /// Seed of the first episode; episode `k` uses `first_seed + k`.
    pub first_seed: u64,
    /// Episodes to play (a stop ends the session earlier).
    pub episodes: u32,
    /// Text (the real server's path) or structured perception.
    pub perception: PerceptionPath,
}

/// Begins recording a session (async; the caller then plays it on a blocking thread).
pub async fn begin(
    store: &Store,
    meta: SessionMeta,
    config: RecorderConfig,
) -> Result<Recorder, AppError> {
    Ok(store.begin_session_with(meta, config).await?)
}

/// What a played session produced.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayedSession {
    /// The stored session, when recorded.
    pub session: Option<SessionRow>,
    /// Every finished episode's outcome.
    pub outcomes: Vec<EpisodeOutcome>,
    /// Flaws found, cycles in the session's numbering.
    pub flaws: Vec<Flaw>,
    /// Cycles recorded.
    pub cycles: u64,
    /// True when a stop ended it before its planned episodes.
    pub stopped: bool,
}

/// The opponents of a scenario: none in `find-ball`, static players in `dribble-static`, the
/// zone team in `match`.
pub fn opponents_for(scenario: ScenarioKind) -> Option<Box<dyn touchline_agent::team::TeamPolicy>> {
    touchline_flaws::escape::scenario_opponents(scenario)
}

/// Converts one runner cycle into the store's record (`cycle` in the session's numbering).
pub fn to_store_record(
    cycle: u32,
    rec: &RunnerCycle<'_>,
    rule_set_version: Option<RuleSetVersion>,
    events: Vec<PlayEvent>,
) -> Option<CycleRecord> {
    let mut out = empty_record();
    fill_store_record(&mut out, cycle, rec, rule_set_version).then(|| {
        out.events = events;
        out
    })
}

/// A record to fill with [`fill_store_record`].
pub fn empty_record() -> CycleRecord {
    CycleRecord {
        cycle: 0,
        world: None,
        percept: Percept::default(),
        action: Action {
            cycle: 0,
            label: ActionLabel::None,
            command: String::new(),
        },
        rule: None,
        events: Vec::new(),
    }
}

/// Indices into [`NAMES`] of the Table 2 attributes and of the others, each in the order of
/// their names: the order of the store's attribute maps.
fn names_in_key_order() -> &'static [Vec<usize>; 2] {
    static ORDER: OnceLock<[Vec<usize>; 2]> = OnceLock::new();
    ORDER.get_or_init(|| {
        let split = TABLE2_COUNT.min(NAMES.len());
        let mut table2: Vec<usize> = (0..split).collect();
        let mut memory: Vec<usize> = (split..NAMES.len()).collect();
        table2.sort_by_key(|&i| NAMES[i]);
        memory.sort_by_key(|&i| NAMES[i]);
        [table2, memory]
    })
}

/// Sets `map` to the finite values among `values` at `order` (indices into [`NAMES`], in key
/// order), keyed by name. When the map already holds exactly those names (every cycle but the
/// first, unless a value turned non-finite) the values are overwritten in one ordered pass.
fn refill(map: &mut BTreeMap<String, f64>, order: &[usize], values: &[f64]) {
    let finite = |i: usize| values.get(i).copied().filter(|v| v.is_finite());
    let same_keys = map.len() == order.len()
        && order.iter().all(|&i| finite(i).is_some())
        && map
            .keys()
            .zip(order)
            .all(|(k, &i)| NAMES.get(i).is_some_and(|n| k == n));
    if same_keys {
        for (v, &i) in map.values_mut().zip(order) {
            *v = finite(i).unwrap_or(*v);
        }
        return;
    }
    map.retain(|k, _| order.iter().any(|&i| NAMES.get(i) == Some(&k.as_str())));
    for &i in order {
        let Some(name) = NAMES.get(i) else {
            continue;
        };
        match finite(i) {
            None => {
                map.remove(*name);
            }
            Some(value) => {
                if let Some(v) = map.get_mut(*name) {
                    *v = value;
                } else {
                    map.insert((*name).to_string(), value);
                }
            }
        }
    }
}

/// Overwrites `out` with one runner cycle (`cycle` in the session's numbering), reusing its
/// strings, lists and maps: a session records thousands of cycles of the same shape, and
/// allocating them afresh every cycle cost more than writing them. `out.events` is left for
/// the caller. False (and `out` unspecified) when the cycle has no agent.
pub fn fill_store_record(
    out: &mut CycleRecord,
    cycle: u32,
    rec: &RunnerCycle<'_>,
    rule_set_version: Option<RuleSetVersion>,
) -> bool {
    let Some(agent) = rec.agent else {
        return false;
    };
    let truth = rec.truth;
    out.cycle = cycle;
    let world = out.world.get_or_insert_with(|| WorldState {
        cycle,
        play_mode: String::new(),
        score_left: 0,
        score_right: 0,
        ball: BallState {
            pos_m: Vec2 { x: 0.0, y: 0.0 },
            vel_m_per_cycle: Vec2 { x: 0.0, y: 0.0 },
        },
        players: Vec::new(),
    });
    world.cycle = cycle;
    world.play_mode.clear();
    world.play_mode.push_str(&rec.play_mode.name());
    world.score_left = rec.goals_for;
    world.score_right = rec.goals_against;
    world.ball = BallState {
        pos_m: store_vec(truth.ball_pos),
        vel_m_per_cycle: store_vec(truth.ball_vel),
    };
    world.players.clear();
    world
        .players
        .extend(truth.players.iter().map(|p| PlayerState {
            side: store_side(p.side),
            unum: p.unum,
            goalie: p.goalie,
            pos_m: store_vec(p.pos),
            vel_m_per_cycle: store_vec(p.vel),
            body_dir_deg: p.body_deg,
            neck_dir_deg: p.neck_deg,
            stamina: p.stamina,
        }));
    let texts = agent.sense_body_text.iter().chain(agent.see_text.iter());
    fill_decision(
        out,
        cycle,
        texts,
        &agent.percept.attributes.values(),
        &agent.decision,
        agent.command.as_ref(),
        rule_set_version,
    );
    true
}

/// Overwrites the percept, action and rule of `out` with one decided cycle (`cycle` in the
/// session's numbering): the messages the player received, its attributes (finite values
/// only, Table 2 apart from the memory ones), the action, the command sent and the rule that
/// fired. Every recorder fills these through here, embedded or over UDP.
pub fn fill_decision<'t>(
    out: &mut CycleRecord,
    cycle: u32,
    texts: impl Iterator<Item = &'t String> + Clone,
    values: &[f64],
    decision: &Decision,
    command: Option<&Command>,
    rule_set_version: Option<RuleSetVersion>,
) {
    let percept = &mut out.percept;
    percept.cycle = cycle;
    percept.messages.truncate(texts.clone().count());
    for (i, text) in texts.enumerate() {
        match percept.messages.get_mut(i) {
            Some(m) => m.clone_from(text),
            None => percept.messages.push(text.clone()),
        }
    }
    let [table2, memory] = names_in_key_order();
    refill(&mut percept.attributes, table2, values);
    refill(&mut percept.memory, memory, values);
    out.action.cycle = cycle;
    out.action.label = action_label(decision.action);
    out.action.command.clear();
    if let Some(c) = command {
        // The bytes the network client sends: the protocol's formatter, not a second one.
        let _ = write!(
            out.action.command,
            "{}",
            touchline_agent::wire::to_player_command(c)
        );
    }
    let fired = match (rule_set_version, &decision.explanation) {
        (Some(v), Some(e)) => e.rule_index.map(|i| (v, i, &e.text)),
        _ => None,
    };
    match fired {
        Some((v, i, text)) => {
            let rule = out.rule.get_or_insert_with(|| RuleFired {
                cycle,
                rule_set_version: v,
                rule_index: 0,
                rule_text: String::new(),
            });
            rule.cycle = cycle;
            rule.rule_set_version = v;
            rule.rule_index = u32::try_from(i).unwrap_or(u32::MAX);
            rule.rule_text.clone_from(text);
        }
        None => out.rule = None,
    }
}

/// The runner observer that records, judges and paces one session.
struct SessionObserver<'a> {
    recorder: Option<Recorder>,
    handle: Handle,
    rule_set_version: Option<RuleSetVersion>,
    next_cycle: u32,
    episode: u32,
    episode_cycles: u32,
    last_mode: Option<String>,
    failed: Option<StoreError>,
    flaws: FlawObserver,
    found: Vec<Flaw>,
    pacer: Option<&'a mut dyn Pacer>,
    stop: &'a AtomicBool,
    stopped: bool,
    cycles: u64,
    /// The store record, refilled every cycle.
    scratch: CycleRecord,
}

impl CycleObserver for SessionObserver<'_> {
    fn episode_start(&mut self, _info: &EpisodeInfo) {
        self.episode_cycles = 0;
        self.last_mode = None;
    }

    fn cycle(&mut self, record: &RunnerCycle<'_>) {
        if self.stopped || self.stop.load(Ordering::Relaxed) {
            self.stopped = true;
            return;
        }
        let cycle = self.next_cycle;
        self.next_cycle += 1;
        self.episode_cycles += 1;
        self.cycles += 1;
        // The detectors see the session's cycle numbers, so flaw windows match the file.
        let renumbered = RunnerCycle {
            time: cycle,
            ..*record
        };
        self.flaws.cycle(&renumbered);
        if let Some(recorder) = self
            .recorder
            .as_mut()
            .filter(|r| !r.records_cycle_messages())
        {
            // A summary recording: the cycle is counted, nothing is converted or written.
            if record.agent.is_some() {
                if let Err(e) = recorder.count_cycle(cycle) {
                    tracing::error!(session = %recorder.id(), error = %e, "recording failed: the rest of the session is not recorded");
                    self.failed = Some(e);
                    self.recorder = None;
                }
            }
        } else if let Some(recorder) = self.recorder.as_mut() {
            let mode = record.play_mode.name();
            let out = &mut self.scratch;
            out.events.clear();
            if self.last_mode.as_deref() != Some(mode.as_str()) {
                out.events.push(PlayEvent {
                    cycle,
                    kind: PlayEventKind::PlayMode,
                    text: mode.clone(),
                });
                self.last_mode = Some(mode);
            }
            if fill_store_record(out, cycle, record, self.rule_set_version) {
                if let Err(e) = recorder.record_cycle(out) {
                    tracing::error!(session = %recorder.id(), error = %e, "recording failed: the rest of the session is not recorded");
                    self.failed = Some(e);
                    self.recorder = None;
                }
            }
        }
        if let Some(p) = self.pacer.as_deref_mut() {
            if p.after_cycle(cycle, self.episode, record) == Pace::Stop {
                self.stopped = true;
            }
        }
    }

    fn episode_end(&mut self, outcome: &EpisodeOutcome) {
        self.flaws.episode_end(outcome);
        self.found.extend(self.flaws.take_flaws());
        if let Some(p) = self.pacer.as_deref_mut() {
            p.episode_end(self.episode, outcome);
        }
        if self.episode_cycles > 0 {
            if let Some(recorder) = self.recorder.as_mut() {
                let summary = EpisodeSummary {
                    outcome: if self.stopped {
                        Outcome::Aborted
                    } else {
                        outcome_of(outcome)
                    },
                    goals_for: outcome.goals_for,
                    goals_against: outcome.goals_against,
                };
                if let Err(e) = self.handle.block_on(recorder.end_episode(summary)) {
                    tracing::error!(error = %e, "ending an episode failed: the rest of the session is not recorded");
                    self.failed = Some(e);
                    self.recorder = None;
                }
            }
        }
        self.episode += 1;
    }
}

/// A policy that answers `none` once the session is stopped, so that the runner finishes the
/// episode at full speed.
struct StoppablePolicy<'a> {
    inner: &'a mut dyn Policy,
    stop: &'a AtomicBool,
}

impl Policy for StoppablePolicy<'_> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn decide(
        &mut self,
        percept: &touchline_agent::world::Percept,
    ) -> touchline_agent::policy::Decision {
        if self.stop.load(Ordering::Relaxed) {
            return touchline_agent::policy::Decision::plain(AgentAction::None);
        }
        self.inner.decide(percept)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// Plays a session on a blocking thread, recording it into `recorder` when given (begun with
/// [`begin`]). `stop` ends it early (shutdown); a pacer that says [`Pace::Stop`] does too.
#[allow(clippy::too_many_arguments)]
pub fn play_session<'a>(
    handle: &Handle,
    recorder: Option<Recorder>,
    rule_set_version: Option<RuleSetVersion>,
    plan: &SessionPlan,
    policy: &mut dyn Policy,
    pacer: Option<&'a mut dyn Pacer>,
    stop: &'a AtomicBool,
    flaw_config: &FlawConfig,
) -> Result<PlayedSession, AppError> {
    // Our own stop flag, raised by the pacer's stop too, so the policy winds down either way.
    let local_stop = AtomicBool::new(false);
    let mut observer = SessionObserver {
        recorder,
        handle: handle.clone(),
        rule_set_version,
        next_cycle: 0,
        episode: 0,
        episode_cycles: 0,
        last_mode: None,
        failed: None,
        flaws: FlawObserver::new(flaw_config.clone(), rule_set_version.map_or(0, |v| v.0)),
        found: Vec::new(),
        pacer,
        stop,
        stopped: false,
        cycles: 0,
        scratch: empty_record(),
    };
    let mut outcomes = Vec::new();
    let mut run_error = None;
    for k in 0..plan.episodes {
        if observer.stopped || stop.load(Ordering::Relaxed) {
            observer.stopped = true;
            break;
        }
        let mut spec = EpisodeSpec::new(plan.scenario, plan.first_seed.wrapping_add(u64::from(k)));
        spec.perception = plan.perception;
        let mut opponents = opponents_for(plan.scenario);
        let mut wrapped = StoppablePolicy {
            inner: &mut *policy,
            stop: &local_stop,
        };
        let result = {
            struct Linked<'o, 'p> {
                inner: &'o mut SessionObserver<'p>,
                local_stop: &'o AtomicBool,
            }
            impl CycleObserver for Linked<'_, '_> {
                fn episode_start(&mut self, info: &EpisodeInfo) {
                    self.inner.episode_start(info);
                }
                fn cycle(&mut self, record: &RunnerCycle<'_>) {
                    self.inner.cycle(record);
                    if self.inner.stopped {
                        self.local_stop.store(true, Ordering::Relaxed);
                    }
                }
                fn episode_end(&mut self, outcome: &EpisodeOutcome) {
                    self.inner.episode_end(outcome);
                }
            }
            let mut linked = Linked {
                inner: &mut observer,
                local_stop: &local_stop,
            };
            run_episode(
                &spec,
                Controller::Agent(&mut wrapped),
                opponents
                    .as_mut()
                    .map(|o| o.as_mut() as &mut dyn touchline_agent::team::TeamPolicy),
                &mut linked,
            )
        };
        match result {
            Ok(outcome) => {
                if !observer.stopped {
                    outcomes.push(outcome);
                }
            }
            Err(e) => {
                run_error = Some(e);
                break;
            }
        }
    }
    let stopped = observer.stopped;
    let failed = observer.failed.take();
    let session = match observer.recorder.take() {
        None => None,
        Some(recorder) => {
            let outcome = if stopped || run_error.is_some() {
                Some(Outcome::Aborted)
            } else if outcomes.len() == 1 {
                outcomes.first().map(outcome_of)
            } else {
                None
            };
            Some(handle.block_on(recorder.finish(outcome))?)
        }
    };
    if let Some(e) = run_error {
        return Err(AppError::Internal(format!("simulation: {e}")));
    }
    if let Some(e) = failed {
        return Err(AppError::Store(e));
    }
    Ok(PlayedSession {
        session,
        outcomes,
        flaws: observer.found,
        cycles: observer.cycles,
        stopped,
    })
}

/// A stop flag shared between the daemon and a playing thread.
pub type StopFlag = Arc<AtomicBool>;

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
    use touchline_agent::team::StaticTeam;

    /// Refills one record every cycle and checks it against a fresh conversion and against
    /// the attribute values by name.
    struct Compare {
        reused: CycleRecord,
        checked: u32,
        min_stamina: f64,
    }

    impl CycleObserver for Compare {
        fn cycle(&mut self, rec: &RunnerCycle<'_>) {
            let version = Some(RuleSetVersion(7));
            if rec.time % 50 == 7 {
                // A map whose keys are not this cycle's: the refill must not trust it.
                let percept = &mut self.reused.percept;
                percept.attributes.insert("stale".into(), 1.0);
                percept.memory.pop_first();
            }
            let fresh = to_store_record(rec.time, rec, version, Vec::new());
            let filled = fill_store_record(&mut self.reused, rec.time, rec, version);
            assert_eq!(filled, fresh.is_some());
            let (Some(fresh), Some(agent)) = (fresh, rec.agent) else {
                return;
            };
            assert_eq!(self.reused, fresh, "cycle {}", rec.time);
            let values = agent.percept.attributes.values();
            let by_name = |range: std::ops::Range<usize>| -> BTreeMap<String, f64> {
                range
                    .filter(|&i| values[i].is_finite())
                    .map(|i| (NAMES[i].to_string(), values[i]))
                    .collect()
            };
            assert_eq!(self.reused.percept.attributes, by_name(0..TABLE2_COUNT));
            assert_eq!(
                self.reused.percept.memory,
                by_name(TABLE2_COUNT..NAMES.len())
            );
            // The ground truth is the simulator's, stamina and neck included.
            let world = self.reused.world.as_ref().map(|w| w.players.as_slice());
            for (p, t) in world.unwrap_or_default().iter().zip(&rec.truth.players) {
                assert_eq!((p.stamina, p.neck_dir_deg), (t.stamina, t.neck_deg));
                assert!(p.stamina > 0.0, "player {} stamina {}", p.unum, p.stamina);
            }
            let me = world.and_then(|w| w.first()).map_or(0.0, |p| p.stamina);
            self.min_stamina = self.min_stamina.min(me);
            self.checked += 1;
        }
    }

    /// Keeps the attributes the agent decided on in every cycle whose action is not `none`.
    struct Capture(Vec<touchline_agent::attributes::Attributes>);

    impl Pacer for Capture {
        fn after_cycle(&mut self, _cycle: u32, _episode: u32, record: &RunnerCycle<'_>) -> Pace {
            if let Some(a) = record.agent {
                if a.decision.action != AgentAction::None {
                    self.0.push(a.percept.attributes);
                }
            }
            Pace::Continue
        }
    }

    /// A lost ball (never seen, recorded by the agent at 0 m, or remembered where it is not)
    /// reaches the learner 200 m behind the player, and the rule-set policy reads it there
    /// too: the data set's rows are the agent's `learner_values`, and a rule on
    /// `Distance_Ball` classifies both the same way.
    #[test]
    fn a_lost_ball_is_far_behind_in_the_data_set_and_for_the_rules_alike() {
        use crate::rules::PlayableRules;
        use touchline_agent::policy::RuleList;
        use touchline_store::dataset::DatasetOptions;
        let dir = tempfile::tempdir().unwrap();
        let rt = tokio::runtime::Runtime::new().unwrap();
        let store = rt.block_on(Store::open(dir.path())).unwrap();
        let mut capture = Capture(Vec::new());
        let stop = AtomicBool::new(false);
        // find-ball starts with the ball never seen; dribble-static's crowd loses it (now and then:
        // two sessions, so that it does not hang on one).
        let plays = [
            (ScenarioKind::FindBall, 1),
            (ScenarioKind::FindBall, 2),
            (ScenarioKind::DribbleStatic, 4),
            (ScenarioKind::DribbleStatic, 5),
        ];
        for (scenario, seed) in plays {
            let meta = SessionMeta::new(
                touchline_store::schema::SessionKind::Synthetic,
                scenario.to_string(),
                seed,
            );
            let recorder = rt
                .block_on(begin(&store, meta, RecorderConfig::default()))
                .unwrap();
            let plan = SessionPlan {
                scenario,
                first_seed: seed,
                episodes: 1,
                perception: PerceptionPath::Text,
            };
            let mut demo = Demonstrator::new(DemonstratorConfig::default());
            play_session(
                rt.handle(),
                Some(recorder),
                None,
                &plan,
                &mut demo,
                Some(&mut capture),
                &stop,
                &FlawConfig::default(),
            )
            .unwrap();
        }
        let options = DatasetOptions {
            play_on_only: false,
            ..DatasetOptions::default()
        };
        let dataset = rt
            .block_on(store.build_dataset(&Default::default(), &options))
            .unwrap();
        let data = touchline_learner::parse_arff(&dataset.to_arff()).unwrap();
        let attrs = &capture.0;
        assert_eq!(data.len(), attrs.len());
        let lost: Vec<usize> = (0..attrs.len()).filter(|&i| attrs[i].ball_lost()).collect();
        assert!(
            lost.iter().any(|&i| attrs[i].ball_never_seen()),
            "no cycle with a never-seen ball"
        );
        assert!(
            lost.iter().any(|&i| !attrs[i].ball_never_seen()),
            "no cycle with a remembered but lost ball"
        );
        // Equal to a few ulps (the JSON and ARFF readers may round the last digit differently).
        let same = |a: f64, b: f64| {
            (a - b).abs() <= 1e-12 * a.abs().max(1.0) || (a.is_nan() && b.is_nan())
        };
        for (i, a) in attrs.iter().enumerate() {
            let row = data.row(i);
            let want = a.learner_values();
            for (k, name) in NAMES[..TABLE2_COUNT].iter().enumerate() {
                assert!(
                    same(row[k], want[k]),
                    "row {i} {name}: {} vs {}",
                    row[k],
                    want[k]
                );
            }
        }
        // A rule on Distance_Ball, learned against the data set's header, fires the same for
        // a lost ball whether read from the ARFF row or played from the attributes.
        let text = "PART decision list\n------------------\n\nDistance_Ball <= 150: kick99 (10.0)\n\n: turn10 (3.0)\n\nNumber of Rules  : \t2\n";
        let set = touchline_learner::RuleSet::parse_weka(
            text,
            "touchline",
            data.attributes(),
            data.class_index(),
        )
        .unwrap();
        let playable = PlayableRules::new(set.clone()).unwrap();
        for &i in &lost {
            let from_arff = set.classify_values(&data.row(i));
            let played = playable.first_match(&attrs[i]).unwrap();
            assert_eq!(from_arff.map(|(_, rule)| rule), Some(played.index));
            assert_eq!(played.action, AgentAction::Turn10, "row {i}");
        }
    }

    #[test]
    fn a_refilled_record_equals_a_fresh_one_every_cycle() {
        let mut demo = Demonstrator::new(DemonstratorConfig::default());
        let mut opponents = StaticTeam::new(touchline_sim::Side::Right);
        let spec = EpisodeSpec {
            max_cycles: Some(300),
            ..EpisodeSpec::new(ScenarioKind::DribbleStatic, 3)
        };
        let mut compare = Compare {
            reused: empty_record(),
            checked: 0,
            min_stamina: f64::INFINITY,
        };
        let outcome = run_episode(
            &spec,
            Controller::Agent(&mut demo),
            Some(&mut opponents),
            &mut compare,
        );
        assert!(outcome.is_ok());
        assert!(compare.checked >= 100, "{} cycles checked", compare.checked);
        // The demonstrator dashes: its stamina falls below the 8000 it starts with.
        assert!(compare.min_stamina < 8000.0, "{}", compare.min_stamina);
    }
}
