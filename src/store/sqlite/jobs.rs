//! The job queue's table, apart from the group-committed writes ([`super::claim`],
//! [`super::submission`], [`super::completion`]): reads, the fenced writes of an attempt's
//! outcome, cancellation, and the rescue of expired leases.

use sqlx::Row;

use super::family;
use super::fence;
use super::job_row::{job_by_id, job_from_row};
use super::pools::Pools;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::{
    CancelOutcome, FailAction, Heartbeat, JobFilter, JobRow, JobState, QueueDepth,
};

/// Reads a job (reader pool).
pub(super) async fn get_job(db: &Pools, id: &str) -> Result<Option<JobRow>, StoreError> {
    job_by_id(&mut *db.read().await?, id).await
}

/// The state of a job by id.
const JOB_STATE: &str = "SELECT state FROM jobs WHERE id = ?1";

/// The state of a job, if it exists.
pub(super) async fn job_state(db: &Pools, id: &str) -> Result<Option<JobState>, StoreError> {
    let s: Option<String> = sqlx::query_scalar(JOB_STATE)
        .bind(id)
        .fetch_optional(&mut *db.read().await?)
        .await?;
    Ok(s.and_then(|s| JobState::parse(&s)))
}

/// [`list_jobs`]: ?1 state, ?2 kind, ?3 asset, ?6 parent (each NULL for any), ?4 cursor,
/// ?5 limit.
const LIST_JOBS: &str = concat!(
    "SELECT ",
    job_columns!(),
    " FROM jobs WHERE (?1 IS NULL OR state = ?1) AND (?2 IS NULL OR kind = ?2) AND (?3 IS NULL OR asset = ?3) AND (?4 IS NULL OR id < ?4) AND (?6 IS NULL OR parent_id = ?6) ORDER BY id DESC LIMIT ?5"
);

/// Lists jobs newest first, after the cursor (an id), at most `limit`.
pub(super) async fn list_jobs(
    db: &Pools,
    filter: &JobFilter,
    before: Option<&str>,
    limit: i64,
) -> Result<Vec<JobRow>, StoreError> {
    let rows = sqlx::query(LIST_JOBS)
        .bind(filter.state.map(JobState::as_str))
        .bind(&filter.kind)
        .bind(&filter.asset)
        .bind(before)
        .bind(limit)
        .bind(&filter.parent)
        .fetch_all(&mut *db.read().await?)
        .await?;
    Ok(rows.iter().map(job_from_row).collect::<Result<_, _>>()?)
}

/// Job counts of the states that have jobs.
const COUNT_BY_STATE: &str = "SELECT state, COUNT(*) AS n FROM jobs GROUP BY state";

