//! The job queue's table, apart from the claim, the submission and the completion
//! ([`super::claim`], [`super::submission`], [`super::completion`]): reads, the fenced
//! writes of an attempt's outcome, cancellation, and the rescue of expired leases.

use sqlx::postgres::PgPool;
use sqlx::Row;

use super::family;
use super::fence;
use super::job_row::{job_by_id, job_from_row};
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::{
    CancelOutcome, FailAction, Heartbeat, JobFilter, JobRow, JobState, QueueDepth,
};

/// A limit as PostgreSQL takes it: SQLite reads a negative `LIMIT` as none, PostgreSQL
/// refuses it, and takes NULL for none.
pub(super) fn limit(n: i64) -> Option<i64> {
    (n >= 0).then_some(n)
}

/// The state of a job by id.
const JOB_STATE: &str = "SELECT state FROM jobs WHERE id = $1";

/// The state of a job, if it exists.
pub(super) async fn job_state(pool: &PgPool, id: &str) -> Result<Option<JobState>, StoreError> {
    let s: Option<String> = sqlx::query_scalar(JOB_STATE)
        .bind(id)
        .fetch_optional(pool)
        .await?;
    Ok(s.and_then(|s| JobState::parse(&s)))
}

/// [`list_jobs`]: $1 state, $2 kind, $3 asset, $6 parent (each NULL for any), $4 cursor,
/// $5 limit.
const LIST_JOBS: &str = concat!(
    "SELECT ",
    job_columns!(),
    " FROM jobs WHERE ($1::text IS NULL OR state = $1) AND ($2::text IS NULL OR kind = $2) AND ($3::text IS NULL OR asset = $3) AND ($4::text IS NULL OR id < $4) AND ($6::text IS NULL OR parent_id = $6) ORDER BY id DESC LIMIT $5"
);

/// Lists jobs newest first, after the cursor (an id), at most `limit`.
pub(super) async fn list_jobs(
    pool: &PgPool,
    filter: &JobFilter,
    before: Option<&str>,
    n: i64,
) -> Result<Vec<JobRow>, StoreError> {
    let rows = sqlx::query(LIST_JOBS)
        .bind(filter.state.map(JobState::as_str))
        .bind(&filter.kind)
        .bind(&filter.asset)
        .bind(before)
        .bind(limit(n))
        .bind(&filter.parent)
        .fetch_all(pool)
        .await?;
    Ok(rows.iter().map(job_from_row).collect::<Result<_, _>>()?)
}

/// Job counts of the states that have jobs.
const COUNT_BY_STATE: &str = "SELECT state, COUNT(*) AS n FROM jobs GROUP BY state";

