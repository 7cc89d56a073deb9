//! The retrain job: build the data set from the selected sessions, learn PART rules, register
//! the new version, evaluate it on fixed seeds (and the champion on the same seeds), compare,
//! and promote only when better. Every stage is checkpointed in the job row, so a job whose
//! daemon died resumes where it stopped: training is skipped once the version is registered,
//! and evaluation episodes already stored are not played again. The evaluation's episodes go
//! through the catalogue's episode queue (`crate::worker`): the job's process plays them on
//! its own threads beside any `touchline worker` processes, and compares once all are in.

use crate::error::AppError;
use crate::evaluate::{compare, Comparison, Decision, EpisodeFigures, EpisodeTask, PlayConfig};
use crate::registry::{EvaluationId, JobId, NewEpisode, NewRuleSet, Registry, CHAMPION};
use crate::rules::PlayableRules;
use crate::settings::{EvaluationConfig, LearnerConfig, RetrainConfig};
use crate::worker::{
    owner_is_dead, run_pool, PoolOptions, PoolState, DEFAULT_LEASE_MS, DEFAULT_POLL_MS,
};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use tokio::runtime::Handle;
use touchline_agent::runner::PerceptionPath;
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::FlawConfig;
use touchline_learner::{
    cross_validate, learn, parse_arff, CvConfig, Dataset, PartOptions, Pruning, RuleSet,
};
use touchline_store::{RuleSetVersion, SessionFilter};

/// How far a retrain job got (stored as the job's checkpoint).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RetrainCheckpoint {
    /// The trained (or identical existing) version.
    pub version: Option<RuleSetVersion>,
    /// True when training produced rules identical to an existing version.
    pub reused_version: bool,
    /// Wall time of training, seconds.
    pub train_secs: Option<f64>,
    /// The evaluation under way.
    pub evaluation: Option<EvaluationId>,
    /// The champion it is compared with.
    pub baseline: Option<RuleSetVersion>,
}

/// What a retrain job produced (the job's result).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RetrainResult {
    /// The version trained.
    pub version: RuleSetVersion,
    /// True when its rules equal an existing version's.
    pub reused_version: bool,
    /// Instances trained on.
    pub instances: u64,
    /// Rules.
    pub rule_count: u32,
    /// Cross-validated accuracy.
    pub cv_accuracy: Option<f64>,
    /// The evaluation.
    pub evaluation: EvaluationId,
    /// The comparison with the champion.
    pub comparison: Comparison,
    /// True when the new version became the champion.
    pub promoted: bool,
    /// The champion after the job.
    pub champion: RuleSetVersion,
    /// Goals for over all the candidate's evaluation episodes, matches and trials (a
    /// dribble trial's goal counts 1); Table 3's figure is [`RetrainResult::match_goals_for`].
    pub goals_for: u64,
    /// Goals against over all the candidate's evaluation episodes.
    pub goals_against: u64,
    /// Goals for in the candidate's evaluation matches only (Table 3's "Goals scored").
    #[serde(default)]
    pub match_goals_for: u64,
    /// Goals against in its evaluation matches only (Table 3's "Goals against").
    #[serde(default)]
    pub match_goals_against: u64,
    /// Evaluation matches.
    #[serde(default)]
    pub matches: u64,
    /// Evaluation trials (`dribble-static`).
    #[serde(default)]
    pub trials: u64,
    /// Trials in which the flaw detectors found at least one flaw (Table 3's "Flawed trials"
    /// is `trials_with_flaw / trials`).
    #[serde(default)]
    pub trials_with_flaw: u64,
    /// The data set's lag (see `RetrainConfig::lag_cycles`).
    #[serde(default)]
    pub lag_cycles: u32,
    /// Whether the data set left out the cycles where the player cannot act.
    #[serde(default)]
    pub play_on_only: bool,
    /// Flaws over the candidate's episodes.
    pub flaws: u64,
    /// Cycles over the candidate's episodes.
    pub cycles: u64,
    /// Wall time of training, seconds.
    pub train_secs: f64,
    /// Wall time of the evaluation in this run, seconds.
    pub evaluate_secs: f64,
    /// Evaluation episodes played in this run (not reused).
    pub episodes_played: u64,
}

