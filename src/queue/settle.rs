//! Settling an attempt: writing a computed job's outcome, fenced by lease owner and attempt
//! (a worker whose lease expired, presumed dead and its job re-claimed, writes nothing).
//!
//! Each worker has one settler task that writes its attempts while the worker computes the
//! next job. An analysis is finished here against the asset's stored history (NA4, IRatio)
//! just before its completion is committed.

use std::time::Duration;

use serde_json::json;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

use crate::jobs::{self, JobError, JobKind, JobOutput};
use crate::metrics::Metrics;
use crate::store::jobs::FailAction;
use crate::store::{now_ms, JobRow, Store};

use super::compute_pool::Stopped;
use super::finish::finish_analysis;
use super::worker::{WorkerConfig, SETTLE_BACKLOG};

/// What the job's computation thread returned: its output and the spectra files it wrote, or
/// the job's error, or a panic, or a failure of the thread itself.
pub(crate) type Computed =
    Result<std::thread::Result<Result<(JobOutput, Vec<Option<String>>), JobError>>, Stopped>;

/// One attempt at a job, computed, waiting to be written.
pub(crate) struct Attempt {
    /// The job as claimed.
    pub job: JobRow,
    /// Its kind (None: no worker runs it).
    pub kind: Option<JobKind>,
    /// Time from claim to the end of the computation (s).
    pub seconds: f64,
    /// The computation's result (None when nothing ran).
    pub outcome: Option<Computed>,
    /// The heartbeat found the lease gone.
    pub lost: bool,
    /// A user asked to cancel.
    pub user_cancel: bool,
    /// The heartbeat, stopped once the outcome is written.
    pub beat: Option<JoinHandle<()>>,
}

impl Attempt {
    /// A job of a kind no worker runs.
    pub fn unknown_kind(job: JobRow) -> Attempt {
        Attempt {
            job,
            kind: None,
            seconds: 0.0,
            outcome: None,
            lost: false,
            user_cancel: false,
            beat: None,
        }
    }
}

/// The settler of one worker: writes its attempts until the worker hangs up. Attempts that
/// queued up meanwhile are written concurrently, so their completions share a group commit;
/// each attempt's finishing reads see the store as committed before that group.
pub(crate) async fn settler(
    store: Store,
    owner: String,
    cfg: WorkerConfig,
    metrics: std::sync::Arc<Metrics>,
    mut inbox: mpsc::Receiver<Attempt>,
) {
    let mut group = Vec::with_capacity(SETTLE_BACKLOG);
    while inbox.recv_many(&mut group, SETTLE_BACKLOG).await > 0 {
        let writes = group
            .drain(..)
            .map(|attempt| settle_and_log(&store, &owner, &cfg, &metrics, attempt));
        futures_util::future::join_all(writes).await;
    }
}

async fn settle_and_log(
    store: &Store,
    owner: &str,
    cfg: &WorkerConfig,
    metrics: &Metrics,
    mut attempt: Attempt,
) {
    let outcome = settle(store, owner, cfg, &mut attempt).await;
    if let Some(beat) = attempt.beat.take() {
        beat.abort();
    }
    let (job, seconds) = (&attempt.job, attempt.seconds);
    let kind: &str = match attempt.kind {
        Some(k) => k.name(),
        None => &job.kind,
    };
    metrics.observe_job(kind, outcome, seconds);
    tracing::info!(job = %job.id, kind, attempt = job.attempts, outcome, seconds, "job attempt finished");
}

fn problem(title: &str, detail: &str, kind: &str) -> serde_json::Value {
    json!({ "title": title, "detail": detail, "kind": kind })
}

/// Writes one attempt's outcome; returns its name for metrics and logs.
async fn settle(store: &Store, owner: &str, cfg: &WorkerConfig, a: &mut Attempt) -> &'static str {
    let job = &a.job;
    let attempt = job.attempts;
    let fail = |e: serde_json::Value, action: FailAction| async move {
        let _ = store.fail(&job.id, owner, attempt, &e, action).await;
    };
    let Some(outcome) = a.outcome.take() else {
        let e = problem(
            "unknown job kind",
            &format!("no worker runs jobs of kind {:?}", job.kind),
            "invalid",
        );
        fail(e, FailAction::Fail).await;
        return "invalid";
    };
    match outcome {
        Err(join) => {
            let detail = format!("the job's thread failed: {join}");
            fail(
                problem("internal error", &detail, "panic"),
                FailAction::Fail,
            )
            .await;
            "failed"
        }
        Ok(Err(panic)) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            tracing::error!(job = %job.id, panic = %msg, "job panicked");
            let detail = format!("the job panicked: {msg}");
            fail(
                problem("internal error", &detail, "panic"),
                FailAction::Fail,
            )
            .await;
            "panicked"
        }
        Ok(Ok(Err(JobError::Cancelled))) => {
            if a.lost {
                "lease-lost"
            } else if a.user_cancel {
                let _ = store.mark_cancelled(&job.id, owner, attempt).await;
                "cancelled"
            } else {
                // Stopped by the shutdown grace period: back to the queue, attempt not counted.
                let _ = store.release(&job.id, owner, attempt).await;
                "released"
            }
        }
        Ok(Ok(Err(JobError::Invalid(msg)))) => {
            fail(problem("invalid input", &msg, "invalid"), FailAction::Fail).await;
            "invalid"
        }
        Ok(Ok(Err(JobError::Transient(msg)))) => {
            let action = if attempt < job.max_attempts {
                let exp = 2u32.saturating_pow((attempt - 1).clamp(0, 16) as u32);
                let delay = (cfg.backoff_base * exp).min(Duration::from_secs(300));
                FailAction::Retry {
                    run_at: now_ms() + delay.as_millis() as i64,
                }
            } else {
                FailAction::Fail
            };
            fail(problem("transient error", &msg, "transient"), action).await;
            "retried"
        }
        Ok(Ok(Ok((output, spectra_paths)))) => {
            let finished = match output {
                JobOutput::Document(v) => Ok((v, Vec::new())),
                JobOutput::Analysis(results, extra) => {
                    match serde_json::from_str::<jobs::analyze::AnalyzeInput>(&job.input) {
                        Ok(input) => finish_analysis(store, &input, results, spectra_paths)
                            .await
                            .map(|(mut result, rows)| {
                                if let Some(extra) = extra {
                                    result["simulation"] = extra;
                                }
                                (result, rows)
                            }),
                        Err(e) => Err(crate::store::StoreError::Json(e)),
                    }
                }
            };
            let stored = match finished {
                Ok((result, channels)) => store
                    .complete(&job.id, owner, attempt, &result, &channels)
                    .await
                    .map_err(|e| format!("storing the result failed: {e}")),
                Err(e) => Err(format!("finishing the analysis failed: {e}")),
            };
            match stored {
                Ok(true) => "succeeded",
                Ok(false) => "lease-lost",
                Err(detail) => {
                    // A store hiccup after the computation: back to the queue in a second
                    // (the attempt counts).
                    tracing::error!(job = %job.id, error = %detail, "writing the outcome failed");
                    let retry = FailAction::Retry {
                        run_at: now_ms() + 1000,
                    };
                    fail(problem("transient error", &detail, "transient"), retry).await;
                    "retried"
                }
            }
        }
    }
}
