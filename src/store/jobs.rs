//! The job queue's table: submit, claim with a lease, heartbeat, complete/fail fenced by
//! lease owner and attempt, cancel, re-queue expired leases (DESIGN.md "Job semantics").

use serde::Serialize;
use sqlx::Row;

use super::{now_ms, Store, StoreError};

/// Job states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Waiting to be claimed (possibly after a retry backoff).
    Queued,
    /// Claimed by a worker holding a lease.
    Running,
    /// Finished with a result.
    Succeeded,
    /// Finished with an error.
    Failed,
    /// Cancelled by a user.
    Cancelled,
}

impl JobState {
    /// The name stored and reported.
    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Succeeded => "succeeded",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    /// Parses a stored or requested state.
    pub fn parse(s: &str) -> Option<JobState> {
        Some(match s {
            "queued" => JobState::Queued,
            "running" => JobState::Running,
            "succeeded" => JobState::Succeeded,
            "failed" => JobState::Failed,
            "cancelled" => JobState::Cancelled,
            _ => return None,
        })
    }

    /// All states, for metrics.
    pub const ALL: [JobState; 5] = [
        JobState::Queued,
        JobState::Running,
        JobState::Succeeded,
        JobState::Failed,
        JobState::Cancelled,
    ];
}

/// A job to insert.
#[derive(Debug, Clone)]
pub struct NewJob {
    /// Id (UUIDv7 text).
    pub id: String,
    /// Kind (`analyze`, ...).
    pub kind: String,
    /// Higher runs first.
    pub priority: i64,
    /// Asset the job belongs to, if any.
    pub asset: Option<String>,
    /// Validated input (JSON).
    pub input: serde_json::Value,
    /// Attempts before a transient failure becomes final.
    pub max_attempts: i64,
    /// Its lane: `short` or `long` (see [`ClaimLanes`]).
    pub lane: &'static str,
}

/// Which lanes a claim may take from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimLanes {
    /// Any job (the best due one of either lane).
    Any,
    /// Only short jobs: the worker's process already runs as many long ones as it allows.
    ShortOnly,
}

/// Jobs waiting in the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QueueDepth {
    /// Queued jobs in all.
    pub queued: i64,
    /// Queued jobs of the asset asked about.
    pub queued_for_asset: i64,
}

/// A job row.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    /// Id.
    pub id: String,
    /// Kind.
    pub kind: String,
    /// Lane (`short` or `long`).
    pub lane: String,
    /// State.
    pub state: JobState,
    /// Priority.
    pub priority: i64,
    /// Asset.
    pub asset: Option<String>,
    /// Input JSON text.
    pub input: String,
    /// Attempts started so far.
    pub attempts: i64,
    /// Attempt limit.
    pub max_attempts: i64,
    /// Not claimed before this time (ms).
    pub run_at: i64,
    /// Worker holding the lease.
    pub lease_owner: Option<String>,
    /// Lease expiry (ms).
    pub lease_until: Option<i64>,
    /// A user asked to cancel.
    pub cancel_requested: bool,
    /// Progress in [0, 1].
    pub progress: f64,
    /// What the job is doing.
    pub progress_message: Option<String>,
    /// Error (JSON object) of a failed job, or the last transient error of a retried one.
    pub error: Option<String>,
    /// Created (ms).
    pub created_at: i64,
    /// First started (ms).
    pub started_at: Option<i64>,
    /// Finished (ms).
    pub finished_at: Option<i64>,
    /// Last change (ms).
    pub updated_at: i64,
}

pub(crate) fn job_from_row(r: &sqlx::sqlite::SqliteRow) -> Result<JobRow, sqlx::Error> {
    let state: String = r.try_get("state")?;
    Ok(JobRow {
        id: r.try_get("id")?,
        kind: r.try_get("kind")?,
        lane: r.try_get("lane")?,
        state: JobState::parse(&state).unwrap_or(JobState::Failed),
        priority: r.try_get("priority")?,
        asset: r.try_get("asset")?,
        input: r.try_get("input")?,
        attempts: r.try_get("attempts")?,
        max_attempts: r.try_get("max_attempts")?,
        run_at: r.try_get("run_at")?,
        lease_owner: r.try_get("lease_owner")?,
        lease_until: r.try_get("lease_until")?,
        cancel_requested: r.try_get::<i64, _>("cancel_requested")? != 0,
        progress: r.try_get("progress")?,
        progress_message: r.try_get("progress_message")?,
        error: r.try_get("error")?,
        created_at: r.try_get("created_at")?,
        started_at: r.try_get("started_at")?,
        finished_at: r.try_get("finished_at")?,
        updated_at: r.try_get("updated_at")?,
    })
}

