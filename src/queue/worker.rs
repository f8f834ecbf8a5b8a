//! The worker loop and the maintenance tasks.
//!
//! A worker claims a job (lease `lease`), starts a heartbeat task that every `heartbeat`
//! extends the lease, writes the latest progress (at most one write per beat) and picks up
//! cancel requests, and runs the job itself on a computation thread ([`ComputePool`], at a
//! lower priority than the API), so CPU work never runs on the async runtime and the
//! heartbeat keeps beating however long the computation takes.
//!
//! The outcome goes to the worker's settler ([`super::settle`]), which writes it fenced by
//! lease owner and attempt while the worker claims and computes the next job. A worker is one
//! compute slot (`--workers` = cores by default): the store round trips and commit waits of
//! one job overlap the computation of the next instead of idling the core. The heartbeat
//! keeps beating until the outcome is written, and the hand-off is bounded
//! ([`SETTLE_BACKLOG`]), so a slow store slows the workers down instead of piling up
//! computed results.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::sync::{watch, Notify};
use tokio::task::JoinHandle;

use crate::data_dir::DataDir;
use crate::jobs::JobKind;
use crate::metrics::Metrics;
use crate::progress::Progress;
use crate::store::jobs::Heartbeat;
use crate::store::{ClaimLanes, JobRow, Store};

use super::compute_pool::ComputePool;
use super::config::{WorkerConfig, SETTLE_BACKLOG};
use super::joined_input::joined_input;
use super::local_input::local_input;
use super::outcome::{Attempt, Outcome, StopSignals};
use super::settle::settler;

/// The long-lane slots of one process's workers: a worker reserves one before it may claim
/// a long job, so at most `limit` run at once and short jobs always have a worker.
struct LongSlots {
    busy: AtomicUsize,
    limit: usize,
}

impl LongSlots {
    /// Takes a slot if one is free.
    fn try_reserve(&self) -> bool {
        self.busy
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| {
                (n < self.limit).then_some(n + 1)
            })
            .is_ok()
    }

    /// Gives a slot back.
    fn release(&self) {
        self.busy.fetch_sub(1, Ordering::AcqRel);
    }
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
) -> std::io::Result<Vec<JoinHandle<()>>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let compute = Arc::new(ComputePool::new(n)?);
    let long = Arc::new(LongSlots {
        busy: AtomicUsize::new(0),
        limit: cfg.long_workers,
    });
    Ok((0..n)
        .map(|i| {
            let w = Worker {
                owner: format!("{}-w{i}", cfg.owner_prefix),
                compute: compute.clone(),
                long: long.clone(),
                store: store.clone(),
                cfg: cfg.clone(),
                notify: notify.clone(),
                metrics: metrics.clone(),
                shutdown: shutdown.clone(),
            };
            tokio::spawn(w.run())
        })
        .collect())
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
    compute: Arc<ComputePool>,
    long: Arc<LongSlots>,
    store: Store,
    cfg: WorkerConfig,
    notify: Arc<Notify>,
    metrics: Arc<Metrics>,
    shutdown: watch::Receiver<bool>,
}

impl Worker {
    async fn run(self) {
        let (to_settle, inbox) = tokio::sync::mpsc::channel(SETTLE_BACKLOG);
        let settling = tokio::spawn(settler(
            self.store.clone(),
            self.owner.clone(),
            self.cfg.clone(),
            self.metrics.clone(),
            inbox,
        ));
        let mut outage = false;
        loop {
            if *self.shutdown.borrow() {
                break;
            }
            let lease_ms = self.cfg.lease.as_millis() as i64;
            let reserved = self.long.try_reserve();
            let lanes = if reserved {
                ClaimLanes::Any
            } else {
                ClaimLanes::ShortOnly
            };
            let claimed = self.store.claim(&self.owner, lease_ms, lanes).await;
            let long = matches!(&claimed, Ok(Some(job)) if job.lane == "long");
            if reserved && !long {
                self.long.release();
            }
            match claimed {
                Ok(Some(job)) => {
                    let attempt = self.process(job).await;
                    // The slot is free once the computation ends (settling needs no CPU).
                    if long {
                        self.long.release();
                    }
                    if to_settle.send(attempt).await.is_err() {
                        tracing::error!(worker = %self.owner, "the settler stopped");
                        break;
                    }
                }
                Ok(None) => {
                    let notified = self.notify.notified();
                    let mut shutdown = self.shutdown.clone();
                    tokio::select! {
                        _ = notified => {}
                        _ = tokio::time::sleep(self.cfg.poll) => {}
                        _ = shutdown.changed() => {}
                    }
                }
                Err(e) => {
                    // Once per outage, not once per poll: no job is claimed until the
                    // database answers again.
                    if !outage {
                        tracing::error!(worker = %self.owner, error = %e, "claim failed; retrying until the database answers");
                    }
                    outage = true;
                    let mut shutdown = self.shutdown.clone();
                    tokio::select! {
                        _ = tokio::time::sleep(self.cfg.poll.max(Duration::from_secs(1))) => {}
                        _ = shutdown.changed() => {}
                    }
                    continue;
                }
            }
            if outage {
                tracing::info!(worker = %self.owner, "the database answers again; claiming jobs");
                outage = false;
            }
        }
        // Every computed outcome is written before the worker stops.
        drop(to_settle);
        if let Err(e) = settling.await {
            // A panicking settler dropped the outcomes it had not written yet: their jobs
            // stay `running` until the lease rescue re-queues them.
            tracing::error!(worker = %self.owner, error = %e, "the settler stopped before writing every outcome");
        }
    }

