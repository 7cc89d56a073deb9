//! Evaluation: playing a rule set's fixed-seed episodes on every core (one std thread per core
//! pulling episodes from a shared counter), and comparing a candidate with the champion by
//! paired differences with 95% Student-t confidence intervals.

use crate::error::AppError;
use crate::record::{begin, play_session, SessionPlan};
use crate::rules::PlayableRules;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use tokio::runtime::Handle;
use touchline_agent::policy::RuleSetPolicy;
use touchline_agent::runner::{EpisodeOutcome, PerceptionPath};
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::FlawConfig;
use touchline_store::schema::SessionKind;
use touchline_store::{RecorderConfig, RuleSetVersion, SessionId, SessionMeta, Store};

/// One evaluation episode to play.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeTask {
    /// The rule set that plays (an index into the rule sets handed to [`play_parallel`]).
    pub player: usize,
    /// The scenario.
    pub scenario: ScenarioKind,
    /// The seed.
    pub seed: u64,
}

/// One played evaluation episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeDone {
    /// What was played.
    pub task: EpisodeTask,
    /// How it ended.
    pub outcome: EpisodeOutcome,
    /// Flaws detected.
    pub flaws: u32,
    /// Cycles played.
    pub cycles: u64,
    /// The recorded session.
    pub session_id: Option<SessionId>,
}

/// How evaluation episodes are played.
#[derive(Debug, Clone)]
pub struct PlayConfig {
    /// Worker threads.
    pub threads: usize,
    /// Record each episode as an `agent` session.
    pub record: bool,
    /// Record every cycle's messages too, not only a summary (see
    /// [`touchline_store::RecorderConfig::cycle_messages`]).
    pub record_cycles: bool,
    /// Perception path (text: the real server's).
    pub perception: PerceptionPath,
    /// Flaw detector thresholds.
    pub flaws: FlawConfig,
}

/// Plays every task on `config.threads` threads; `on_done` runs on the worker thread as each
/// episode finishes (in completion order). Stops taking new tasks once `stop` is set, and
/// then returns [`AppError::Stopped`].
pub fn play_parallel(
    store: &Store,
    handle: &Handle,
    players: &[(RuleSetVersion, PlayableRules)],
    tasks: &[EpisodeTask],
    config: &PlayConfig,
    stop: &AtomicBool,
    on_done: &(dyn Fn(&EpisodeDone) -> Result<(), AppError> + Sync),
) -> Result<(), AppError> {
    for_each_parallel(tasks, config.threads, stop, &|&task| match play_one(
        store, handle, players, task, config, stop,
    )? {
        Some(done) => on_done(&done),
        None => Ok(()),
    })?;
    if stop.load(Ordering::Relaxed) {
        return Err(AppError::Stopped("evaluation stopped".into()));
    }
    Ok(())
}

/// Runs `work` on every task on `threads` worker threads, each taking the next task in order.
/// The first error stops every worker from taking another task and is returned; so does
/// `stop` once set (then the call returns `Ok`, and the caller says what stopping means).
pub fn for_each_parallel<T: Sync>(
    tasks: &[T],
    threads: usize,
    stop: &AtomicBool,
    work: &(dyn Fn(&T) -> Result<(), AppError> + Sync),
) -> Result<(), AppError> {
    let next = AtomicUsize::new(0);
    let first_error: Mutex<Option<AppError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, tasks.len().max(1)) {
            scope.spawn(|| loop {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                if first_error.lock().map(|e| e.is_some()).unwrap_or(true) {
                    return;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(task) = tasks.get(i) else {
                    return;
                };
                if let Err(e) = work(task) {
                    if let Ok(mut slot) = first_error.lock() {
                        slot.get_or_insert(e);
                    }
                    return;
                }
            });
        }
    });
    match first_error.into_inner() {
        Ok(None) => Ok(()),
        Ok(Some(e)) => Err(e),
        Err(_) => Err(AppError::Internal("an evaluation thread panicked".into())),
    }
}

