//! Settling an attempt: writing a computed job's outcome, fenced by lease owner and attempt
//! (a worker whose lease expired, presumed dead and its job re-claimed, writes nothing).
//!
//! Each worker has one settler task that writes its attempts while the worker computes the
//! next job. A computed output is finished by its kind ([`JobKind::finish`], which may read
//! the store) just before its completion is committed.
//!
//! Every way an attempt can end is bounded: a failure to store the outcome counts as an
//! attempt and is retried with the same backoff as a transient error, so no job runs more
//! than `max_attempts` times; and when an outcome cannot be written at all, the heartbeat
//! stops with the settling, the lease expires, and the lease rescue counts the attempt.
//! No refused write goes unnoticed: each is logged with what it would have written and
//! counted in `motorgear_store_write_failures_total`. Files an attempt wrote for a result
//! that was not stored are removed.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use serde_json::json;
use tokio::sync::mpsc;

use crate::data_dir::shared;
use crate::jobs::{AttemptFiles, Computed, FinishError, Finished, JobError, JobKind};
use crate::metrics::{Metrics, OutcomeWrite};
use crate::store::jobs::FailAction;
use crate::store::{now_ms, Completion, JobRow, Store, StoreError};

use super::config::{WorkerConfig, SETTLE_BACKLOG};
use super::outcome::{Attempt, Outcome, Stop};

/// The settler of one worker: writes its attempts until the worker hangs up. Attempts that
/// queued up meanwhile are written concurrently, so their completions share a group commit;
/// each attempt's finishing reads see the store as committed before that group.
pub(crate) async fn settler(
    store: Store,
    owner: String,
    cfg: WorkerConfig,
    metrics: Arc<Metrics>,
    mut inbox: mpsc::Receiver<Attempt>,
) {
    let mut group = Vec::with_capacity(SETTLE_BACKLOG);
    while inbox.recv_many(&mut group, SETTLE_BACKLOG).await > 0 {
        let writes = group.drain(..).map(|attempt| {
            let settling = Settling {
                store: &store,
                owner: &owner,
                cfg: &cfg,
                metrics: &metrics,
            };
            settle_and_log(settling, attempt)
        });
        futures_util::future::join_all(writes).await;
    }
}

async fn settle_and_log(s: Settling<'_>, attempt: Attempt) {
    let Attempt {
        job,
        seconds,
        outcome,
        beat,
    } = attempt;
    let outcome = s.settle(&job, outcome).await;
    if let Some(beat) = beat {
        beat.abort();
    }
    let kind = job.kind.as_str();
    s.metrics.observe_job(kind, outcome, seconds);
    tracing::info!(job = %job.id, kind, attempt = job.attempts, outcome, seconds, "job attempt finished");
}

fn problem(title: &str, detail: &str, kind: &str) -> serde_json::Value {
    json!({ "title": title, "detail": detail, "kind": kind })
}

/// The retry delay before attempt `attempt + 1`: `base · 2^(attempt−1)`, at most 5 minutes.
pub(crate) fn backoff(base: Duration, attempt: i64) -> Duration {
    let exp = 2u32.saturating_pow((attempt - 1).clamp(0, 16) as u32);
    (base * exp).min(Duration::from_secs(300))
}

/// What one settler writes with.
#[derive(Clone, Copy)]
struct Settling<'a> {
    store: &'a Store,
    owner: &'a str,
    cfg: &'a WorkerConfig,
    metrics: &'a Metrics,
}