/// Filters of a job listing.
#[derive(Debug, Clone, Default)]
pub struct JobFilter {
    /// Only this state.
    pub state: Option<JobState>,
    /// Only this kind.
    pub kind: Option<String>,
    /// Only this asset.
    pub asset: Option<String>,
}

/// What a cancel request did.
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// A queued job is now cancelled.
    Cancelled(JobRow),
    /// A running job was asked to stop; its worker will stop it.
    Requested(JobRow),
    /// The job had already finished.
    AlreadyFinished(JobRow),
    /// No such job.
    NotFound,
}

/// What a heartbeat learnt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heartbeat {
    /// The lease is extended; `cancel` says whether a user asked to stop.
    Alive {
        /// Cancel requested.
        cancel: bool,
    },
    /// The lease is no longer ours (expired and re-claimed, or the job was deleted).
    Lost,
}

/// What a completion did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Completion {
    /// The result (and the record's channels) are stored; the job succeeded.
    Stored,
    /// A cancel was requested meanwhile (by a user, or by deleting the job's record): the
    /// job is cancelled and its result discarded.
    Cancelled,
    /// The lease is no longer ours: nothing was written.
    LeaseLost,
}

/// How a failed attempt ends.
#[derive(Debug, Clone, PartialEq)]
pub enum FailAction {
    /// Back to the queue, not before `run_at` (ms).
    Retry {
        /// Earliest next claim (ms).
        run_at: i64,
    },
    /// Final failure.
    Fail,
}