/// Table 3's figures over a rule set's evaluation episodes: goals from matches only, and the
/// trials with at least one flaw.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EvaluationTally {
    /// Goals for in matches.
    pub match_goals_for: u64,
    /// Goals against in matches.
    pub match_goals_against: u64,
    /// Matches.
    pub matches: u64,
    /// Trials.
    pub trials: u64,
    /// Trials with at least one flaw.
    pub trials_with_flaw: u64,
}

impl EvaluationTally {
    /// Adds one episode of `scenario`.
    pub fn add(&mut self, scenario: ScenarioKind, goals_for: u32, goals_against: u32, flaws: u32) {
        if scenario.is_trial() {
            self.trials += 1;
            self.trials_with_flaw += u64::from(flaws > 0);
        } else {
            self.matches += 1;
            self.match_goals_for += u64::from(goals_for);
            self.match_goals_against += u64::from(goals_against);
        }
    }

    /// Flawed trials as a share of trials (0 with no trials).
    pub fn flawed_trial_share(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.trials_with_flaw as f64 / self.trials as f64
        }
    }
}

/// What the job needs from the daemon.
pub struct JobContext<'a> {
    /// The registry.
    pub registry: &'a Registry,
    /// The runtime.
    pub handle: &'a Handle,
    /// The job.
    pub job: JobId,
    /// Set on cancel or shutdown.
    pub stop: &'a AtomicBool,
}

impl JobContext<'_> {
    fn progress(&self, fraction: f64, message: &str, checkpoint: Option<&RetrainCheckpoint>) {
        let cp = checkpoint.and_then(|c| serde_json::to_value(c).ok());
        if let Err(e) = self.handle.block_on(self.registry.job_progress(
            self.job,
            fraction,
            message,
            cp.as_ref(),
        )) {
            tracing::warn!(job = %self.job, error = %e, "could not record job progress");
        }
    }

    fn check_stop(&self) -> Result<(), AppError> {
        if self.stop.load(Ordering::Relaxed) {
            Err(AppError::Stopped(format!("job {} stopped", self.job)))
        } else {
            Ok(())
        }
    }
}

/// PART options from the registry's learner settings.
pub fn part_options(l: &LearnerConfig) -> PartOptions {
    PartOptions {
        min_obj: l.min_obj,
        pruning: Pruning::Pessimistic {
            confidence: l.confidence,
        },
        binary_splits: false,
    }
}

/// A trained rule set with its figures.
pub struct Trained {
    /// The rules.
    pub rules: RuleSet,
    /// Instances.
    pub instances: u64,
    /// CV accuracy, fraction.
    pub cv_accuracy: Option<f64>,
    /// The data set's fingerprint.
    pub fingerprint: String,
    /// Its sessions.
    pub sessions: Vec<touchline_store::SessionId>,
}

/// Builds the data set and trains (blocking).
pub fn train(
    registry: &Registry,
    handle: &Handle,
    config: &RetrainConfig,
) -> Result<Trained, AppError> {
    let filter = SessionFilter {
        kind: Some(config.session_kind.kind()),
        scenario: config.scenario.clone(),
        ..SessionFilter::default()
    };
    let dataset = handle.block_on(
        registry
            .store()
            .build_dataset(&filter, &config.dataset_options()),
    )?;
    if dataset.instances.len() < 10 {
        return Err(AppError::Unprocessable(format!(
            "only {} instances in {} {} session(s): record more sessions (or retrain on synthetic sessions with session_kind = \"synthetic\")",
            dataset.instances.len(),
            dataset.sessions.len(),
            config.session_kind.kind().as_str()
        )));
    }
    let data = parse_arff(&dataset.to_arff())
        .map_err(|e| AppError::Internal(format!("the data set's own ARFF does not parse: {e}")))?;
    let options = part_options(&config.learner);
    let folds = config.learner.cv_folds;
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let (rules, cv_accuracy) =
        learn_with_cv(&data, &options, folds, config.learner.cv_seed, threads)?;
    Ok(Trained {
        rules,
        instances: dataset.instances.len() as u64,
        cv_accuracy,
        fingerprint: dataset.fingerprint(),
        sessions: dataset.sessions,
    })
}