/// Job counts per state, in [`JobState::ALL`]'s order.
pub(super) async fn count_by_state(pool: &PgPool) -> Result<Vec<(JobState, i64)>, StoreError> {
    let rows = sqlx::query(COUNT_BY_STATE).fetch_all(pool).await?;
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

/// [`queue_depth`]: $1 the cap, $2 the asset.
const QUEUE_DEPTH: &str = "SELECT (SELECT COUNT(*) FROM (SELECT 1 FROM jobs WHERE state = 'queued' LIMIT $1) q) AS q, (SELECT COUNT(*) FROM (SELECT 1 FROM jobs WHERE state = 'queued' AND asset = $2 LIMIT $1) qa) AS qa";

/// Queued jobs in all and of `asset`, counting at most `cap` of each.
pub(super) async fn queue_depth(
    pool: &PgPool,
    asset: Option<&str>,
    cap: i64,
) -> Result<QueueDepth, StoreError> {
    let row = sqlx::query(QUEUE_DEPTH)
        .bind(limit(cap))
        .bind(asset)
        .fetch_one(pool)
        .await?;
    Ok(QueueDepth {
        queued: row.try_get("q")?,
        queued_for_asset: row.try_get("qa")?,
    })
}

/// [`heartbeat`]: after the fence, $4 the lease end, $5 the progress and $6 its message
/// (each NULL to keep the stored one), $7 now.
const HEARTBEAT: &str = concat!(
    "UPDATE jobs SET lease_until = $4, progress = COALESCE($5, progress), progress_message = COALESCE($6, progress_message), updated_at = $7 WHERE ",
    lease_fence!(),
    " RETURNING cancel_requested, parent_id"
);

/// Extends the lease and records progress, fenced by owner and attempt; reports whether
/// a cancel was requested.
pub(super) async fn heartbeat(
    pool: &PgPool,
    id: &str,
    owner: &str,
    attempt: i64,
    lease_ms: i64,
    progress: Option<(f64, &str)>,
) -> Result<Heartbeat, StoreError> {
    let now = now_ms();
    let row = fence::bind(sqlx::query(HEARTBEAT), id, owner, attempt)
        .bind(now + lease_ms)
        .bind(progress.map(|p| p.0.clamp(0.0, 1.0)))
        .bind(progress.map(|p| p.1))
        .bind(now)
        .fetch_optional(pool)
        .await?;
    let Some(r) = row else {
        return Ok(Heartbeat::Lost);
    };
    let mut cancel: bool = r.try_get("cancel_requested")?;
    // A child's progress moves its parent's (advisory: a statement of its own), and a child
    // whose parent ended stops ([`family`]'s locks may have skipped it).
    if let Some(parent) = r.try_get::<Option<String>, _>("parent_id")? {
        if let Some((_, message)) = progress {
            let mut conn = pool.acquire().await?;
            family::progress(&mut conn, &parent, Some(message), now).await?;
        }
        cancel = cancel || family::parent_ended(pool, &parent).await?;
    }
    Ok(Heartbeat::Alive { cancel })
}

/// [`fail`] with a retry: after the fence, $4 the error, $5 now, $6 the earliest next
/// claim. A job whose cancel was requested ends cancelled instead.
const FAIL_RETRY: &str = concat!(
    "UPDATE jobs SET run_at = $6, error = $4, finished_at = CASE WHEN cancel_requested THEN $5 ELSE finished_at END, updated_at = $5, state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END, lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!(),
    " RETURNING parent_id"
);

/// [`fail`] for good: after the fence, $4 the error, $5 now.
const FAIL: &str = concat!(
    "UPDATE jobs SET error = $4, finished_at = $5, updated_at = $5, state = 'failed', lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!(),
    " RETURNING parent_id"
);

/// Fails an attempt (fenced): retried later or failed for good. A job whose cancel was
/// requested is cancelled instead of retried. Returns false if the lease was lost.
pub(super) async fn fail(
    pool: &PgPool,
    id: &str,
    owner: &str,
    attempt: i64,
    error: &serde_json::Value,
    action: FailAction,
) -> Result<bool, StoreError> {
    let sql = match action {
        FailAction::Retry { .. } => FAIL_RETRY,
        FailAction::Fail => FAIL,
    };
    let q = fence::bind(sqlx::query(sql), id, owner, attempt)
        .bind(error.to_string())
        .bind(now_ms());
    let q = match action {
        FailAction::Retry { run_at } => q.bind(run_at),
        FailAction::Fail => q,
    };
    let mut tx = pool.begin().await?;
    let row = q.fetch_optional(&mut *tx).await?;
    let held = settle_child(&mut tx, row, id, now_ms()).await?;
    tx.commit().await?;
    Ok(held)
}

/// After a fenced write that returned the job's `parent_id` (no row: the fence failed), in
/// its transaction: a child's parent follows. True when the fence held.
async fn settle_child(
    tx: &mut sqlx::PgTransaction<'_>,
    row: Option<sqlx::postgres::PgRow>,
    id: &str,
    now: i64,
) -> Result<bool, StoreError> {
    let Some(row) = row else {
        return Ok(false);
    };
    if row.try_get::<Option<String>, _>("parent_id")?.is_some() {
        family::after_child(tx, id, now).await?;
    }
    Ok(true)
}

/// [`mark_cancelled`]: after the fence, $4 now.
const MARK_CANCELLED: &str = concat!(
    "UPDATE jobs SET finished_at = $4, updated_at = $4, state = 'cancelled', lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!(),
    " RETURNING parent_id"
);

/// Marks a running job cancelled (fenced), after its worker stopped it.
pub(super) async fn mark_cancelled(
    pool: &PgPool,
    id: &str,
    owner: &str,
    attempt: i64,
) -> Result<bool, StoreError> {
    let now = now_ms();
    let q = fence::bind(sqlx::query(MARK_CANCELLED), id, owner, attempt).bind(now);
    let mut tx = pool.begin().await?;
    let row = q.fetch_optional(&mut *tx).await?;
    let held = settle_child(&mut tx, row, id, now).await?;
    tx.commit().await?;
    Ok(held)
}

/// [`release`]: after the fence (which reads the attempt before it is given back), $4 now.
const RELEASE: &str = concat!(
    "UPDATE jobs SET updated_at = $4, state = 'queued', attempts = attempts - 1, lease_owner = NULL, lease_until = NULL, progress = 0, progress_message = 'released at shutdown' WHERE ",
    lease_fence!()
);

/// Gives a running job back to the queue without counting the attempt (graceful
/// shutdown).
pub(super) async fn release(
    pool: &PgPool,
    id: &str,
    owner: &str,
    attempt: i64,
) -> Result<bool, StoreError> {
    let q = fence::bind(sqlx::query(RELEASE), id, owner, attempt).bind(now_ms());
    Ok(q.execute(pool).await?.rows_affected() == 1)
}

/// [`requeue_expired`], first: expired jobs whose cancel was requested end cancelled.
const EXPIRED_CANCEL: &str = "UPDATE jobs SET state = 'cancelled', finished_at = $1, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled (its worker stopped before it could stop the job)', updated_at = $1 WHERE state = 'running' AND lease_until < $1 AND cancel_requested RETURNING id, parent_id";

/// [`requeue_expired`], second: expired jobs out of attempts fail, with $2 the error.
const EXPIRED_FAIL: &str = "UPDATE jobs SET state = 'failed', finished_at = $1, lease_owner = NULL, lease_until = NULL, updated_at = $1, error = $2 WHERE state = 'running' AND lease_until < $1 AND attempts >= max_attempts RETURNING id, parent_id";

/// The error of a job whose lease expired on its last attempt: the text SQLite's
/// `json_object` writes for it, so both backends store the same bytes.
const LEASE_EXPIRED_ERROR: &str = r#"{"title":"lease expired","detail":"the worker stopped heartbeating on the last allowed attempt (crash or kill)","kind":"lease"}"#;

/// [`requeue_expired`], last: the other expired jobs go back to the queue.
const EXPIRED_REQUEUE: &str = "UPDATE jobs SET state = 'queued', lease_owner = NULL, lease_until = NULL, progress_message = 'requeued after an expired lease', updated_at = $1 WHERE state = 'running' AND lease_until < $1 RETURNING id, parent_id";

/// Re-queues running jobs whose lease expired (their worker died), in one transaction;
/// jobs out of attempts fail, and jobs whose cancel was requested are cancelled. Returns
/// how many jobs were rescued.
pub(super) async fn requeue_expired(pool: &PgPool) -> Result<u64, StoreError> {
    let now = now_ms();
    let mut tx = pool.begin().await?;
    let mut rescued = Vec::new();
    let steps = [
        (EXPIRED_CANCEL, None),
        (EXPIRED_FAIL, Some(LEASE_EXPIRED_ERROR)),
        (EXPIRED_REQUEUE, None),
    ];
    for (sql, error) in steps {
        let q = sqlx::query(sql).bind(now);
        let q = match error {
            Some(e) => q.bind(e),
            None => q,
        };
        for r in q.fetch_all(&mut *tx).await? {
            let parent: Option<String> = r.try_get("parent_id")?;
            rescued.push((r.try_get::<String, _>("id")?, parent.is_some()));
        }
    }
    for (id, _) in rescued.iter().filter(|(_, child)| *child) {
        family::after_child(&mut tx, id, now).await?;
    }
    tx.commit().await?;
    Ok(rescued.len() as u64)
}

/// [`request_cancel`]: the job, its row locked until the end of the transaction.
const LOCK_JOB: &str = concat!(
    "SELECT ",
    job_columns!(),
    " FROM jobs WHERE id = $1 FOR UPDATE"
);

/// [`request_cancel`] of a queued job: $1 now, $2 the job.
const CANCEL_QUEUED: &str = "UPDATE jobs SET state = 'cancelled', cancel_requested = TRUE, finished_at = $1, updated_at = $1 WHERE id = $2";

/// [`request_cancel`] of a running job: $1 now, $2 the job.
const CANCEL_RUNNING: &str =
    "UPDATE jobs SET cancel_requested = TRUE, updated_at = $1 WHERE id = $2";

/// Cancels a queued job (or a parent waiting for its children, with its children) at once,
/// or asks a running one to stop. A child cancelled at once ends its parent.
pub(super) async fn request_cancel(pool: &PgPool, id: &str) -> Result<CancelOutcome, StoreError> {
    let now = now_ms();
    let mut tx = pool.begin().await?;
    let row = sqlx::query(LOCK_JOB)
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?;
    let Some(job) = row.map(|r| job_from_row(&r)).transpose()? else {
        return Ok(CancelOutcome::NotFound);
    };
    let state = if job.waits_for_children() {
        let message = "cancelled; its child jobs with it";
        family::end(&mut tx, id, JobState::Cancelled, None, message, now).await?;
        JobState::Queued
    } else {
        let update = match job.state {
            JobState::Queued => Some(CANCEL_QUEUED),
            JobState::Running => Some(CANCEL_RUNNING),
            _ => None,
        };
        if let Some(sql) = update {
            sqlx::query(sql)
                .bind(now)
                .bind(id)
                .execute(&mut *tx)
                .await?;
        }
        if job.state == JobState::Queued {
            family::after_child(&mut tx, id, now).await?;
        }
        job.state
    };
    let job = job_by_id(&mut *tx, id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    tx.commit().await?;
    Ok(match state {
        JobState::Queued => CancelOutcome::Cancelled(job),
        JobState::Running => CancelOutcome::Requested(job),
        _ => CancelOutcome::AlreadyFinished(job),
    })
}

/// The result of a job by id.
const JOB_RESULT: &str = "SELECT result FROM job_results WHERE job_id = $1";

/// The result of a succeeded job.
pub(super) async fn job_result(pool: &PgPool, id: &str) -> Result<Option<String>, StoreError> {
    Ok(sqlx::query_scalar(JOB_RESULT)
        .bind(id)
        .fetch_optional(pool)
        .await?)
}

/// Reads a job.
pub(super) async fn get_job(pool: &PgPool, id: &str) -> Result<Option<JobRow>, StoreError> {
    job_by_id(pool, id).await
}
