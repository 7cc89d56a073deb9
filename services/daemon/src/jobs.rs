//! The job worker: takes queued jobs one at a time, runs each on a blocking thread, watches
//! for cancel requests, and on shutdown puts the running job back in the queue so that the
//! next start resumes it from its checkpoint. Also the nightly scheduler.

use crate::config::Config;
use crate::cron::CronSchedule;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{watch, Notify};
use touchline_app::error::AppError;
use touchline_app::registry::{JobId, JobKind, JobRow, JobStatus, Registry};
use touchline_app::retrain::{run_retrain, JobContext, RetrainCheckpoint};
use touchline_app::settings::RetrainConfig;
use touchline_store::time::now_ms;

/// How long shutdown waits for the running job to reach a checkpoint.
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(10);

/// Shared by the API and the worker.
#[derive(Debug, Default)]
pub struct JobSignals {
    /// Woken when a job is queued.
    pub queued: Notify,
}

/// Resolves a retrain request's parameters over the configured defaults: the stored params
/// are the whole resolved config, so a resumed job runs with the settings it started with.
pub fn resolve_retrain_params(
    defaults: &RetrainConfig,
    request: &serde_json::Value,
) -> Result<RetrainConfig, AppError> {
    let mut merged = serde_json::to_value(defaults)
        .map_err(|e| AppError::Internal(format!("retrain defaults: {e}")))?;
    merge_json(&mut merged, request);
    let config: RetrainConfig = serde_json::from_value(merged)
        .map_err(|e| AppError::BadInput(format!("retrain params: {e}")))?;
    config
        .validate()
        .map_err(|e| AppError::BadInput(format!("retrain params: {e}")))?;
    Ok(config)
}