/// Learns the final rule set and cross-validates it on a pool of `threads` threads: the final
/// model and the `folds` folds are tasks of the pool, and each build splits its large nodes on
/// it too. The folds are drawn up front as Weka draws them and summed in fold order, so the
/// result does not depend on the number of threads.
pub fn learn_with_cv(
    data: &Dataset,
    options: &PartOptions,
    folds: u32,
    seed: i64,
    threads: usize,
) -> Result<(RuleSet, Option<f64>), AppError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| AppError::Internal(format!("starting the training threads: {e}")))?;
    let (rules, report) = pool.install(|| {
        rayon::join(
            || learn(data, options),
            || (folds >= 2).then(|| cross_validate(data, options, CvConfig { folds, seed })),
        )
    });
    let cv_accuracy = match report {
        None => None,
        Some(Ok(report)) => Some(report.accuracy_pct() / 100.0),
        Some(Err(e)) => {
            tracing::warn!(error = %e, "cross-validation skipped");
            None
        }
    };
    Ok((rules, cv_accuracy))
}

/// Loads a registered rule set for play.
pub fn load_rules(
    registry: &Registry,
    handle: &Handle,
    v: RuleSetVersion,
) -> Result<PlayableRules, AppError> {
    let (_, json) = handle.block_on(registry.rule_set_rules(v))?;
    let json = json.ok_or_else(|| {
        AppError::Unprocessable(format!(
            "rule set version {v} has no stored JSON, so it cannot be played"
        ))
    })?;
    let rules = RuleSet::from_json(&json)
        .map_err(|e| AppError::Internal(format!("rule set version {v}: {e}")))?;
    PlayableRules::new(rules)
        .map_err(|e| AppError::Unprocessable(format!("rule set version {v}: {e}")))
}

/// How a job's evaluation episodes are played, whoever plays them: the job's process or any
/// `touchline worker` (which reads the job's stored params), so that every worker plays an
/// episode alike. `threads` is 1: each worker thread plays one episode at a time.
pub fn evaluation_play_config(e: &EvaluationConfig) -> PlayConfig {
    PlayConfig {
        threads: 1,
        record: e.record,
        record_cycles: e.record_cycles,
        perception: PerceptionPath::Text,
        flaws: FlawConfig::default(),
    }
}

