//! The worker loop and the maintenance tasks.
//!
//! A worker claims a job (lease `lease`), starts a heartbeat task that every `heartbeat`
//! extends the lease, writes the latest progress (at most one write per beat) and picks up
//! cancel requests, and runs the job itself on a blocking thread (`spawn_blocking`), so CPU
//! work never runs on the async runtime and the heartbeat keeps beating however long the
//! computation takes. The outcome is written fenced by lease owner and attempt: a worker
//! whose lease expired (it was presumed dead and the job re-claimed) writes nothing.

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::json;
use tokio::sync::{watch, Notify};
use tokio::task::JoinHandle;

use crate::jobs::{self, JobError, JobKind, JobOutput};
use crate::metrics::Metrics;
use crate::progress::Progress;
use crate::store::jobs::{FailAction, Heartbeat};
use crate::store::{now_ms, JobRow, Store};

use super::finish::{finish_analysis, store_spectra};

/// Worker settings.
#[derive(Debug, Clone)]
pub struct WorkerConfig {
    /// Prefix of the lease owner names (host, process, start time).
    pub owner_prefix: String,
    /// Lease length.
    pub lease: Duration,
    /// Heartbeat interval (well below the lease).
    pub heartbeat: Duration,
    /// Poll interval when the queue is empty (new submissions also wake the workers).
    pub poll: Duration,
    /// First retry delay; doubles per attempt, capped at 5 minutes.
    pub backoff_base: Duration,
    /// How long running jobs may take to finish at shutdown before they are released.
    pub shutdown_grace: Duration,
    /// Data directory (spectra files).
    pub data_dir: PathBuf,
    /// Whether the test-only job kinds may run.
    pub test_jobs: bool,
}

/// Progress sink shared between the job's thread and its heartbeat task.
#[derive(Default)]
struct Sink {
    latest: Mutex<Option<(f64, String)>>,
    cancel: AtomicBool,
}

impl Progress for Sink {
    fn report(&self, fraction: f64, phrase: &str) {
        if let Ok(mut l) = self.latest.lock() {
            *l = Some((fraction, phrase.to_string()));
        }
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Starts `n` workers.
pub fn spawn_workers(
    n: usize,
    store: Store,
    cfg: WorkerConfig,
    notify: Arc<Notify>,
    metrics: Arc<Metrics>,
    shutdown: watch::Receiver<bool>,
) -> Vec<JoinHandle<()>> {
    (0..n)
        .map(|i| {
            let w = Worker {
                owner: format!("{}-w{i}", cfg.owner_prefix),
                store: store.clone(),
                cfg: cfg.clone(),
                notify: notify.clone(),
                metrics: metrics.clone(),
                shutdown: shutdown.clone(),
            };
            tokio::spawn(w.run())
        })
        .collect()
}

/// Starts the expired-lease rescuer (every second) and the WAL checkpoint (every 30 s).
pub fn spawn_maintenance(
    store: Store,
    notify: Arc<Notify>,
    mut shutdown: watch::Receiver<bool>,
) -> JoinHandle<()> {
    tokio::spawn(async move {
        let mut rescue = tokio::time::interval(Duration::from_secs(1));
        let mut checkpoint = tokio::time::interval(Duration::from_secs(30));
        loop {
            tokio::select! {
                _ = rescue.tick() => {
                    match store.requeue_expired().await {
                        Ok(n) if n > 0 => {
                            tracing::warn!(jobs = n, "re-queued jobs whose lease expired");
                            notify.notify_waiters();
                        }
                        Ok(_) => {}
                        Err(e) => tracing::error!(error = %e, "lease rescue failed"),
                    }
                }
                _ = checkpoint.tick() => {
                    if let Err(e) = store.checkpoint().await {
                        tracing::warn!(error = %e, "WAL checkpoint failed");
                    }
                }
                _ = shutdown.changed() => break,
            }
        }
    })
}

struct Worker {
    owner: String,
    store: Store,
    cfg: WorkerConfig,
    notify: Arc<Notify>,
    metrics: Arc<Metrics>,
    shutdown: watch::Receiver<bool>,
}

fn problem(title: &str, detail: &str, kind: &str) -> serde_json::Value {
    json!({ "title": title, "detail": detail, "kind": kind })
}

/// A store hiccup after the computation: back to the queue in a second (the attempt counts).
async fn retry_soon(store: &Store, job: &JobRow, owner: &str, detail: &str) -> &'static str {
    let e = problem("transient error", detail, "transient");
    let retry = FailAction::Retry {
        run_at: now_ms() + 1000,
    };
    let _ = store.fail(&job.id, owner, job.attempts, &e, retry).await;
    "retried"
}

impl Worker {
    async fn run(mut self) {
        let mut prefetched: Option<JobRow> = None;
        loop {
            if *self.shutdown.borrow() {
                if let Some(j) = prefetched.take() {
                    let _ = self.store.release(&j.id, &self.owner, j.attempts).await;
                }
                break;
            }
            let lease_ms = self.cfg.lease.as_millis() as i64;
            let claimed = match prefetched.take() {
                Some(j) => Ok(Some(j)),
                None => self.store.claim(&self.owner, lease_ms).await,
            };
            match claimed {
                Ok(Some(job)) => prefetched = self.process(job).await,
                Ok(None) => {
                    let notified = self.notify.notified();
                    tokio::select! {
                        _ = notified => {}
                        _ = tokio::time::sleep(self.cfg.poll) => {}
                        _ = self.shutdown.changed() => {}
                    }
                }
                Err(e) => {
                    tracing::error!(error = %e, "claim failed");
                    tokio::time::sleep(self.cfg.poll).await;
                }
            }
        }
    }