impl Settling<'_> {
    /// A write of an outcome that the store refused: logged with what was lost and counted.
    /// The job then stays `running` until its lease expires and the lease rescue counts the
    /// attempt (a refused completion is retried first, see [`Settling::store_failed`]).
    fn refused(&self, job: &JobRow, op: OutcomeWrite, e: &StoreError) {
        self.metrics.store_write_failed(op);
        tracing::error!(
            job = %job.id,
            attempt = job.attempts,
            op = op.name(),
            error = %e,
            "the store refused a job's outcome; its lease will expire and the lease rescue will count the attempt"
        );
    }

    /// Fails the attempt (fenced): for good, or with a retry.
    async fn fail(&self, job: &JobRow, error: serde_json::Value, action: FailAction) {
        let op = match action {
            FailAction::Retry { .. } => OutcomeWrite::Retry,
            FailAction::Fail => OutcomeWrite::Fail,
        };
        if let Err(e) = self
            .store
            .fail(&job.id, self.owner, job.attempts, &error, action)
            .await
        {
            self.refused(job, op, &e);
        }
    }

    /// Retries the attempt after the backoff, or fails the job when it has no attempt left;
    /// returns the outcome's name.
    async fn retry_or_fail(&self, job: &JobRow, error: serde_json::Value) -> &'static str {
        if job.attempts < job.max_attempts {
            let delay = backoff(self.cfg.backoff_base, job.attempts);
            let run_at = now_ms() + delay.as_millis() as i64;
            self.fail(job, error, FailAction::Retry { run_at }).await;
            "retried"
        } else {
            self.fail(job, error, FailAction::Fail).await;
            "failed"
        }
    }

    /// Writes one attempt's outcome; returns its name for metrics and logs.
    async fn settle(&self, job: &JobRow, outcome: Outcome) -> &'static str {
        match outcome {
            Outcome::Done(kind, computed) => self.settle_done(job, kind, *computed).await,
            Outcome::Failed(e) => self.settle_error(job, e).await,
            Outcome::Stopped(stop) => self.settle_stop(job, stop).await,
            Outcome::Lost => "lease-lost",
            Outcome::Panicked(msg) => {
                tracing::error!(job = %job.id, panic = %msg, "job panicked");
                let detail = format!("the job panicked: {msg}");
                let e = problem("internal error", &detail, "panic");
                self.fail(job, e, FailAction::Fail).await;
                "panicked"
            }
            Outcome::ThreadStopped => {
                let detail = "the job's computation thread stopped";
                let e = problem("internal error", detail, "panic");
                self.fail(job, e, FailAction::Fail).await;
                "failed"
            }
            Outcome::UnknownKind => {
                let detail = format!("no worker runs jobs of kind {:?}", job.kind);
                let e = problem("unknown job kind", &detail, "invalid");
                self.fail(job, e, FailAction::Fail).await;
                "invalid"
            }
        }
    }

    /// Writes a computation stopped at a cancellation check.
    async fn settle_stop(&self, job: &JobRow, stop: Stop) -> &'static str {
        let (id, owner, attempt) = (&job.id, self.owner, job.attempts);
        match stop {
            Stop::User => {
                if let Err(e) = self.store.mark_cancelled(id, owner, attempt).await {
                    self.refused(job, OutcomeWrite::Cancel, &e);
                }
                "cancelled"
            }
            Stop::TimedOut(limit) => {
                let limit = limit.as_secs_f64();
                let detail = format!(
                    "the job computed for longer than the server's limit of {limit} s (--job-timeout-seconds) and was stopped"
                );
                let e = problem("timed out", &detail, "timeout");
                self.fail(job, e, FailAction::Fail).await;
                "timed-out"
            }
            Stop::Shutdown => {
                // Back to the queue, attempt not counted.
                if let Err(e) = self.store.release(id, owner, attempt).await {
                    self.refused(job, OutcomeWrite::Release, &e);
                }
                "released"
            }
        }
    }

    /// Writes a job's own error.
    async fn settle_error(&self, job: &JobRow, error: JobError) -> &'static str {
        match error {
            JobError::Invalid(msg) => {
                let e = problem("invalid input", &msg, "invalid");
                self.fail(job, e, FailAction::Fail).await;
                "invalid"
            }
            e @ JobError::NonFinite(_) => {
                let e = problem("non-finite result", &e.to_string(), "non-finite");
                self.fail(job, e, FailAction::Fail).await;
                "invalid"
            }
            JobError::Transient(msg) => {
                let e = problem("transient error", &msg, "transient");
                self.retry_or_fail(job, e).await
            }
            JobError::Cancelled => {
                // `Outcome::of` turns a cancelled computation into `Stopped` or `Lost`, so
                // this does not happen; were it to, releasing the job is the safe answer
                // (it runs again, its attempt not counted).
                self.settle_stop(job, Stop::Shutdown).await
            }
        }
    }

    /// Finishes a computed output (its kind's finish step) and stores it.
    async fn settle_done(&self, job: &JobRow, kind: JobKind, c: Computed) -> &'static str {
        let Computed { output, files } = c;
        // Readable by every process before any row names them.
        for f in files.all() {
            if let Err(e) = shared::publish(self.store.shared_files(), Path::new(f)).await {
                return self
                    .store_failed(job, &files, format!("publishing {f}: {e}"))
                    .await;
            }
        }
        let finished = kind.finish(self.store, &job.input, output, &files).await;
        let Finished { result, channels } = match finished {
            Ok(f) => f,
            Err(FinishError::NonFinite(n)) => {
                files.remove_all();
                let detail = format!("the computation produced a non-finite number: {n}");
                let e = problem("non-finite result", &detail, "non-finite");
                self.fail(job, e, FailAction::Fail).await;
                return "invalid";
            }
            Err(FinishError::Transient(detail)) => {
                return self.store_failed(job, &files, detail).await;
            }
        };
        let stored = self
            .store
            .complete(&job.id, self.owner, job.attempts, &result, &channels)
            .await;
        match stored {
            Ok(Completion::Stored) => "succeeded",
            Ok(Completion::Cancelled) => {
                files.remove_all();
                "cancelled"
            }
            Ok(Completion::LeaseLost) => {
                // The job belongs to another attempt now: only this attempt's own files go.
                files.remove_own();
                "lease-lost"
            }
            Err(e) => {
                self.metrics.store_write_failed(OutcomeWrite::Complete);
                self.store_failed(job, &files, format!("storing the result failed: {e}"))
                    .await
            }
        }
    }

    /// The outcome could not be stored: the attempt counts, and is retried after the backoff
    /// or failed when none is left.
    async fn store_failed(
        &self,
        job: &JobRow,
        files: &AttemptFiles,
        detail: String,
    ) -> &'static str {
        tracing::error!(job = %job.id, error = %detail, "writing the outcome failed");
        files.remove_all();
        let e = problem("transient error", &detail, "transient");
        self.retry_or_fail(job, e).await
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::{Document, JobOutput};
    use crate::store::{ClaimLanes, Durability, JobState, NewJob};

    #[test]
    fn backoff_doubles_up_to_five_minutes() {
        let base = Duration::from_secs(1);
        assert_eq!(backoff(base, 1), Duration::from_secs(1));
        assert_eq!(backoff(base, 2), Duration::from_secs(2));
        assert_eq!(backoff(base, 4), Duration::from_secs(8));
        assert_eq!(backoff(base, 40), Duration::from_secs(300));
        assert_eq!(backoff(base, 0), Duration::from_secs(1));
    }

    const OWNER: &str = "test-w0";

    fn config(data_dir: &std::path::Path) -> WorkerConfig {
        WorkerConfig {
            owner_prefix: "test".into(),
            lease: Duration::from_secs(30),
            heartbeat: Duration::from_secs(1),
            poll: Duration::from_millis(50),
            backoff_base: Duration::from_millis(1),
            shutdown_grace: Duration::from_secs(1),
            data_dir: data_dir.to_path_buf(),
            test_jobs: true,
            long_workers: 1,
            job_timeout: Duration::from_secs(60),
        }
    }

    /// A store with one job claimed by [`OWNER`] under a lease of `lease_ms`, and a trigger
    /// that makes the store refuse some write (`refuse`: the trigger's timing and event).
    async fn claimed(lease_ms: i64, refuse: &str) -> (tempfile::TempDir, Store, JobRow) {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("q.db"), Durability::Normal, 1)
            .await
            .unwrap();
        let job = NewJob {
            id: "job-1".into(),
            kind: "test-sleep".into(),
            priority: 0,
            asset: None,
            input: json!({ "seconds": 0 }),
            max_attempts: 3,
            lane: "short",
        };
        store.submit(&job, None, None).await.unwrap();
        let row = store
            .claim(OWNER, lease_ms, ClaimLanes::Any)
            .await
            .unwrap()
            .unwrap();
        let trigger = format!(
            "CREATE TRIGGER refuse {refuse} BEGIN SELECT RAISE(ABORT, 'injected failure'); END"
        );
        store.sqlite().run_sql(&trigger).await.unwrap();
        (dir, store, row)
    }

    async fn settle(store: &Store, metrics: &Metrics, job: &JobRow, outcome: Outcome) -> String {
        let dir = tempfile::tempdir().unwrap();
        let cfg = config(dir.path());
        let s = Settling {
            store,
            owner: OWNER,
            cfg: &cfg,
            metrics,
        };
        s.settle(job, outcome).await.to_string()
    }

    fn done() -> Outcome {
        let output = JobOutput::Document(Document::of(&json!({ "slept_s": 0 })).unwrap());
        let files = AttemptFiles::default();
        Outcome::Done(JobKind::TestSleep, Box::new(Computed { output, files }))
    }

    #[tokio::test]
    async fn a_refused_completion_is_counted_and_its_attempt_retried() {
        let (_dir, store, job) = claimed(30_000, "BEFORE INSERT ON job_results").await;
        let metrics = Metrics::default();
        assert_eq!(settle(&store, &metrics, &job, done()).await, "retried");
        assert_eq!(metrics.store_write_failures(OutcomeWrite::Complete), 1);
        assert_eq!(metrics.store_write_failures(OutcomeWrite::Retry), 0);
        let row = store.get_job(&job.id).await.unwrap().unwrap();
        assert_eq!(row.state, JobState::Queued);
        assert_eq!(
            row.attempts, 1,
            "the refused completion counts as the attempt"
        );
        let error = row.error.unwrap();
        assert!(
            error.contains("storing the result failed") && error.contains("injected failure"),
            "{error}"
        );
    }

    #[tokio::test]
    async fn a_refused_failure_is_counted_and_left_to_the_lease_rescue() {
        // Every write of an error is refused; the lease is already over when it is tried.
        let refuse = "BEFORE UPDATE OF error ON jobs WHEN NEW.error IS NOT NULL";
        let (_dir, store, job) = claimed(1, refuse).await;
        let metrics = Metrics::default();
        let failed = Outcome::Failed(JobError::Invalid("bad input".into()));
        assert_eq!(settle(&store, &metrics, &job, failed).await, "invalid");
        assert_eq!(metrics.store_write_failures(OutcomeWrite::Fail), 1);
        let row = store.get_job(&job.id).await.unwrap().unwrap();
        assert_eq!(row.state, JobState::Running, "nothing was written");
        // The lease rescue takes it from there: the attempt counted, the job runs again.
        tokio::time::sleep(Duration::from_millis(5)).await;
        assert_eq!(store.requeue_expired().await.unwrap(), 1);
        let row = store.get_job(&job.id).await.unwrap().unwrap();
        assert_eq!((row.state, row.attempts), (JobState::Queued, 1));
    }

    #[tokio::test]
    async fn refused_cancels_and_releases_are_counted() {
        let (_dir, store, job) = claimed(30_000, "BEFORE UPDATE OF state ON jobs").await;
        let metrics = Metrics::default();
        let user = Outcome::Stopped(Stop::User);
        assert_eq!(settle(&store, &metrics, &job, user).await, "cancelled");
        let shutdown = Outcome::Stopped(Stop::Shutdown);
        assert_eq!(settle(&store, &metrics, &job, shutdown).await, "released");
        assert_eq!(metrics.store_write_failures(OutcomeWrite::Cancel), 1);
        assert_eq!(metrics.store_write_failures(OutcomeWrite::Release), 1);
        let row = store.get_job(&job.id).await.unwrap().unwrap();
        assert_eq!(row.state, JobState::Running);
    }
}
