//! Group commit of the queue's hot writes (submissions, claims, completions): [`Batcher`],
//! their entry point; the statements they run live in [`super::submission`],
//! [`super::claim`] and [`super::completion`].
//!
//! With synchronous=FULL every commit waits for an fsync, and SQLite has one writer: doing
//! each write in its own transaction caps the queue at a few hundred jobs per second on a
//! small machine. Instead the hot writes are sent to one task that runs whatever has queued
//! up meanwhile in a single `BEGIN IMMEDIATE` transaction, commits once and answers every
//! caller. A caller's operation is durable when it gets its answer, exactly as with its own
//! transaction; under load many operations share one fsync. If any operation of a batch
//! fails, the whole transaction is rolled back and each operation is run again in a
//! transaction of its own, so one bad operation only fails itself (the operations write
//! nothing outside the database, so running them again is safe).

use std::time::{Duration, Instant};

use sqlx::{Connection, SqliteConnection, SqlitePool};
use tokio::sync::{mpsc, oneshot};

use super::claim::claim_in;
use super::completion::complete_in;
use super::submission::submit_in;
use crate::store::error::StoreError;
use crate::store::jobs::{ClaimLanes, Completion, JobRow, NewJob};
use crate::store::records::{ChannelRow, IdempotencyKey, NewRecord, SubmitOutcome};

/// Most operations in one transaction.
const MAX_BATCH: usize = 128;

type Reply<T> = oneshot::Sender<Result<T, StoreError>>;

/// A write operation and where its answer goes.
enum Op {
    Submit {
        job: Box<NewJob>,
        record: Option<Box<NewRecord>>,
        key: Option<IdempotencyKey>,
        reply: Reply<SubmitOutcome>,
    },
    Claim {
        owner: String,
        lease_ms: i64,
        lanes: ClaimLanes,
        reply: Reply<Option<JobRow>>,
    },
    Complete {
        id: String,
        owner: String,
        attempt: i64,
        result: String,
        channels: Vec<ChannelRow>,
        reply: Reply<Completion>,
    },
}

/// Longest the batching task keeps the writer connection while operations keep coming,
/// before it lets the other writers (heartbeats, cancels, record edits) have their turn.
const HOLD_MAX: Duration = Duration::from_millis(25);

/// The batching task's mailbox: each hot write is sent to it and answered once committed.
pub(super) struct Batcher {
    ops: mpsc::Sender<Op>,
}

/// Starts the batching task on the writer pool.
///
/// The task keeps the connection across consecutive batches (up to [`HOLD_MAX`]): sqlx
/// pings a connection on its way back into the pool from a task of its own, so acquiring
/// it per batch would put a ping and a task hand-off on the path of every commit.
fn spawn(pool: SqlitePool) -> mpsc::Sender<Op> {
    let (tx, mut rx) = mpsc::channel::<Op>(4096);
    tokio::spawn(async move {
        while let Some(first) = rx.recv().await {
            let mut conn = match pool.acquire().await {
                Ok(c) => c,
                Err(e) => {
                    fail(first, &e.to_string());
                    continue;
                }
            };
            let held = Instant::now();
            let mut next = Some(first);
            while let Some(first) = next.take() {
                let mut ops = vec![first];
                while ops.len() < MAX_BATCH {
                    match rx.try_recv() {
                        Ok(op) => ops.push(op),
                        Err(_) => break,
                    }
                }
                run_batch(&mut conn, ops).await;
                if held.elapsed() < HOLD_MAX {
                    next = rx.try_recv().ok();
                }
            }
        }
    });
    tx
}

async fn run_batch(conn: &mut SqliteConnection, ops: Vec<Op>) {
    if ops.len() > 1 {
        match try_together(conn, &ops).await {
            Ok(outcomes) => {
                for (op, outcome) in ops.into_iter().zip(outcomes) {
                    answer(op, Ok(outcome));
                }
                return;
            }
            Err(_) => {
                // Fall through: each operation on its own.
            }
        }
    }
    for op in ops {
        let single = std::slice::from_ref(&op);
        let result = try_together(conn, single).await.map(|mut v| v.remove(0));
        answer(op, result);
    }
}

/// What an operation returned.
enum Value {
    Submit(SubmitOutcome),
    Claim(Option<JobRow>),
    Complete(Completion),
}