/// Job counts per state.
pub(super) async fn count_by_state(db: &Pools) -> Result<Vec<(JobState, i64)>, StoreError> {
    let rows = sqlx::query(COUNT_BY_STATE)
        .fetch_all(&mut *db.read().await?)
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

/// [`queue_depth`]: ?1 the cap, ?2 the asset.
const QUEUE_DEPTH: &str = "SELECT (SELECT COUNT(*) FROM (SELECT 1 FROM jobs WHERE state = 'queued' LIMIT ?1)) AS q, (SELECT COUNT(*) FROM (SELECT 1 FROM jobs INDEXED BY jobs_queued_asset WHERE state = 'queued' AND asset = ?2 LIMIT ?1)) AS qa";

/// Queued jobs in all and of `asset`, counting at most `cap` of each (the count stops
/// there).
pub(super) async fn queue_depth(
    db: &Pools,
    asset: Option<&str>,
    cap: i64,
) -> Result<QueueDepth, StoreError> {
    let row = sqlx::query(QUEUE_DEPTH)
        .bind(cap)
        .bind(asset)
        .fetch_one(&mut *db.read().await?)
        .await?;
    Ok(QueueDepth {
        queued: row.try_get("q")?,
        queued_for_asset: row.try_get("qa")?,
    })
}

/// [`heartbeat`]: the lease end, the progress and its message (each NULL to keep the stored
/// one), now, then the fence.
const HEARTBEAT: &str = concat!(
    "UPDATE jobs SET lease_until = ?, progress = COALESCE(?, progress), progress_message = COALESCE(?, progress_message), updated_at = ? WHERE ",
    lease_fence!(),
    " RETURNING cancel_requested, parent_id"
);

/// Extends the lease and records progress, fenced by owner and attempt; reports whether
/// a cancel was requested.
pub(super) async fn heartbeat(
    db: &Pools,
    id: &str,
    owner: &str,
    attempt: i64,
    lease_ms: i64,
    progress: Option<(f64, &str)>,
) -> Result<Heartbeat, StoreError> {
    let now = now_ms();
    let q = sqlx::query(HEARTBEAT)
        .bind(now + lease_ms)
        .bind(progress.map(|p| p.0.clamp(0.0, 1.0)))
        .bind(progress.map(|p| p.1))
        .bind(now);
    let row = fence::bind(q, id, owner, attempt)
        .fetch_optional(db.writer())
        .await?;
    let Some(r) = row else {
        return Ok(Heartbeat::Lost);
    };
    // A child's progress moves its parent's (advisory: a write of its own).
    if let (Some(parent), Some((_, message))) =
        (r.try_get::<Option<String>, _>("parent_id")?, progress)
    {
        let mut conn = db.writer().acquire().await?;
        family::progress(&mut conn, &parent, Some(message), now).await?;
    }
    Ok(Heartbeat::Alive {
        cancel: r.try_get::<i64, _>("cancel_requested")? != 0,
    })
}

/// [`fail`] with a retry: the earliest next claim, then as [`FAIL`]. A job whose cancel was
/// requested ends cancelled instead.
const FAIL_RETRY: &str = concat!(
    "UPDATE jobs SET run_at = ?, error = ?, finished_at = CASE WHEN cancel_requested = 1 THEN ? ELSE finished_at END, updated_at = ?, state = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END, lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!()
);

/// [`fail`] for good: the error, now (finished), now (updated), then the fence.
const FAIL: &str = concat!(
    "UPDATE jobs SET error = ?, finished_at = ?, updated_at = ?, state = 'failed', lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!()
);

/// Fails an attempt (fenced): retried later or failed for good. A job whose cancel was
/// requested is cancelled instead of retried. Returns false if the lease was lost.
pub(super) async fn fail(
    db: &Pools,
    id: &str,
    owner: &str,
    attempt: i64,
    error: &serde_json::Value,
    action: FailAction,
) -> Result<bool, StoreError> {
    let now = now_ms();
    let q = match action {
        FailAction::Retry { run_at } => sqlx::query(FAIL_RETRY).bind(run_at),
        FailAction::Fail => sqlx::query(FAIL),
    };
    let q = q.bind(error.to_string()).bind(now).bind(now);
    fenced_with_family(db, fence::bind(q, id, owner, attempt), id, now).await
}

/// Runs a fenced write of job `id`'s outcome and, when the fence held, its parent's step
/// ([`family::after_child`]), in one write transaction. False when the fence failed.
async fn fenced_with_family(
    db: &Pools,
    q: fence::SqliteQuery<'_>,
    id: &str,
    now: i64,
) -> Result<bool, StoreError> {
    let mut tx = db.writer().begin_with("BEGIN IMMEDIATE").await?;
    if q.execute(&mut *tx).await?.rows_affected() != 1 {
        return Ok(false);
    }
    family::after_child(&mut tx, id, now).await?;
    tx.commit().await?;
    Ok(true)
}

/// [`mark_cancelled`]: now (finished), now (updated), then the fence.
const MARK_CANCELLED: &str = concat!(
    "UPDATE jobs SET finished_at = ?, updated_at = ?, state = 'cancelled', lease_owner = NULL, lease_until = NULL WHERE ",
    lease_fence!()
);

/// Marks a running job cancelled (fenced), after its worker stopped it.
pub(super) async fn mark_cancelled(
    db: &Pools,
    id: &str,
    owner: &str,
    attempt: i64,
) -> Result<bool, StoreError> {
    let now = now_ms();
    let q = sqlx::query(MARK_CANCELLED).bind(now).bind(now);
    fenced_with_family(db, fence::bind(q, id, owner, attempt), id, now).await
}

/// [`release`]: now, then the fence (which reads the attempt before it is given back).
const RELEASE: &str = concat!(
    "UPDATE jobs SET updated_at = ?, state = 'queued', attempts = attempts - 1, lease_owner = NULL, lease_until = NULL, progress = 0, progress_message = 'released at shutdown' WHERE ",
    lease_fence!()
);

/// Gives a running job back to the queue without counting the attempt (graceful
/// shutdown).
pub(super) async fn release(
    db: &Pools,
    id: &str,
    owner: &str,
    attempt: i64,
) -> Result<bool, StoreError> {
    let q = sqlx::query(RELEASE).bind(now_ms());
    let done = fence::bind(q, id, owner, attempt)
        .execute(db.writer())
        .await?;
    Ok(done.rows_affected() == 1)
}

/// [`requeue_expired`], first: expired jobs whose cancel was requested end cancelled.
const EXPIRED_CANCEL: &str = "UPDATE jobs SET state = 'cancelled', finished_at = ?1, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled (its worker stopped before it could stop the job)', updated_at = ?1 WHERE state = 'running' AND lease_until < ?1 AND cancel_requested = 1 RETURNING id, parent_id";

/// [`requeue_expired`], second: expired jobs out of attempts fail.
const EXPIRED_FAIL: &str = "UPDATE jobs SET state = 'failed', finished_at = ?1, lease_owner = NULL, lease_until = NULL, updated_at = ?1, error = json_object('title', 'lease expired', 'detail', 'the worker stopped heartbeating on the last allowed attempt (crash or kill)', 'kind', 'lease') WHERE state = 'running' AND lease_until < ?1 AND attempts >= max_attempts RETURNING id, parent_id";

/// [`requeue_expired`], last: the other expired jobs go back to the queue.
const EXPIRED_REQUEUE: &str = "UPDATE jobs SET state = 'queued', lease_owner = NULL, lease_until = NULL, progress_message = 'requeued after an expired lease', updated_at = ?1 WHERE state = 'running' AND lease_until < ?1 RETURNING id, parent_id";

/// Re-queues running jobs whose lease expired (their worker died); jobs out of attempts
/// fail, and jobs whose cancel was requested are cancelled. Returns how many jobs were
/// rescued.
pub(super) async fn requeue_expired(db: &Pools) -> Result<u64, StoreError> {
    let now = now_ms();
    let mut tx = db.writer().begin_with("BEGIN IMMEDIATE").await?;
    let mut rescued = Vec::new();
    for sql in [EXPIRED_CANCEL, EXPIRED_FAIL, EXPIRED_REQUEUE] {
        for r in sqlx::query(sql).bind(now).fetch_all(&mut *tx).await? {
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

/// [`request_cancel`] of a queued job: ?1 now, ?2 the job.
const CANCEL_QUEUED: &str = "UPDATE jobs SET state = 'cancelled', cancel_requested = 1, finished_at = ?1, updated_at = ?1 WHERE id = ?2";

/// [`request_cancel`] of a running job: ?1 now, ?2 the job.
const CANCEL_RUNNING: &str = "UPDATE jobs SET cancel_requested = 1, updated_at = ?1 WHERE id = ?2";

/// Cancels a queued job (or a parent waiting for its children, with its children) at once,
/// or asks a running one to stop. A child cancelled at once ends its parent.
pub(super) async fn request_cancel(db: &Pools, id: &str) -> Result<CancelOutcome, StoreError> {
    let now = now_ms();
    let mut tx = db.writer().begin_with("BEGIN IMMEDIATE").await?;
    let Some(job) = job_by_id(&mut *tx, id).await? else {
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
    tx.commit().await?;
    // Through the writer: it sees its own latest commit.
    let job = job_by_id(db.writer(), id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(match state {
        JobState::Queued => CancelOutcome::Cancelled(job),
        JobState::Running => CancelOutcome::Requested(job),
        _ => CancelOutcome::AlreadyFinished(job),
    })
}

/// The result of a job by id.
const JOB_RESULT: &str = "SELECT result FROM job_results WHERE job_id = ?1";

/// The result of a succeeded job.
pub(super) async fn job_result(db: &Pools, id: &str) -> Result<Option<String>, StoreError> {
    Ok(sqlx::query_scalar(JOB_RESULT)
        .bind(id)
        .fetch_optional(&mut *db.read().await?)
        .await?)
}