impl Store {
    /// Reads a job (reader pool).
    pub async fn get_job(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let row = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE id = ?1"
        ))
        .bind(id)
        .fetch_optional(&mut *self.read().await?)
        .await?;
        Ok(row.map(|r| job_from_row(&r)).transpose()?)
    }

    /// Reads a job through the writer (sees the writer's own latest commit).
    pub(crate) async fn get_job_writer(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let row = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE id = ?1"
        ))
        .bind(id)
        .fetch_optional(self.writer())
        .await?;
        Ok(row.map(|r| job_from_row(&r)).transpose()?)
    }

    /// Lists jobs newest first, after the cursor (an id), at most `limit`.
    pub async fn list_jobs(
        &self,
        filter: &JobFilter,
        before: Option<&str>,
        limit: i64,
    ) -> Result<Vec<JobRow>, StoreError> {
        let rows = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE (?1 IS NULL OR state = ?1) AND (?2 IS NULL OR kind = ?2) AND (?3 IS NULL OR asset = ?3) AND (?4 IS NULL OR id < ?4) ORDER BY id DESC LIMIT ?5"
        ))
        .bind(filter.state.map(JobState::as_str))
        .bind(&filter.kind)
        .bind(&filter.asset)
        .bind(before)
        .bind(limit)
        .fetch_all(&mut *self.read().await?)
        .await?;
        Ok(rows.iter().map(job_from_row).collect::<Result<_, _>>()?)
    }

    /// Job counts per state.
    pub async fn count_by_state(&self) -> Result<Vec<(JobState, i64)>, StoreError> {
        let rows = sqlx::query("SELECT state, COUNT(*) AS n FROM jobs GROUP BY state")
            .fetch_all(&mut *self.read().await?)
            .await?;
        let mut out: Vec<(JobState, i64)> = JobState::ALL.iter().map(|s| (*s, 0)).collect();
        for r in rows {
            let s: String = r.try_get("state")?;
            let n: i64 = r.try_get("n")?;
            if let Some(e) = out.iter_mut().find(|(st, _)| st.as_str() == s) {
                e.1 = n;
            }
        }
        Ok(out)
    }

    /// Queued jobs in all and of `asset`, counting at most `cap` of each (the queue limits
    /// only need to know whether a limit is reached, so the count stops there).
    pub async fn queue_depth(
        &self,
        asset: Option<&str>,
        cap: i64,
    ) -> Result<QueueDepth, StoreError> {
        let row = sqlx::query(
            "SELECT (SELECT COUNT(*) FROM (SELECT 1 FROM jobs WHERE state = 'queued' LIMIT ?1)) AS q, (SELECT COUNT(*) FROM (SELECT 1 FROM jobs INDEXED BY jobs_queued_asset WHERE state = 'queued' AND asset = ?2 LIMIT ?1)) AS qa",
        )
        .bind(cap)
        .bind(asset)
        .fetch_one(&mut *self.read().await?)
        .await?;
        Ok(QueueDepth {
            queued: row.try_get("q")?,
            queued_for_asset: row.try_get("qa")?,
        })
    }

    /// Extends the lease and records progress, fenced by owner and attempt; reports whether
    /// a cancel was requested.
    pub async fn heartbeat(
        &self,
        id: &str,
        owner: &str,
        attempt: i64,
        lease_ms: i64,
        progress: Option<(f64, &str)>,
    ) -> Result<Heartbeat, StoreError> {
        let now = now_ms();
        let row = sqlx::query(
            "UPDATE jobs SET lease_until = ?1, progress = COALESCE(?2, progress), progress_message = COALESCE(?3, progress_message), updated_at = ?4 WHERE id = ?5 AND lease_owner = ?6 AND attempts = ?7 AND state = 'running' RETURNING cancel_requested",
        )
        .bind(now + lease_ms)
        .bind(progress.map(|p| p.0.clamp(0.0, 1.0)))
        .bind(progress.map(|p| p.1))
        .bind(now)
        .bind(id)
        .bind(owner)
        .bind(attempt)
        .fetch_optional(self.writer())
        .await?;
        Ok(match row {
            Some(r) => Heartbeat::Alive {
                cancel: r.try_get::<i64, _>("cancel_requested")? != 0,
            },
            None => Heartbeat::Lost,
        })
    }

    /// Fails an attempt (fenced): retried later or failed for good. A job whose cancel was
    /// requested is cancelled instead of retried. Returns false if the lease was lost.
    pub async fn fail(
        &self,
        id: &str,
        owner: &str,
        attempt: i64,
        error: &serde_json::Value,
        action: FailAction,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let q = match action {
            FailAction::Retry { run_at } => sqlx::query(
                "UPDATE jobs SET state = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END, finished_at = CASE WHEN cancel_requested = 1 THEN ?3 ELSE finished_at END, run_at = ?1, lease_owner = NULL, lease_until = NULL, error = ?2, updated_at = ?3 WHERE id = ?4 AND lease_owner = ?5 AND attempts = ?6 AND state = 'running'",
            )
            .bind(run_at),
            FailAction::Fail => sqlx::query(
                "UPDATE jobs SET state = 'failed', finished_at = ?1, lease_owner = NULL, lease_until = NULL, error = ?2, updated_at = ?3 WHERE id = ?4 AND lease_owner = ?5 AND attempts = ?6 AND state = 'running'",
            )
            .bind(now),
        };
        let done = q
            .bind(error.to_string())
            .bind(now)
            .bind(id)
            .bind(owner)
            .bind(attempt)
            .execute(self.writer())
            .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Marks a running job cancelled (fenced), after its worker stopped it.
    pub async fn mark_cancelled(
        &self,
        id: &str,
        owner: &str,
        attempt: i64,
    ) -> Result<bool, StoreError> {
        self.fenced(
            "UPDATE jobs SET state = 'cancelled', finished_at = ?1, lease_owner = NULL, lease_until = NULL, updated_at = ?1 WHERE id = ?2 AND lease_owner = ?3 AND attempts = ?4 AND state = 'running'",
            id,
            owner,
            attempt,
        )
        .await
    }

    /// Gives a running job back to the queue without counting the attempt (graceful
    /// shutdown).
    pub async fn release(&self, id: &str, owner: &str, attempt: i64) -> Result<bool, StoreError> {
        self.fenced(
            "UPDATE jobs SET state = 'queued', attempts = attempts - 1, lease_owner = NULL, lease_until = NULL, progress = 0, progress_message = 'released at shutdown', updated_at = ?1 WHERE id = ?2 AND lease_owner = ?3 AND attempts = ?4 AND state = 'running'",
            id,
            owner,
            attempt,
        )
        .await
    }

    /// Runs an update fenced by lease owner and attempt (binds ?1 now, ?2 id, ?3 owner,
    /// ?4 attempt); true when it applied.
    async fn fenced(
        &self,
        sql: &'static str,
        id: &str,
        owner: &str,
        attempt: i64,
    ) -> Result<bool, StoreError> {
        let done = sqlx::query(sql)
            .bind(now_ms())
            .bind(id)
            .bind(owner)
            .bind(attempt)
            .execute(self.writer())
            .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Re-queues running jobs whose lease expired (their worker died); jobs out of attempts
    /// fail, and jobs whose cancel was requested are cancelled. Returns how many jobs were
    /// rescued.
    pub async fn requeue_expired(&self) -> Result<u64, StoreError> {
        let now = now_ms();
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        let cancelled = sqlx::query(
            "UPDATE jobs SET state = 'cancelled', finished_at = ?1, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled (its worker stopped before it could stop the job)', updated_at = ?1 WHERE state = 'running' AND lease_until < ?1 AND cancel_requested = 1",
        )
        .bind(now)
        .execute(&mut *tx)
        .await?;
        let failed = sqlx::query(
            "UPDATE jobs SET state = 'failed', finished_at = ?1, lease_owner = NULL, lease_until = NULL, updated_at = ?1, error = json_object('title', 'lease expired', 'detail', 'the worker stopped heartbeating on the last allowed attempt (crash or kill)', 'kind', 'lease') WHERE state = 'running' AND lease_until < ?1 AND attempts >= max_attempts",
        )
        .bind(now)
        .execute(&mut *tx)
        .await?;
        let requeued = sqlx::query(
            "UPDATE jobs SET state = 'queued', lease_owner = NULL, lease_until = NULL, progress_message = 'requeued after an expired lease', updated_at = ?1 WHERE state = 'running' AND lease_until < ?1",
        )
        .bind(now)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(requeued.rows_affected() + failed.rows_affected() + cancelled.rows_affected())
    }

    /// Cancels a queued job at once, or asks a running one to stop.
    pub async fn request_cancel(&self, id: &str) -> Result<CancelOutcome, StoreError> {
        let now = now_ms();
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        let state: Option<String> = sqlx::query_scalar("SELECT state FROM jobs WHERE id = ?1")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        let Some(state) = state.and_then(|s| JobState::parse(&s)) else {
            return Ok(CancelOutcome::NotFound);
        };
        match state {
            JobState::Queued => {
                sqlx::query("UPDATE jobs SET state = 'cancelled', cancel_requested = 1, finished_at = ?1, updated_at = ?1 WHERE id = ?2")
                    .bind(now)
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
            }
            JobState::Running => {
                sqlx::query("UPDATE jobs SET cancel_requested = 1, updated_at = ?1 WHERE id = ?2")
                    .bind(now)
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
            }
            _ => {}
        }
        tx.commit().await?;
        let job = self
            .get_job_writer(id)
            .await?
            .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
        Ok(match state {
            JobState::Queued => CancelOutcome::Cancelled(job),
            JobState::Running => CancelOutcome::Requested(job),
            _ => CancelOutcome::AlreadyFinished(job),
        })
    }

    /// The result of a succeeded job.
    pub async fn job_result(&self, id: &str) -> Result<Option<String>, StoreError> {
        Ok(
            sqlx::query_scalar("SELECT result FROM job_results WHERE job_id = ?1")
                .bind(id)
                .fetch_optional(&mut *self.read().await?)
                .await?,
        )
    }
}

/// A job read inside a write transaction.
pub(crate) async fn get_job_in(
    conn: &mut sqlx::SqliteConnection,
    id: &str,
) -> Result<Option<JobRow>, StoreError> {
    let row = sqlx::query(concat!(
        "SELECT ",
        job_columns!(),
        " FROM jobs WHERE id = ?1"
    ))
    .bind(id)
    .fetch_optional(&mut *conn)
    .await?;
    Ok(row.map(|r| job_from_row(&r)).transpose()?)
}

/// The claim inside a write transaction: the best due job of each allowed lane, each found
/// at the head of its own range of the `jobs_claim` index, then the better of the two.
pub(crate) async fn claim_in(
    conn: &mut sqlx::SqliteConnection,
    owner: &str,
    lease_ms: i64,
    lanes: ClaimLanes,
) -> Result<Option<JobRow>, StoreError> {
    let now = now_ms();
    let row = sqlx::query(concat!(
        "UPDATE jobs SET state = 'running', attempts = attempts + 1, lease_owner = ?1, lease_until = ?2, started_at = COALESCE(started_at, ?3), updated_at = ?3 WHERE id = (SELECT id FROM (",
        "SELECT * FROM (SELECT id, priority, run_at FROM jobs WHERE state = 'queued' AND lane = 'short' AND run_at <= ?3 ORDER BY priority DESC, run_at, id LIMIT 1) ",
        "UNION ALL SELECT * FROM (SELECT id, priority, run_at FROM jobs WHERE state = 'queued' AND lane = 'long' AND ?4 AND run_at <= ?3 ORDER BY priority DESC, run_at, id LIMIT 1)",
        ") ORDER BY priority DESC, run_at, id LIMIT 1) RETURNING ",
        job_columns!()
    ))
    .bind(owner)
    .bind(now + lease_ms)
    .bind(now)
    .bind(lanes == ClaimLanes::Any)
    .fetch_optional(&mut *conn)
    .await?;
    Ok(row.map(|r| job_from_row(&r)).transpose()?)
}