/// Runs (or resumes) a retrain job on a blocking thread.
pub fn run_retrain(
    ctx: &JobContext<'_>,
    config: &RetrainConfig,
    mut checkpoint: RetrainCheckpoint,
) -> Result<RetrainResult, AppError> {
    let registry = ctx.registry;
    let handle = ctx.handle;
    ctx.check_stop()?;
    // 1. Train and register, unless a previous run did.
    let version = match checkpoint.version {
        Some(v) => v,
        None => {
            ctx.progress(
                0.02,
                "building the data set and training",
                Some(&checkpoint),
            );
            let t0 = Instant::now();
            let trained = train(registry, handle, config)?;
            let (v, reused) = handle.block_on(registry.register(&NewRuleSet {
                content_hash: trained.rules.content_hash().0,
                learner_options:
                    serde_json::to_value(config.learner).unwrap_or(serde_json::Value::Null),
                dataset_fingerprint: trained.fingerprint.clone(),
                dataset_sessions: trained.sessions.clone(),
                instances: trained.instances,
                cv_accuracy: trained.cv_accuracy,
                rule_count: u32::try_from(trained.rules.rules.len()).unwrap_or(u32::MAX),
                rules_text: trained.rules.to_weka_text(),
                rules_json: trained.rules.to_json(),
                job_id: Some(ctx.job),
            }))?;
            checkpoint.reused_version = reused;
            checkpoint.version = Some(v);
            checkpoint.train_secs = Some(t0.elapsed().as_secs_f64());
            ctx.progress(0.2, &format!("trained version {v}"), Some(&checkpoint));
            v
        }
    };
    ctx.check_stop()?;
    // 2. The evaluation and its baseline.
    let champion = handle.block_on(registry.alias(CHAMPION))?;
    let baseline = match checkpoint.evaluation {
        Some(_) => checkpoint.baseline,
        None => champion.filter(|c| *c != version),
    };
    let evaluation = match checkpoint.evaluation {
        Some(e) => e,
        None => {
            let e =
                handle.block_on(registry.create_evaluation(version, baseline, Some(ctx.job)))?;
            checkpoint.evaluation = Some(e);
            checkpoint.baseline = baseline;
            ctx.progress(
                0.2,
                &format!("evaluating version {version}"),
                Some(&checkpoint),
            );
            e
        }
    };
    let episodes: Vec<(ScenarioKind, u64)> = config.evaluation.episodes();
    let mut players = vec![(version, load_rules(registry, handle, version)?)];
    if let Some(b) = baseline {
        players.push((b, load_rules(registry, handle, b)?));
    }
    // Episodes still to play: the candidate's not yet in this evaluation, the champion's not
    // stored anywhere (the simulation is deterministic, so a stored episode stands for it).
    let mut tasks = Vec::new();
    for (player, (v, _)) in players.iter().enumerate() {
        for (scenario, seed) in &episodes {
            let stored = handle.block_on(registry.match_for(*v, scenario.name(), *seed))?;
            let have = match (&stored, player) {
                (Some(m), 0) => m.evaluation_id == Some(evaluation) || checkpoint.reused_version,
                (Some(_), _) => true,
                (None, _) => false,
            };
            if !have {
                tasks.push(EpisodeTask {
                    player,
                    scenario: *scenario,
                    seed: *seed,
                });
            }
        }
    }
    // The episodes go to the catalogue's queue (a resumed job finds its own there and adds
    // nothing), and this process plays them as one evaluation worker among any others
    // (`touchline worker`), then waits until the last one is in: the comparison reads the
    // stored matches, whoever played them.
    let queued: Vec<NewEpisode> = tasks
        .iter()
        .map(|t| NewEpisode {
            rule_set_version: players[t.player].0,
            scenario: t.scenario,
            seed: t.seed,
        })
        .collect();
    handle.block_on(registry.enqueue_episodes(ctx.job, evaluation, &queued))?;
    // What this job's killed predecessor held is free at once, not when its leases run out.
    let freed = handle.block_on(registry.release_dead_claims(evaluation, &owner_is_dead))?;
    if freed > 0 {
        tracing::info!(job = %ctx.job, %evaluation, freed, "claims of a stopped process of this job given back");
    }
    let t_eval = Instant::now();
    let pool = PoolOptions {
        threads: config.evaluation.threads as usize,
        lease_ms: DEFAULT_LEASE_MS,
        poll_ms: DEFAULT_POLL_MS,
        evaluation: Some(evaluation),
    };
    let mut last_done = u64::MAX;
    let mut tick = |_: &PoolState| -> Result<bool, AppError> {
        handle.block_on(registry.fail_abandoned_episodes(evaluation))?;
        let c = handle.block_on(registry.episode_counts(evaluation))?;
        if c.done != last_done {
            last_done = c.done;
            let total = c.total().max(1);
            ctx.progress(
                0.2 + 0.78 * c.done as f64 / total as f64,
                &format!(
                    "evaluation {evaluation}: {} of {} episodes played",
                    c.done,
                    c.total()
                ),
                None,
            );
        }
        Ok(c.queued + c.claimed == 0)
    };
    run_pool(registry, handle, &pool, ctx.stop, &mut tick)?;
    ctx.check_stop()?;
    if let Some(f) = handle.block_on(registry.episode_failure(evaluation))? {
        return Err(AppError::Unprocessable(format!(
            "evaluation episode {} seed {} of version {} failed: {}",
            f.scenario,
            f.seed,
            f.rule_set_version,
            f.error.unwrap_or_default()
        )));
    }
    let evaluate_secs = t_eval.elapsed().as_secs_f64();
    // 3. Compare over the same episodes and decide.
    let mut cand = Vec::new();
    let mut champ = Vec::new();
    let (mut goals_for, mut goals_against, mut flaws, mut cycles) = (0u64, 0u64, 0u64, 0u64);
    let mut tally = EvaluationTally::default();
    for (scenario, seed) in &episodes {
        let m = handle
            .block_on(registry.match_for(version, scenario.name(), *seed))?
            .ok_or_else(|| {
                AppError::Internal(format!(
                    "episode {scenario} seed {seed} of version {version} is missing"
                ))
            })?;
        goals_for += u64::from(m.goals_for);
        goals_against += u64::from(m.goals_against);
        tally.add(*scenario, m.goals_for, m.goals_against, m.flaws);
        flaws += u64::from(m.flaws);
        cycles += u64::from(m.cycles);
        cand.push(EpisodeFigures::of(
            m.goals_for,
            m.goals_against,
            m.flaws,
            m.cycles,
        ));
        if let Some(b) = baseline {
            let c = handle
                .block_on(registry.match_for(b, scenario.name(), *seed))?
                .ok_or_else(|| {
                    AppError::Internal(format!(
                        "episode {scenario} seed {seed} of champion {b} is missing"
                    ))
                })?;
            champ.push(EpisodeFigures::of(
                c.goals_for,
                c.goals_against,
                c.flaws,
                c.cycles,
            ));
        }
    }
    let comparison = if baseline.is_none() && champion == Some(version) {
        let mut c = compare(&cand, None);
        c.decision = Decision::Keep;
        c.reason = format!("version {version} is already the champion");
        c
    } else {
        compare(&cand, baseline.map(|_| champ.as_slice()))
    };
    let promoted = comparison.decision == Decision::Promote;
    if promoted {
        handle.block_on(registry.set_alias(CHAMPION, version))?;
    }
    let summary = serde_json::to_value(&comparison).unwrap_or(serde_json::Value::Null);
    handle.block_on(registry.finish_evaluation(evaluation, "complete", Some(&summary)))?;
    let rs = handle.block_on(registry.rule_set(version))?;
    Ok(RetrainResult {
        version,
        reused_version: checkpoint.reused_version,
        instances: rs.instances,
        rule_count: rs.rule_count,
        cv_accuracy: rs.cv_accuracy,
        evaluation,
        comparison,
        promoted,
        champion: if promoted {
            version
        } else {
            champion.unwrap_or(version)
        },
        goals_for,
        goals_against,
        match_goals_for: tally.match_goals_for,
        match_goals_against: tally.match_goals_against,
        matches: tally.matches,
        trials: tally.trials,
        trials_with_flaw: tally.trials_with_flaw,
        lag_cycles: config.lag_cycles,
        play_on_only: config.play_on_only,
        flaws,
        cycles,
        train_secs: checkpoint.train_secs.unwrap_or(0.0),
        evaluate_secs,
        episodes_played: tasks.len() as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_come_from_matches_and_flawed_trials_are_a_share_of_trials() {
        let mut t = EvaluationTally::default();
        t.add(ScenarioKind::Match, 3, 5, 7);
        t.add(ScenarioKind::Match, 2, 0, 0);
        // Trials: a goal (not a match goal), flaws in two of four.
        t.add(ScenarioKind::DribbleStatic, 1, 0, 0);
        t.add(ScenarioKind::DribbleStatic, 1, 0, 4);
        t.add(ScenarioKind::DribbleStatic, 0, 0, 1);
        t.add(ScenarioKind::DribbleStatic, 0, 1, 0);
        assert_eq!(
            t,
            EvaluationTally {
                match_goals_for: 5,
                match_goals_against: 5,
                matches: 2,
                trials: 4,
                trials_with_flaw: 2,
            }
        );
        assert_eq!(t.flawed_trial_share(), 0.5);
        assert_eq!(EvaluationTally::default().flawed_trial_share(), 0.0);
    }

    #[test]
    fn old_job_results_without_the_table3_fields_still_read() {
        let old = serde_json::json!({
            "version": 3, "reused_version": false, "instances": 100, "rule_count": 4,
            "cv_accuracy": 0.9, "evaluation": 2,
            "comparison": serde_json::to_value(compare(&[], None)).unwrap_or_default(),
            "promoted": true, "champion": 3, "goals_for": 9, "goals_against": 1, "flaws": 0,
            "cycles": 10, "train_secs": 1.0, "evaluate_secs": 2.0, "episodes_played": 2,
        });
        let r: RetrainResult = match serde_json::from_value(old) {
            Ok(r) => r,
            Err(e) => panic!("{e}"),
        };
        assert_eq!((r.goals_for, r.match_goals_for, r.trials), (9, 0, 0));
    }
}