    /// Computes one claimed job, its heartbeat beating meanwhile, and returns the attempt
    /// for the settler (which stops the heartbeat once the outcome is written).
    async fn process(&self, job: JobRow) -> Attempt {
        let started = Instant::now();
        let attempt = job.attempts;
        let kind = JobKind::parse(&job.kind).filter(|k| self.cfg.test_jobs || !k.test_only());
        let Some(kind) = kind else {
            return Attempt::unknown_kind(job);
        };
        let sink = Arc::new(Sink::default());
        let lost = Arc::new(AtomicBool::new(false));
        let user_cancel = Arc::new(AtomicBool::new(job.cancel_requested));
        if job.cancel_requested {
            sink.cancel.store(true, Ordering::Relaxed);
        }
        let beat = self.heartbeat(&job, sink.clone(), lost.clone(), user_cancel.clone());
        let dir = DataDir::new(&self.cfg.data_dir);
        let local = match joined_input(&self.store, kind, &job).await {
            Ok(input) => local_input(&self.store, &dir, kind, &input).await,
            Err(e) => Err(e),
        };
        let (input, copies) = match local {
            Ok(l) => (l.input, l.copies),
            Err(e) => {
                return Attempt {
                    job,
                    seconds: started.elapsed().as_secs_f64(),
                    outcome: Outcome::Failed(e),
                    beat: Some(beat),
                }
            }
        };
        let run_sink = sink.clone();
        let data_dir = self.cfg.data_dir.clone();
        let computation = self
            .compute
            .run(move || kind.run_attempt(&input, attempt, &data_dir, &*run_sink));
        tokio::pin!(computation);
        let mut shutdown = self.shutdown.clone();
        let mut shutting_down = false;
        let deadline = tokio::time::sleep(self.cfg.job_timeout);
        tokio::pin!(deadline);
        let mut timed_out = false;
        let answer = loop {
            tokio::select! {
                r = &mut computation => break r,
                () = &mut deadline, if !timed_out => {
                    // Stopped like a cancel, at the computation's next check.
                    timed_out = true;
                    sink.cancel.store(true, Ordering::Relaxed);
                }
                _ = shutdown.changed(), if !shutting_down => {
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
        drop(copies);
        let seen = StopSignals {
            lost: lost.load(Ordering::Relaxed),
            user_cancel: user_cancel.load(Ordering::Relaxed),
            timed_out: timed_out.then_some(self.cfg.job_timeout),
        };
        Attempt {
            job,
            seconds: started.elapsed().as_secs_f64(),
            outcome: Outcome::of(kind, answer, seen),
            beat: Some(beat),
        }
    }

    /// Starts the heartbeat of a claimed job: every `heartbeat` it extends the lease,
    /// writes the latest progress, and raises the cancel flag when a user asked to cancel
    /// (`user_cancel`) or the lease is gone (`lost`, and then it stops).
    fn heartbeat(
        &self,
        job: &JobRow,
        sink: Arc<Sink>,
        lost: Arc<AtomicBool>,
        user_cancel: Arc<AtomicBool>,
    ) -> JoinHandle<()> {
        let store = self.store.clone();
        let (id, owner, attempt) = (job.id.clone(), self.owner.clone(), job.attempts);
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
    }
}
