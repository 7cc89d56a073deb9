//! The retrain's settings as config files and job parameters write them: the learner's
//! options, the evaluation's episodes and the data set's session kind.

use serde::{Deserialize, Serialize};
use touchline_agent::scenario::ScenarioKind;
use touchline_store::schema::SessionKind;

/// A setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct InvalidSetting {
    /// The setting, as the config file spells it (`retrain.learner.confidence`).
    pub field: &'static str,
    /// What was expected.
    pub reason: String,
}

/// PART's options as the registry records them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnerConfig {
    /// `-M`: minimum instances per branch.
    pub min_obj: u32,
    /// `-C`: pruning confidence.
    pub confidence: f32,
    /// Cross-validation folds (0 skips cross-validation).
    pub cv_folds: u32,
    /// Cross-validation seed (Weka's `-s`).
    pub cv_seed: i64,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig {
            min_obj: 2,
            confidence: 0.25,
            cv_folds: 10,
            cv_seed: 1,
        }
    }
}

/// How candidate rule sets are evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Matches in `match` (6,000 cycles each), seeds `first_seed..`.
    pub matches: u32,
    /// Trials in `dribble-static`, seeds `first_seed..`.
    pub trials: u32,
    /// The first seed.
    pub first_seed: u64,
    /// Threads the job's own process plays its evaluation episodes on (the machine has two
    /// cores); 0 leaves every episode to `touchline worker` processes sharing the catalogue
    /// (the job then only queues them and waits).
    pub threads: u32,
    /// Record every evaluation episode as an `agent` session (needed for flaw counts).
    pub record: bool,
    /// Record each episode's every cycle too; by default an evaluation episode is recorded
    /// as a summary (its episodes, outcome and the flaws found live), since its cycles
    /// replay identically from its seed and writing them cost as much as playing.
    pub record_cycles: bool,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        EvaluationConfig {
            matches: 50,
            trials: 50,
            first_seed: 1,
            threads: 2,
            record: true,
            record_cycles: false,
        }
    }
}

impl EvaluationConfig {
    /// Every (scenario, seed) episode of an evaluation, in a fixed order.
    pub fn episodes(&self) -> Vec<(ScenarioKind, u64)> {
        let mut out = Vec::new();
        for k in 0..u64::from(self.matches) {
            out.push((ScenarioKind::Match, self.first_seed + k));
        }
        for k in 0..u64::from(self.trials) {
            out.push((ScenarioKind::DribbleStatic, self.first_seed + k));
        }
        out
    }
}

/// The retrain job's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetrainConfig {
    /// Which sessions make the data set (human by default).
    pub session_kind: SessionKindName,
    /// Only sessions of this scenario, when given.
    pub scenario: Option<String>,
    /// Pair each action with the percept this many cycles before it in its episode (the
    /// store's `DatasetOptions::lag_cycles`, `dataset build --lag`).
    pub lag_cycles: u32,
    /// Leave out the cycles where the player's commands cannot act (the store's
    /// `DatasetOptions::play_on_only`, `dataset build --play-on-only`).
    pub play_on_only: bool,
    /// The learner.
    pub learner: LearnerConfig,
    /// The evaluation.
    pub evaluation: EvaluationConfig,
}

/// The largest `lag_cycles` a retrain accepts (10 s of play).
pub const MAX_LAG_CYCLES: u32 = 100;

impl RetrainConfig {
    /// The data-set options of this retrain.
    pub fn dataset_options(&self) -> touchline_store::dataset::DatasetOptions {
        touchline_store::dataset::DatasetOptions {
            with_memory: false,
            lag_cycles: self.lag_cycles,
            play_on_only: self.play_on_only,
            ..touchline_store::dataset::DatasetOptions::default()
        }
    }
}

impl Default for RetrainConfig {
    fn default() -> Self {
        RetrainConfig {
            session_kind: SessionKindName::Human,
            scenario: None,
            lag_cycles: 0,
            play_on_only: true,
            learner: LearnerConfig::default(),
            evaluation: EvaluationConfig::default(),
        }
    }
}

/// A session kind as written in config files and job parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionKindName {
    /// `human`.
    Human,
    /// `agent`.
    Agent,
    /// `synthetic`.
    Synthetic,
}

impl SessionKindName {
    /// The store's kind.
    pub fn kind(self) -> SessionKind {
        match self {
            SessionKindName::Human => SessionKind::Human,
            SessionKindName::Agent => SessionKind::Agent,
            SessionKindName::Synthetic => SessionKind::Synthetic,
        }
    }
}

impl RetrainConfig {
    /// Checks the learner and evaluation ranges.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let l = &self.learner;
        if !(l.confidence > 0.0 && l.confidence < 1.0) {
            return Err(InvalidSetting {
                field: "retrain.learner.confidence",
                reason: format!("expected a value in (0, 1), got {}", l.confidence),
            });
        }
        if l.cv_folds == 1 || l.cv_folds > 100 {
            return Err(InvalidSetting {
                field: "retrain.learner.cv_folds",
                reason: format!(
                    "expected 0 (no cross-validation) or 2..=100, got {}",
                    l.cv_folds
                ),
            });
        }
        if self.lag_cycles > MAX_LAG_CYCLES {
            return Err(InvalidSetting {
                field: "retrain.lag_cycles",
                reason: format!("expected 0..={MAX_LAG_CYCLES}, got {}", self.lag_cycles),
            });
        }
        let e = &self.evaluation;
        if e.threads > 64 {
            return Err(InvalidSetting {
                field: "retrain.evaluation.threads",
                reason: format!(
                    "expected 0..=64 (0 leaves the episodes to `touchline worker` processes), got {}",
                    e.threads
                ),
            });
        }
        if e.first_seed
            .checked_add(u64::from(e.matches.max(e.trials)))
            .is_none()
        {
            return Err(InvalidSetting {
                field: "retrain.evaluation.first_seed",
                reason: format!(
                    "{} plus {} episodes runs past the largest seed ({}): seeds would wrap",
                    e.first_seed,
                    e.matches.max(e.trials),
                    u64::MAX
                ),
            });
        }
        if (e.matches == 0 && e.trials == 0) || e.matches > 10_000 || e.trials > 10_000 {
            return Err(InvalidSetting {
                field: "retrain.evaluation.matches / trials",
                reason: format!(
                    "expected at least one episode and at most 10000 of each, got {} matches and {} trials",
                    e.matches, e.trials
                ),
            });
        }
        if let Some(s) = &self.scenario {
            if s.parse::<ScenarioKind>().is_err() {
                return Err(InvalidSetting {
                    field: "retrain.scenario",
                    reason: format!(
                        "unknown scenario `{s}`: expected find-ball, dribble-static or match"
                    ),
                });
            }
        }
        Ok(())
    }
}