/// Plays one task (recording it when `config.record`); `None` when `stop` cut it short.
/// `config.threads` is not used: the caller decides where it runs (a [`play_parallel`]
/// thread, or an evaluation worker's thread, `crate::worker`).
pub fn play_one(
    store: &Store,
    handle: &Handle,
    players: &[(RuleSetVersion, PlayableRules)],
    task: EpisodeTask,
    config: &PlayConfig,
    stop: &AtomicBool,
) -> Result<Option<EpisodeDone>, AppError> {
    let (version, rules) = players
        .get(task.player)
        .ok_or_else(|| AppError::Internal(format!("no player {}", task.player)))?;
    let mut policy = RuleSetPolicy::new(format!("rules:v{version}"), rules.clone());
    let recorder = if config.record {
        let mut meta = SessionMeta::new(SessionKind::Agent, task.scenario.name(), task.seed);
        meta.policy = Some(format!("rules:v{version}"));
        meta.rule_set_version = Some(*version);
        meta.tags = vec!["evaluation".into()];
        let recorder_config = RecorderConfig {
            // Evaluation sessions can be played again from their seed; a crash loses at most
            // the episode in progress, which the resumed job plays again.
            fsync_on_flush: false,
            flush_interval: std::time::Duration::from_secs(5),
            cycle_messages: config.record_cycles,
            ..RecorderConfig::default()
        };
        Some(handle.block_on(begin(store, meta, recorder_config))?)
    } else {
        None
    };
    let plan = SessionPlan {
        scenario: task.scenario,
        first_seed: task.seed,
        episodes: 1,
        perception: config.perception,
    };
    let played = play_session(
        handle,
        recorder,
        Some(*version),
        &plan,
        &mut policy,
        None,
        stop,
        &config.flaws,
    )?;
    if played.stopped {
        return Ok(None);
    }
    let Some(outcome) = played.outcomes.first().copied() else {
        return Ok(None);
    };
    if let Some(session) = &played.session {
        crate::flawstore::save_flaws(handle, store, session.id, &played.flaws)?;
    }
    Ok(Some(EpisodeDone {
        task,
        outcome,
        flaws: u32::try_from(played.flaws.len()).unwrap_or(u32::MAX),
        cycles: played.cycles,
        session_id: played.session.map(|s| s.id),
    }))
}

/// A mean with its 95% confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Sample size.
    pub n: usize,
    /// Sample mean.
    pub mean: f64,
    /// Lower end of the 95% interval (unbounded for one value: `null` in JSON, which has no
    /// infinities).
    #[serde(deserialize_with = "unbounded_below")]
    pub low: f64,
    /// Upper end (likewise).
    #[serde(deserialize_with = "unbounded_above")]
    pub high: f64,
}

/// An interval end written as `null` (serde_json's infinity) reads back unbounded, so that a
/// one-episode evaluation's result reads as it was stored.
fn unbounded_below<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
}

fn unbounded_above<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// Two-sided 97.5% quantiles of Student's t for 1..=30 degrees of freedom.
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

