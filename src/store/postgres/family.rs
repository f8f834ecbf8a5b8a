//! Parents and children on PostgreSQL ([`crate::store::Backend::submit_family`]): the
//! family's submission, what a change of a child's state does to its parent (run inside the
//! transaction of that change, after it: [`after_child`]), the cancellation of a waiting
//! parent, and the children's results.
//!
//! Locks. A child's transaction has locked the child's row (its own update) before it locks
//! the parent's ([`LOCK_PARENT`]), so the completions of the last two children run one after
//! the other, and the second one's [`JOIN`] (a statement of its own, so under READ
//! COMMITTED a snapshot taken after the first committed) sees both succeeded: the parent is
//! queued exactly once. A transaction that holds the parent and must change the siblings
//! (an ending parent cancels them) takes only those not locked (`SKIP LOCKED`), so it never
//! waits for a sibling that may be waiting for the parent; a sibling skipped so is in its
//! own transition, which then finds the parent ended, and a running one is told to stop by
//! its next heartbeat ([`parent_ended`]).

use sqlx::postgres::{PgConnection, PgPool};
use sqlx::Row;

use super::job_row::job_by_id;
use super::submission::seen;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::family::{
    parent_step, waiting_message, ParentStep, CANCELLED_WITH_PARENT, JOINING,
};
use crate::store::jobs::{JobState, NewJob};
use crate::store::records::{IdempotencyKey, SubmitOutcome};

/// The parent, waiting (`running` without a lease): $1 id … $7 max attempts, $8 now,
/// $9 its message.
const INSERT_PARENT: &str = "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, started_at, progress_message, created_at, updated_at) VALUES ($1, $2, $3, 'running', $4, $5, $6, $7, $8, $8, $9, $8, $8)";

/// A child, queued: as [`INSERT_PARENT`], $9 its parent.
const INSERT_CHILD: &str = "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, parent_id, created_at, updated_at) VALUES ($1, $2, $3, 'queued', $4, $5, $6, $7, $8, $9, $8, $8)";

/// The parent's Idempotency-Key, unless another submission stored it first (then no row).
const INSERT_KEY: &str = "INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) VALUES ($1, $2, $3, $4, $5) ON CONFLICT (key, route) DO NOTHING RETURNING job_id";

