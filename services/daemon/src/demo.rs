//! The first-run demo and the nightly benchmark's fixtures: fill a store with synthetic
//! demonstration sessions (the agent crate's scripted demonstrator, kind `synthetic`), run a
//! retrain to its end without a daemon, and print a table like the paper's Table 3.

use crate::config::Config;
use crate::jobs::{enqueue_retrain_config, run_claimed};
use std::fmt::Write as _;
use std::sync::atomic::AtomicBool;
use touchline_app::error::AppError;
use touchline_app::registry::{JobStatus, Registry};
use touchline_app::retrain::RetrainResult;
use touchline_app::settings::{RetrainConfig, SessionKindName};
use touchline_store::Store;

/// Queues a retrain with `config` and runs it in this process (the caller holds the data
/// directory's lock, so no daemon runs jobs at the same time).
pub async fn retrain_now(
    registry: &Registry,
    config: &RetrainConfig,
) -> Result<RetrainResult, AppError> {
    retrain_now_with_progress(registry, config, &|_, _| {}).await
}

/// How often [`retrain_now_with_progress`] reads the job's progress.
const PROGRESS_POLL: std::time::Duration = std::time::Duration::from_millis(500);

/// [`retrain_now`], calling `progress(fraction, message)` with the job's own progress row
/// (what the API's `GET /api/jobs/{id}` shows) every half second while it runs.
pub async fn retrain_now_with_progress(
    registry: &Registry,
    config: &RetrainConfig,
    progress: &(dyn Fn(f64, &str) + Send + Sync),
) -> Result<RetrainResult, AppError> {
    let job = enqueue_retrain_config(registry, config).await?;
    let stop = AtomicBool::new(false);
    loop {
        let Some(next) = registry.claim_next_job().await? else {
            return Err(AppError::Internal(format!(
                "job {} vanished from the queue",
                job.id
            )));
        };
        let id = next.id;
        let run = run_claimed(registry, next, &stop);
        tokio::pin!(run);
        let status = loop {
            tokio::select! {
                status = &mut run => break status?,
                _ = tokio::time::sleep(PROGRESS_POLL) => {
                    if let Ok(row) = registry.job(id).await {
                        progress(row.progress, row.message.as_deref().unwrap_or(""));
                    }
                }
            }
        };
        if id != job.id {
            continue;
        }
        let row = registry.job(id).await?;
        return match status {
            JobStatus::Succeeded => row
                .result
                .and_then(|r| serde_json::from_value(r).ok())
                .ok_or_else(|| AppError::Internal(format!("job {id} has no result"))),
            _ => Err(AppError::Unprocessable(format!(
                "job {id} {}: {}",
                status.as_str(),
                row.error.unwrap_or_default()
            ))),
        };
    }
}

/// The demo's retrain: `defaults` on the synthetic demonstrations, with `matches` matches and
/// `trials` dribble-static trials.
pub fn demo_config(defaults: &RetrainConfig, matches: u32, trials: u32) -> RetrainConfig {
    let mut config = defaults.clone();
    config.session_kind = SessionKindName::Synthetic;
    config.evaluation.matches = matches;
    config.evaluation.trials = trials;
    config
}

/// A table like the paper's Table 3 for one retrain, with the paper's figures: goals scored
/// and against in the evaluation matches only, and flawed trials as the share of the
/// `dribble-static` trials in which the flaw detectors found at least one flaw.
pub fn table3(r: &RetrainResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>9}  {:>7}  {:>5}  {:>8}  {:>7}  {:>12}  {:>13}  {:>7}  {:>13}  {:>10}",
        "Instances",
        "Version",
        "Rules",
        "Accuracy",
        "Matches",
        "Goals scored",
        "Goals against",
        "Trials",
        "Flawed trials",
        "Flaws/1000"
    );
    let acc = r
        .cv_accuracy
        .map_or("-".to_string(), |a| format!("{:.2}%", 100.0 * a));
    let rate = if r.cycles > 0 {
        1000.0 * r.flaws as f64 / r.cycles as f64
    } else {
        0.0
    };
    let flawed = if r.trials > 0 {
        format!(
            "{:.0}%",
            100.0 * r.trials_with_flaw as f64 / r.trials as f64
        )
    } else {
        "-".to_string()
    };
    let _ = writeln!(
        s,
        "{:>9}  {:>7}  {:>5}  {:>8}  {:>7}  {:>12}  {:>13}  {:>7}  {:>13}  {:>10.2}",
        r.instances,
        format!("v{}", r.version),
        r.rule_count,
        acc,
        r.matches,
        format!("+{}", r.match_goals_for),
        format!("-{}", r.match_goals_against),
        r.trials,
        flawed,
        rate
    );
    let _ = writeln!(
        s,
        "data set: lag {} cycles, {}; flawed trials: {} of {} trials with at least one flaw",
        r.lag_cycles,
        if r.play_on_only {
            "play-on cycles only"
        } else {
            "every play mode"
        },
        r.trials_with_flaw,
        r.trials
    );
    let _ = writeln!(
        s,
        "v{} {} (champion: v{}): {}",
        r.version,
        if r.promoted { "promoted" } else { "kept out" },
        r.champion,
        r.comparison.reason
    );
    s
}

/// Whether the store holds no sessions at all.
pub async fn store_is_empty(store: &Store) -> Result<bool, AppError> {
    let any = store
        .sessions(&touchline_store::SessionFilter {
            limit: Some(1),
            ..touchline_store::SessionFilter::default()
        })
        .await?;
    Ok(any.is_empty())
}

/// The config a demo or CLI retrain runs with: the defaults for `data_dir`.
pub fn default_config(data_dir: impl Into<std::path::PathBuf>) -> Config {
    Config::for_data_dir(data_dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_app::evaluate::{compare, EpisodeFigures};
    use touchline_app::registry::EvaluationId;
    use touchline_store::RuleSetVersion;

    #[test]
    fn table3_prints_match_goals_and_the_share_of_flawed_trials() {
        let r = RetrainResult {
            version: RuleSetVersion(2),
            reused_version: false,
            instances: 16124,
            rule_count: 69,
            cv_accuracy: Some(0.9234),
            evaluation: EvaluationId(1),
            comparison: compare(&[EpisodeFigures::of(1, 0, 0, 100)], None),
            promoted: true,
            champion: RuleSetVersion(2),
            goals_for: 31,
            goals_against: 22,
            match_goals_for: 19,
            match_goals_against: 21,
            matches: 6,
            trials: 20,
            trials_with_flaw: 3,
            lag_cycles: 2,
            play_on_only: true,
            flaws: 5,
            cycles: 40_000,
            train_secs: 1.0,
            evaluate_secs: 1.0,
            episodes_played: 26,
        };
        let table = table3(&r);
        let row: Vec<&str> = table
            .lines()
            .nth(1)
            .map(|l| l.split_whitespace().collect())
            .unwrap_or_default();
        assert_eq!(
            row,
            ["16124", "v2", "69", "92.34%", "6", "+19", "-21", "20", "15%", "0.12"]
        );
        assert!(
            table.contains("lag 2 cycles, play-on cycles only"),
            "{table}"
        );
        assert!(table.contains("3 of 20 trials"), "{table}");
    }
}