fn t_quantile(df: usize) -> f64 {
    match df {
        0 => f64::INFINITY,
        1..=30 => T_975[df - 1],
        31..=40 => 2.021,
        41..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

/// The mean of `values` with its 95% t interval (an infinite interval for one value).
pub fn mean_interval(values: &[f64]) -> Interval {
    let n = values.len();
    if n == 0 {
        return Interval {
            n,
            mean: 0.0,
            low: 0.0,
            high: 0.0,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Interval {
            n,
            mean,
            low: f64::NEG_INFINITY,
            high: f64::INFINITY,
        };
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t_quantile(n - 1) * (var / n as f64).sqrt();
    Interval {
        n,
        mean,
        low: mean - half,
        high: mean + half,
    }
}

/// One episode's figures as the comparison uses them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeFigures {
    /// Goals for minus goals against.
    pub goal_diff: f64,
    /// Flaws per 1,000 cycles.
    pub flaws_per_1000_cycles: f64,
}

impl EpisodeFigures {
    /// The figures of a stored match.
    pub fn of(goals_for: u32, goals_against: u32, flaws: u32, cycles: u32) -> EpisodeFigures {
        EpisodeFigures {
            goal_diff: f64::from(goals_for) - f64::from(goals_against),
            flaws_per_1000_cycles: if cycles == 0 {
                0.0
            } else {
                1000.0 * f64::from(flaws) / f64::from(cycles)
            },
        }
    }
}

/// What the comparison decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// The candidate becomes the champion.
    Promote,
    /// The champion stays.
    Keep,
}

/// A candidate against the champion over the same episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Episodes compared.
    pub episodes: usize,
    /// The candidate's mean goal difference per episode.
    pub candidate_goal_diff: Interval,
    /// The candidate's flaws per 1,000 cycles (mean over episodes).
    pub candidate_flaw_rate: Interval,
    /// The champion's, when there is one.
    pub champion_goal_diff: Option<Interval>,
    /// The champion's flaw rate.
    pub champion_flaw_rate: Option<Interval>,
    /// Candidate minus champion, paired by episode.
    pub delta_goal_diff: Option<Interval>,
    /// Candidate minus champion flaw rate, paired by episode.
    pub delta_flaw_rate: Option<Interval>,
    /// The decision.
    pub decision: Decision,
    /// Why, in words.
    pub reason: String,
}

/// Compares paired figures (`champion[i]` is the same episode as `candidate[i]`).
///
/// The rule: with no champion, promote. Otherwise promote when the goal-difference gain's
/// interval lies above zero, or when it contains zero and the flaw-rate change's interval lies
/// below zero (as good at scoring, fewer flaws). Anything else keeps the champion.
pub fn compare(candidate: &[EpisodeFigures], champion: Option<&[EpisodeFigures]>) -> Comparison {
    let gd =
        |f: &[EpisodeFigures]| mean_interval(&f.iter().map(|e| e.goal_diff).collect::<Vec<_>>());
    let fr = |f: &[EpisodeFigures]| {
        mean_interval(
            &f.iter()
                .map(|e| e.flaws_per_1000_cycles)
                .collect::<Vec<_>>(),
        )
    };
    let candidate_goal_diff = gd(candidate);
    let candidate_flaw_rate = fr(candidate);
    let Some(champ) = champion else {
        return Comparison {
            episodes: candidate.len(),
            candidate_goal_diff,
            candidate_flaw_rate,
            champion_goal_diff: None,
            champion_flaw_rate: None,
            delta_goal_diff: None,
            delta_flaw_rate: None,
            decision: Decision::Promote,
            reason: "there is no champion yet".into(),
        };
    };
    let n = candidate.len().min(champ.len());
    let dg: Vec<f64> = (0..n)
        .map(|i| candidate[i].goal_diff - champ[i].goal_diff)
        .collect();
    let df: Vec<f64> = (0..n)
        .map(|i| candidate[i].flaws_per_1000_cycles - champ[i].flaws_per_1000_cycles)
        .collect();
    let (dg, df) = (mean_interval(&dg), mean_interval(&df));
    let (decision, reason) = if n >= 2 && dg.low > 0.0 {
        (
            Decision::Promote,
            format!(
                "goal difference better by {:.3} (95% CI {:.3} to {:.3})",
                dg.mean, dg.low, dg.high
            ),
        )
    } else if n >= 2 && dg.high >= 0.0 && df.high < 0.0 {
        (
            Decision::Promote,
            format!(
                "goal difference not worse (change {:.3}, 95% CI {:.3} to {:.3}) and {:.3} fewer flaws per 1000 cycles (95% CI {:.3} to {:.3})",
                dg.mean, dg.low, dg.high, -df.mean, -df.high, -df.low
            ),
        )
    } else {
        (
            Decision::Keep,
            format!(
                "not better than the champion: goal difference change {:.3} (95% CI {:.3} to {:.3}), flaw rate change {:.3} (95% CI {:.3} to {:.3})",
                dg.mean, dg.low, dg.high, df.mean, df.low, df.high
            ),
        )
    };
    Comparison {
        episodes: n,
        candidate_goal_diff,
        candidate_flaw_rate,
        champion_goal_diff: Some(gd(champ)),
        champion_flaw_rate: Some(fr(champ)),
        delta_goal_diff: Some(dg),
        delta_flaw_rate: Some(df),
        decision,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_interval(values: &[f64], mean: f64, half: f64) {
        let i = mean_interval(values);
        assert!((i.mean - mean).abs() < 1e-12, "{i:?}");
        assert!((i.high - i.mean - half).abs() < 1e-9, "{i:?}");
        assert!((i.mean - i.low - half).abs() < 1e-9, "{i:?}");
    }

    fn figs(gd: &[f64], fr: &[f64]) -> Vec<EpisodeFigures> {
        gd.iter()
            .zip(fr)
            .map(|(g, f)| EpisodeFigures {
                goal_diff: *g,
                flaws_per_1000_cycles: *f,
            })
            .collect()
    }

    #[test]
    fn intervals() {
        // n = 4, mean 2.5, s = sqrt(5/3), t(3) = 3.182: half = 3.182 * sqrt(5/12).
        check_interval(&[1.0, 2.0, 3.0, 4.0], 2.5, 3.182 * (5.0f64 / 12.0).sqrt());
        check_interval(&[2.0, 2.0, 2.0], 2.0, 0.0);
        assert_eq!(mean_interval(&[5.0]).high, f64::INFINITY);
    }

    #[test]
    fn a_one_episode_comparison_reads_back_as_stored() {
        // JSON has no infinities: the unbounded ends of one value's interval are `null`.
        let c = compare(&figs(&[-1.0], &[0.5]), None);
        let text = serde_json::to_string(&c).unwrap_or_default();
        assert!(text.contains(r#""low":null"#), "{text}");
        let back: Comparison =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
        assert_eq!(back, c);
        assert_eq!(
            (back.candidate_goal_diff.low, back.candidate_goal_diff.high),
            (f64::NEG_INFINITY, f64::INFINITY)
        );
    }

    #[test]
    fn decisions() {
        let cand = figs(&[1.0, 2.0, 1.0, 2.0], &[0.0; 4]);
        assert_eq!(compare(&cand, None).decision, Decision::Promote);
        let champ = figs(&[0.0, 0.0, 0.0, 0.0], &[0.0; 4]);
        assert_eq!(compare(&cand, Some(&champ)).decision, Decision::Promote);
        assert_eq!(compare(&champ, Some(&cand)).decision, Decision::Keep);
        // Same goals, clearly fewer flaws.
        let a = figs(&[0.0; 4], &[1.0, 1.0, 1.2, 0.9]);
        let b = figs(&[0.0; 4], &[5.0, 5.0, 5.1, 4.9]);
        let c = compare(&a, Some(&b));
        assert_eq!(c.decision, Decision::Promote, "{}", c.reason);
        // Identical: keep.
        assert_eq!(compare(&b, Some(&b)).decision, Decision::Keep);
    }
}