fn merge_json(base: &mut serde_json::Value, over: &serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge_json(slot, v),
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

/// Queues a retrain job with `request` over the defaults.
pub async fn enqueue_retrain(
    registry: &Registry,
    defaults: &RetrainConfig,
    request: &serde_json::Value,
) -> Result<JobRow, AppError> {
    if !request.is_object() {
        return Err(AppError::BadInput(
            "retrain params: expected a JSON object".into(),
        ));
    }
    let config = resolve_retrain_params(defaults, request)?;
    enqueue_retrain_config(registry, &config).await
}

/// Queues a retrain with `config`, whole (checked first): the typed path of the binary and
/// the nightly schedule; [`enqueue_retrain`] is the API's, a JSON request over defaults.
pub async fn enqueue_retrain_config(
    registry: &Registry,
    config: &RetrainConfig,
) -> Result<JobRow, AppError> {
    config
        .validate()
        .map_err(|e| AppError::BadInput(format!("retrain params: {e}")))?;
    let params = serde_json::to_value(config)
        .map_err(|e| AppError::Internal(format!("retrain params: {e}")))?;
    registry.enqueue_job(JobKind::Retrain, &params).await
}

/// Runs one claimed job to its end (on a blocking thread) and records how it ended.
/// `shutdown` set means the daemon is stopping: the job is queued again, not cancelled.
pub async fn run_claimed(
    registry: &Registry,
    job: JobRow,
    shutdown: &AtomicBool,
) -> Result<JobStatus, AppError> {
    let id = job.id;
    let stop = Arc::new(AtomicBool::new(false));
    let cancelled = Arc::new(AtomicBool::new(false));
    tracing::info!(job = %id, kind = job.kind.as_str(), attempt = job.attempts, "job started");
    let config: RetrainConfig = match serde_json::from_value(job.params.clone()) {
        Ok(c) => c,
        Err(e) => {
            let msg = format!("stored params do not parse: {e}");
            registry
                .finish_job(id, JobStatus::Failed, "bad parameters", None, Some(&msg))
                .await?;
            return Ok(JobStatus::Failed);
        }
    };
    let checkpoint: RetrainCheckpoint = job
        .checkpoint
        .clone()
        .and_then(|c| serde_json::from_value(c).ok())
        .unwrap_or_default();
    let handle = tokio::runtime::Handle::current();
    let reg = registry.clone();
    let stop_job = Arc::clone(&stop);
    let mut task = tokio::task::spawn_blocking(move || {
        let ctx = JobContext {
            registry: &reg,
            handle: &handle,
            job: id,
            stop: &stop_job,
        };
        run_retrain(&ctx, &config, checkpoint)
    });
    let outcome = loop {
        tokio::select! {
            r = &mut task => break r,
            _ = tokio::time::sleep(Duration::from_millis(250)) => {
                if shutdown.load(Ordering::Relaxed) {
                    stop.store(true, Ordering::Relaxed);
                } else if !stop.load(Ordering::Relaxed) && registry.cancel_requested(id).await.unwrap_or(false) {
                    cancelled.store(true, Ordering::Relaxed);
                    stop.store(true, Ordering::Relaxed);
                }
            }
        }
    };
    let status = match outcome {
        Ok(Ok(result)) => {
            let value = serde_json::to_value(&result).unwrap_or(serde_json::Value::Null);
            let msg = format!(
                "version {} {}: {}",
                result.version,
                if result.promoted {
                    "promoted to champion"
                } else {
                    "not promoted"
                },
                result.comparison.reason
            );
            registry
                .finish_job(id, JobStatus::Succeeded, &msg, Some(&value), None)
                .await?;
            tracing::info!(job = %id, version = %result.version, promoted = result.promoted, "job succeeded");
            JobStatus::Succeeded
        }
        Ok(Err(AppError::Stopped(_))) if cancelled.load(Ordering::Relaxed) => {
            registry
                .finish_job(id, JobStatus::Cancelled, "cancelled", None, None)
                .await?;
            mark_evaluation_cancelled(registry, id).await;
            JobStatus::Cancelled
        }
        Ok(Err(AppError::Stopped(_))) => {
            registry.requeue_after_shutdown(id).await?;
            JobStatus::Queued
        }
        Ok(Err(e)) => {
            let public = match &e {
                AppError::Unprocessable(m) | AppError::BadInput(m) => m.clone(),
                other => {
                    tracing::error!(job = %id, error = %other, "job failed");
                    "internal error (see the daemon's log)".to_string()
                }
            };
            registry
                .finish_job(id, JobStatus::Failed, "failed", None, Some(&public))
                .await?;
            JobStatus::Failed
        }
        Err(join) => {
            tracing::error!(job = %id, error = %join, "job panicked");
            registry
                .finish_job(
                    id,
                    JobStatus::Failed,
                    "failed",
                    None,
                    Some("internal error (see the daemon's log)"),
                )
                .await?;
            JobStatus::Failed
        }
    };
    if matches!(status, JobStatus::Cancelled | JobStatus::Failed) {
        // Nobody waits for the rest of its evaluation: workers must not play it. (A job
        // stopped by shutdown keeps its episodes queued; workers go on with them while the
        // job waits to resume.)
        match registry.cancel_episodes(id).await {
            Ok(0) => {}
            Ok(n) => {
                tracing::info!(job = %id, episodes = n, "queued evaluation episodes cancelled")
            }
            Err(e) => {
                tracing::warn!(job = %id, error = %e, "cancelling the job's queued episodes failed")
            }
        }
    }
    Ok(status)
}

async fn mark_evaluation_cancelled(registry: &Registry, job: JobId) {
    let row = match registry.job(job).await {
        Ok(row) => row,
        Err(e) => {
            tracing::warn!(%job, error = %e, "a cancelled job's evaluation could not be read; it stays as it was");
            return;
        }
    };
    let cp: Option<RetrainCheckpoint> = row.checkpoint.and_then(|c| serde_json::from_value(c).ok());
    if let Some(eval) = cp.and_then(|c| c.evaluation) {
        if let Err(e) = registry.finish_evaluation(eval, "cancelled", None).await {
            tracing::warn!(%job, error = %e, "a cancelled job's evaluation could not be marked cancelled");
        }
    }
}

/// The worker loop: runs queued jobs until `shutdown` turns true.
pub async fn worker(
    registry: Registry,
    config: Arc<Config>,
    signals: Arc<JobSignals>,
    mut shutdown: watch::Receiver<bool>,
    stopping: Arc<AtomicBool>,
) {
    let poll = Duration::from_millis(config.jobs.poll_interval_ms.max(50));
    loop {
        if *shutdown.borrow() {
            return;
        }
        match registry.claim_next_job().await {
            Ok(Some(job)) => {
                if let Err(e) = run_claimed(&registry, job, &stopping).await {
                    tracing::error!(error = %e, "recording a job's end failed");
                }
                continue;
            }
            Ok(None) => {}
            Err(e) => tracing::error!(error = %e, "looking for queued jobs failed"),
        }
        tokio::select! {
            _ = signals.queued.notified() => {}
            _ = tokio::time::sleep(poll) => {}
            _ = shutdown.changed() => {}
        }
    }
}

/// The nightly scheduler: queues a retrain at every firing time of `schedule`, unless one is
/// already queued or running.
pub async fn scheduler(
    registry: Registry,
    schedule: CronSchedule,
    defaults: RetrainConfig,
    signals: Arc<JobSignals>,
    mut shutdown: watch::Receiver<bool>,
) {
    loop {
        let now = now_ms();
        let Some(next) = schedule.next_after_ms(now) else {
            tracing::warn!(schedule = %schedule, "the nightly schedule never fires");
            return;
        };
        let wait = Duration::from_millis(u64::try_from(next - now).unwrap_or(0));
        tracing::info!(schedule = %schedule, next_ms = next, "next nightly retrain scheduled");
        tokio::select! {
            _ = tokio::time::sleep(wait) => {}
            _ = shutdown.changed() => return,
        }
        nightly_firing(&registry, &defaults, &signals).await;
    }
}

/// One firing of the nightly schedule: queues a retrain, or records that it skipped and why.
pub async fn nightly_firing(registry: &Registry, defaults: &RetrainConfig, signals: &JobSignals) {
    let reason = match nightly_skip_reason(registry, defaults).await {
        Ok(reason) => reason,
        Err(e) => {
            tracing::error!(error = %e, "checking whether the nightly retrain has work failed");
            return;
        }
    };
    if let Some(reason) = reason {
        let params = serde_json::json!({ "nightly": true });
        match registry
            .record_skipped_job(JobKind::Retrain, &params, &reason)
            .await
        {
            Ok(job) => tracing::info!(job = %job.id, %reason, "nightly retrain skipped"),
            Err(e) => tracing::error!(error = %e, "recording the skipped nightly retrain failed"),
        }
        return;
    }
    match enqueue_retrain_config(registry, defaults).await {
        Ok(job) => {
            tracing::info!(job = %job.id, "nightly retrain queued");
            signals.queued.notify_one();
        }
        Err(e) => tracing::error!(error = %e, "queueing the nightly retrain failed"),
    }
}

/// Why a nightly retrain has nothing to do, if it has not: one is already queued or running,
/// or no session of the kind it learns from started since the last retrain (or ever).
async fn nightly_skip_reason(
    registry: &Registry,
    defaults: &RetrainConfig,
) -> Result<Option<String>, AppError> {
    if registry.job_pending(JobKind::Retrain).await? {
        return Ok(Some("a retrain is already queued or running".to_string()));
    }
    let kind = defaults.session_kind.kind();
    let (since_ms, last) = match registry.last_retrain().await? {
        Some((id, ms)) => (ms, Some(id)),
        None => (i64::MIN, None),
    };
    if registry.sessions_started_after(kind, since_ms).await? > 0 {
        return Ok(None);
    }
    Ok(Some(match last {
        Some(id) => format!(
            "no new {} sessions since retrain job {id} (queued {})",
            kind.as_str(),
            touchline_store::time::format_ms(since_ms)
        ),
        None => format!("no {} sessions to learn from", kind.as_str()),
    }))
}