/// Runs the operations in one transaction; any error rolls all of them back.
async fn try_together(conn: &mut SqliteConnection, ops: &[Op]) -> Result<Vec<Value>, StoreError> {
    let mut tx = conn.begin_with("BEGIN IMMEDIATE").await?;
    let mut values = Vec::with_capacity(ops.len());
    for op in ops {
        let v = match op {
            Op::Submit {
                job, record, key, ..
            } => Value::Submit(submit_in(&mut tx, job, record.as_deref(), key.as_ref()).await?),
            Op::Claim {
                owner,
                lease_ms,
                lanes,
                ..
            } => Value::Claim(claim_in(&mut tx, owner, *lease_ms, *lanes).await?),
            Op::Complete {
                id,
                owner,
                attempt,
                result,
                channels,
                ..
            } => {
                Value::Complete(complete_in(&mut tx, id, owner, *attempt, result, channels).await?)
            }
        };
        values.push(v);
    }
    tx.commit().await?;
    Ok(values)
}

fn answer(op: Op, result: Result<Value, StoreError>) {
    match (op, result) {
        (Op::Submit { reply, .. }, Ok(Value::Submit(v))) => {
            let _ = reply.send(Ok(v));
        }
        (Op::Claim { reply, .. }, Ok(Value::Claim(v))) => {
            let _ = reply.send(Ok(v));
        }
        (Op::Complete { reply, .. }, Ok(Value::Complete(v))) => {
            let _ = reply.send(Ok(v));
        }
        (op, Ok(_)) => fail(op, "internal error: mismatched batch answer"),
        (op, Err(e)) => fail(op, &e.to_string()),
    }
}

fn fail(op: Op, msg: &str) {
    let e = || StoreError::Batch(msg.to_string());
    match op {
        Op::Submit { reply, .. } => {
            let _ = reply.send(Err(e()));
        }
        Op::Claim { reply, .. } => {
            let _ = reply.send(Err(e()));
        }
        Op::Complete { reply, .. } => {
            let _ = reply.send(Err(e()));
        }
    }
}

/// The hot writes: each is sent to the batching task and answered once committed.
impl Batcher {
    /// Starts the batching task on the writer pool.
    pub(super) fn start(pool: SqlitePool) -> Batcher {
        Batcher { ops: spawn(pool) }
    }

    /// Submits a job, optionally with its record, under an optional Idempotency-Key, in one
    /// transaction (group-committed with other writes).
    pub(super) async fn submit(
        &self,
        job: &NewJob,
        record: Option<&NewRecord>,
        key: Option<&IdempotencyKey>,
    ) -> Result<SubmitOutcome, StoreError> {
        self.batch(|reply| Op::Submit {
            job: Box::new(job.clone()),
            record: record.cloned().map(Box::new),
            key: key.cloned(),
            reply,
        })
        .await
    }

    /// Claims the next due job of the allowed lanes ([`super::claim`]), group-committed
    /// with other writes.
    pub(super) async fn claim(
        &self,
        owner: &str,
        lease_ms: i64,
        lanes: ClaimLanes,
    ) -> Result<Option<JobRow>, StoreError> {
        self.batch(|reply| Op::Claim {
            owner: owner.to_string(),
            lease_ms,
            lanes,
            reply,
        })
        .await
    }

    /// Completes a job (fenced by owner and attempt) with its result and, for analyses, the
    /// record channels, in one transaction. Writes nothing when the lease was lost (another
    /// attempt owns the job, so a job never has two results), and cancels the job instead
    /// when a cancel was requested meanwhile (a deleted record's job ends there).
    pub(super) async fn complete(
        &self,
        id: &str,
        owner: &str,
        attempt: i64,
        result: &serde_json::Value,
        channels: &[ChannelRow],
    ) -> Result<Completion, StoreError> {
        self.batch(|reply| Op::Complete {
            id: id.to_string(),
            owner: owner.to_string(),
            attempt,
            result: result.to_string(),
            channels: channels.to_vec(),
            reply,
        })
        .await
    }

    /// Sends an operation to the batching task and waits for its committed answer.
    async fn batch<T>(&self, make: impl FnOnce(Reply<T>) -> Op) -> Result<T, StoreError> {
        let (reply, answer) = oneshot::channel();
        self.ops
            .send(make(reply))
            .await
            .map_err(|_| StoreError::Batch("the store is closed".into()))?;
        answer
            .await
            .map_err(|_| StoreError::Batch("the write task stopped".into()))?
    }
}