    /// Runs one job; returns the next job when it was claimed together with this one's
    /// completion.
    async fn process(&mut self, job: JobRow) -> Option<JobRow> {
        let mut next = None;
        let started = Instant::now();
        let attempt = job.attempts;
        let kind = JobKind::parse(&job.kind).filter(|k| {
            self.cfg.test_jobs || !matches!(k, JobKind::TestSleep | JobKind::TestPanic)
        });
        let Some(kind) = kind else {
            let e = problem(
                "unknown job kind",
                &format!("no worker runs jobs of kind {:?}", job.kind),
                "invalid",
            );
            let _ = self
                .store
                .fail(&job.id, &self.owner, attempt, &e, FailAction::Fail)
                .await;
            return None;
        };
        let sink = Arc::new(Sink::default());
        let lost = Arc::new(AtomicBool::new(false));
        let user_cancel = Arc::new(AtomicBool::new(job.cancel_requested));
        if job.cancel_requested {
            sink.cancel.store(true, Ordering::Relaxed);
        }
        let beat = {
            let (store, sink, lost, user_cancel) = (
                self.store.clone(),
                sink.clone(),
                lost.clone(),
                user_cancel.clone(),
            );
            let (id, owner) = (job.id.clone(), self.owner.clone());
            let (lease_ms, every) = (self.cfg.lease.as_millis() as i64, self.cfg.heartbeat);
            tokio::spawn(async move {
                let mut tick = tokio::time::interval(every);
                tick.tick().await;
                loop {
                    tick.tick().await;
                    let progress = sink.latest.lock().ok().and_then(|mut l| l.take());
                    let p = progress.as_ref().map(|(f, s)| (*f, s.as_str()));
                    match store.heartbeat(&id, &owner, attempt, lease_ms, p).await {
                        Ok(Heartbeat::Alive { cancel }) => {
                            if cancel {
                                user_cancel.store(true, Ordering::Relaxed);
                                sink.cancel.store(true, Ordering::Relaxed);
                            }
                        }
                        Ok(Heartbeat::Lost) => {
                            lost.store(true, Ordering::Relaxed);
                            sink.cancel.store(true, Ordering::Relaxed);
                            break;
                        }
                        Err(e) => tracing::warn!(job = %id, error = %e, "heartbeat failed"),
                    }
                }
            })
        };
        let input = job.input.clone();
        let run_sink = sink.clone();
        let data_dir = self.cfg.data_dir.clone();
        let mut handle = tokio::task::spawn_blocking(move || {
            std::panic::catch_unwind(AssertUnwindSafe(|| {
                let mut out = jobs::run(kind, &input, run_sink.as_ref())?;
                // Spectra go to files here, on the blocking thread.
                let mut paths = Vec::new();
                if let JobOutput::Analysis(results, _) = &mut out {
                    if let Ok(i) = serde_json::from_str::<jobs::analyze::AnalyzeInput>(&input) {
                        paths = store_spectra(&data_dir, &i.record_id, results);
                    }
                }
                Ok((out, paths))
            }))
        });
        let mut shutting_down = false;
        let outcome = loop {
            tokio::select! {
                r = &mut handle => break r,
                _ = self.shutdown.changed(), if !shutting_down => {
                    shutting_down = true;
                    let grace = self.cfg.shutdown_grace;
                    let sink = sink.clone();
                    tokio::spawn(async move {
                        tokio::time::sleep(grace).await;
                        sink.cancel.store(true, Ordering::Relaxed);
                    });
                }
            }
        };
        beat.abort();
        let seconds = started.elapsed().as_secs_f64();
        let owner = self.owner.clone();
        let store = self.store.clone();
        let outcome_name = match outcome {
            Err(join) => {
                let e = problem(
                    "internal error",
                    &format!("the job's thread failed: {join}"),
                    "panic",
                );
                let _ = store
                    .fail(&job.id, &owner, attempt, &e, FailAction::Fail)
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
                let e = problem(
                    "internal error",
                    &format!("the job panicked: {msg}"),
                    "panic",
                );
                let _ = store
                    .fail(&job.id, &owner, attempt, &e, FailAction::Fail)
                    .await;
                "panicked"
            }
            Ok(Ok(Err(JobError::Cancelled))) => {
                if lost.load(Ordering::Relaxed) {
                    "lease-lost"
                } else if user_cancel.load(Ordering::Relaxed) {
                    let _ = store.mark_cancelled(&job.id, &owner, attempt).await;
                    "cancelled"
                } else {
                    // Stopped by the shutdown grace period: back to the queue, attempt not counted.
                    let _ = store.release(&job.id, &owner, attempt).await;
                    "released"
                }
            }
            Ok(Ok(Err(JobError::Invalid(msg)))) => {
                let e = problem("invalid input", &msg, "invalid");
                let _ = store
                    .fail(&job.id, &owner, attempt, &e, FailAction::Fail)
                    .await;
                "invalid"
            }
            Ok(Ok(Err(JobError::Transient(msg)))) => {
                let action = if attempt < job.max_attempts {
                    let exp = 2u32.saturating_pow((attempt - 1).clamp(0, 16) as u32);
                    let delay = (self.cfg.backoff_base * exp).min(Duration::from_secs(300));
                    FailAction::Retry {
                        run_at: now_ms() + delay.as_millis() as i64,
                    }
                } else {
                    FailAction::Fail
                };
                let e = problem("transient error", &msg, "transient");
                let _ = store.fail(&job.id, &owner, attempt, &e, action).await;
                "retried"
            }
            Ok(Ok(Ok((output, spectra_paths)))) => {
                let finished = match output {
                    JobOutput::Document(v) => Ok((v, Vec::new())),
                    JobOutput::Analysis(results, extra) => {
                        match serde_json::from_str::<jobs::analyze::AnalyzeInput>(&job.input) {
                            Ok(input) => finish_analysis(&store, &input, results, spectra_paths)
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
                match finished {
                    Ok((result, channels)) => {
                        // Claim the next job in the same group commit as this completion.
                        let lease_ms = self.cfg.lease.as_millis() as i64;
                        let stopping = *self.shutdown.borrow();
                        let claim_next = async {
                            if stopping {
                                Ok(None)
                            } else {
                                store.claim(&owner, lease_ms).await
                            }
                        };
                        let (done, claimed) = tokio::join!(
                            store.complete(&job.id, &owner, attempt, &result, &channels),
                            claim_next
                        );
                        next = claimed.unwrap_or(None);
                        match done {
                            Ok(true) => "succeeded",
                            Ok(false) => "lease-lost",
                            Err(e) => {
                                tracing::error!(job = %job.id, error = %e, "storing the result failed");
                                retry_soon(
                                    &store,
                                    &job,
                                    &owner,
                                    &format!("storing the result failed: {e}"),
                                )
                                .await
                            }
                        }
                    }
                    Err(e) => {
                        retry_soon(
                            &store,
                            &job,
                            &owner,
                            &format!("finishing the analysis failed: {e}"),
                        )
                        .await
                    }
                }
            }
        };
        self.metrics.observe_job(kind.name(), outcome_name, seconds);
        tracing::info!(job = %job.id, kind = kind.name(), attempt, outcome = outcome_name, seconds, "job attempt finished");
        next
    }
}