/// Submits a parent with its children under the parent's key, in one transaction; the key
/// is taken as in [`super::submission`] (inserted last, `ON CONFLICT DO NOTHING`: a
/// submission that loses the race is rolled back and answered as after the winner).
pub(super) async fn submit_family(
    pool: &PgPool,
    parent: &NewJob,
    children: &[NewJob],
    key: Option<&IdempotencyKey>,
) -> Result<SubmitOutcome, StoreError> {
    if let Some(k) = key {
        if let Some(seen) = seen(pool, k).await? {
            return Ok(seen);
        }
    }
    let now = now_ms();
    let mut tx = pool.begin().await?;
    sqlx::query(INSERT_PARENT)
        .bind(&parent.id)
        .bind(&parent.kind)
        .bind(parent.lane)
        .bind(parent.priority)
        .bind(&parent.asset)
        .bind(parent.input.to_string())
        .bind(parent.max_attempts)
        .bind(now)
        .bind(waiting_message(children.len()))
        .execute(&mut *tx)
        .await?;
    for c in children {
        sqlx::query(INSERT_CHILD)
            .bind(&c.id)
            .bind(&c.kind)
            .bind(c.lane)
            .bind(c.priority)
            .bind(&c.asset)
            .bind(c.input.to_string())
            .bind(c.max_attempts)
            .bind(now)
            .bind(&parent.id)
            .execute(&mut *tx)
            .await?;
    }
    if let Some(k) = key {
        let inserted = sqlx::query(INSERT_KEY)
            .bind(&k.key)
            .bind(&k.route)
            .bind(&k.fingerprint)
            .bind(&parent.id)
            .bind(now)
            .fetch_optional(&mut *tx)
            .await?;
        if inserted.is_none() {
            tx.rollback().await?;
            return seen(pool, k)
                .await?
                .ok_or(StoreError::Db(sqlx::Error::RowNotFound));
        }
    }
    let stored = job_by_id(&mut *tx, &parent.id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    tx.commit().await?;
    Ok(SubmitOutcome::Created(stored))
}

/// A child's parent, state and error.
const CHILD: &str =
    "SELECT parent_id, state, error FROM jobs WHERE id = $1 AND parent_id IS NOT NULL";

/// The parent's row, locked until the end of the transaction.
const LOCK_PARENT: &str = "SELECT 1 FROM jobs WHERE id = $1 FOR UPDATE";

/// The waiting parent's progress, the mean of its children's: $1 the parent, $2 the message
/// (NULL keeps it), $3 now.
const PROGRESS: &str = "UPDATE jobs SET progress = (SELECT AVG(CASE WHEN state = 'succeeded' THEN 1.0 ELSE progress END) FROM jobs WHERE parent_id = $1), progress_message = COALESCE($2::text, progress_message), updated_at = $3 WHERE id = $1 AND state = 'running' AND lease_owner IS NULL";

/// The waiting parent, queued to join when every child succeeded: $1 the parent, $2 now,
/// $3 the message.
const JOIN: &str = "UPDATE jobs SET state = 'queued', run_at = $2, progress_message = $3, updated_at = $2 WHERE id = $1 AND state = 'running' AND lease_owner IS NULL AND NOT EXISTS (SELECT 1 FROM jobs c WHERE c.parent_id = $1 AND c.state <> 'succeeded')";

/// The waiting parent ends: $1 the parent, $2 the state, $3 the error, $4 now, $5 the message.
const END: &str = "UPDATE jobs SET state = $2::text, error = COALESCE($3, error), cancel_requested = (cancel_requested OR $2 = 'cancelled'), finished_at = $4, progress_message = $5, updated_at = $4 WHERE id = $1 AND state = 'running' AND lease_owner IS NULL";

/// Its queued children end cancelled: $1 the parent, $2 now, $3 the message.
const CANCEL_QUEUED_CHILDREN: &str = "UPDATE jobs SET state = 'cancelled', cancel_requested = TRUE, finished_at = $2, progress_message = $3, updated_at = $2 WHERE id IN (SELECT id FROM jobs WHERE parent_id = $1 AND state = 'queued' FOR UPDATE SKIP LOCKED)";

/// Its running children are asked to stop: $1 the parent, $2 now.
const CANCEL_RUNNING_CHILDREN: &str =
    "UPDATE jobs SET cancel_requested = TRUE, updated_at = $2 WHERE id IN (SELECT id FROM jobs WHERE parent_id = $1 AND state = 'running' FOR UPDATE SKIP LOCKED)";

/// After the state of job `child` changed (in the same transaction): its parent, if it
/// has one, follows ([`parent_step`]).
pub(super) async fn after_child(
    conn: &mut PgConnection,
    child: &str,
    now: i64,
) -> Result<(), StoreError> {
    let Some(row) = sqlx::query(CHILD)
        .bind(child)
        .fetch_optional(&mut *conn)
        .await?
    else {
        return Ok(());
    };
    let parent: String = row.try_get("parent_id")?;
    let state: String = row.try_get("state")?;
    let error: Option<String> = row.try_get("error")?;
    let Some(state) = JobState::parse(&state) else {
        return Ok(());
    };
    sqlx::query(LOCK_PARENT)
        .bind(&parent)
        .execute(&mut *conn)
        .await?;
    match parent_step(child, state, error.as_deref()) {
        ParentStep::Progress => progress(conn, &parent, None, now).await,
        ParentStep::Join => {
            progress(conn, &parent, None, now).await?;
            sqlx::query(JOIN)
                .bind(&parent)
                .bind(now)
                .bind(JOINING)
                .execute(&mut *conn)
                .await?;
            Ok(())
        }
        ParentStep::End {
            state,
            error,
            message,
        } => end(conn, &parent, state, error.as_deref(), &message, now)
            .await
            .map(drop),
    }
}

/// The waiting parent's progress, with `message` when given.
pub(super) async fn progress(
    conn: &mut PgConnection,
    parent: &str,
    message: Option<&str>,
    now: i64,
) -> Result<(), StoreError> {
    sqlx::query(PROGRESS)
        .bind(parent)
        .bind(message)
        .bind(now)
        .execute(&mut *conn)
        .await?;
    Ok(())
}

/// Ends a waiting parent in `state` and cancels its children; false (nothing changed) when
/// it was not waiting.
pub(super) async fn end(
    conn: &mut PgConnection,
    parent: &str,
    state: JobState,
    error: Option<&str>,
    message: &str,
    now: i64,
) -> Result<bool, StoreError> {
    let ended = sqlx::query(END)
        .bind(parent)
        .bind(state.as_str())
        .bind(error)
        .bind(now)
        .bind(message)
        .execute(&mut *conn)
        .await?;
    if ended.rows_affected() == 0 {
        return Ok(false);
    }
    sqlx::query(CANCEL_QUEUED_CHILDREN)
        .bind(parent)
        .bind(now)
        .bind(CANCELLED_WITH_PARENT)
        .execute(&mut *conn)
        .await?;
    sqlx::query(CANCEL_RUNNING_CHILDREN)
        .bind(parent)
        .bind(now)
        .execute(&mut *conn)
        .await?;
    Ok(true)
}

/// Whether the parent of a child has ended (failed or cancelled): $1 the parent.
const PARENT_ENDED: &str =
    "SELECT EXISTS (SELECT 1 FROM jobs WHERE id = $1 AND state IN ('failed', 'cancelled'))";

/// Whether a child's parent has ended, so the child should stop (its heartbeat asks).
pub(super) async fn parent_ended(pool: &PgPool, parent: &str) -> Result<bool, StoreError> {
    Ok(sqlx::query_scalar(PARENT_ENDED)
        .bind(parent)
        .fetch_one(pool)
        .await?)
}

/// The children's inputs and results, oldest first.
const CHILDREN_RESULTS: &str = "SELECT j.input, r.result FROM jobs j LEFT JOIN job_results r ON r.job_id = j.id WHERE j.parent_id = $1 ORDER BY j.id";

/// The inputs and results of a parent's children, oldest first (one statement: one
/// snapshot).
pub(super) async fn children_results(
    pool: &PgPool,
    parent: &str,
) -> Result<Vec<(String, Option<String>)>, StoreError> {
    let rows = sqlx::query(CHILDREN_RESULTS)
        .bind(parent)
        .fetch_all(pool)
        .await?;
    rows.iter()
        .map(|r| Ok((r.try_get("input")?, r.try_get("result")?)))
        .collect()
}
