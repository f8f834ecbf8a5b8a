//! Parents and children on SQLite ([`crate::store::Backend::submit_family`]): the family's
//! submission, what a change of a child's state does to its parent (run inside the
//! transaction of that change, after it: [`after_child`]), the cancellation of a waiting
//! parent, and the children's results. SQLite's single writer runs these transactions one
//! after another, so the last child's completion always sees its siblings' states.

use sqlx::{Row, SqliteConnection};

use super::job_row::job_by_id;
use super::pools::Pools;
use super::submission::seen_key;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::family::{
    parent_step, waiting_message, ParentStep, CANCELLED_WITH_PARENT, JOINING,
};
use crate::store::jobs::{JobState, NewJob};
use crate::store::records::{IdempotencyKey, SubmitOutcome};

/// The parent, waiting (`running` without a lease): ?1 id … ?7 max attempts, ?8 now,
/// ?9 its message.
const INSERT_PARENT: &str = "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, started_at, progress_message, created_at, updated_at) VALUES (?1, ?2, ?3, 'running', ?4, ?5, ?6, ?7, ?8, ?8, ?9, ?8, ?8)";

/// A child, queued: as [`INSERT_PARENT`], ?9 its parent.
const INSERT_CHILD: &str = "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, parent_id, created_at, updated_at) VALUES (?1, ?2, ?3, 'queued', ?4, ?5, ?6, ?7, ?8, ?9, ?8, ?8)";

/// The parent's Idempotency-Key.
const INSERT_KEY: &str = "INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) VALUES (?1, ?2, ?3, ?4, ?5)";

/// Submits a parent with its children under the parent's key, in one write transaction.
pub(super) async fn submit_family(
    db: &Pools,
    parent: &NewJob,
    children: &[NewJob],
    key: Option<&IdempotencyKey>,
) -> Result<SubmitOutcome, StoreError> {
    let now = now_ms();
    let mut tx = db.writer().begin_with("BEGIN IMMEDIATE").await?;
    if let Some(k) = key {
        if let Some(seen) = seen_key(&mut tx, k).await? {
            return Ok(seen);
        }
    }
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
        sqlx::query(INSERT_KEY)
            .bind(&k.key)
            .bind(&k.route)
            .bind(&k.fingerprint)
            .bind(&parent.id)
            .bind(now)
            .execute(&mut *tx)
            .await?;
    }
    let stored = job_by_id(&mut *tx, &parent.id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    tx.commit().await?;
    Ok(SubmitOutcome::Created(stored))
}

/// A child's parent, state and error.
const CHILD: &str =
    "SELECT parent_id, state, error FROM jobs WHERE id = ?1 AND parent_id IS NOT NULL";

/// The waiting parent's progress, the mean of its children's: ?1 the parent, ?2 the message
/// (NULL keeps it), ?3 now.
const PROGRESS: &str = "UPDATE jobs SET progress = (SELECT AVG(CASE WHEN state = 'succeeded' THEN 1.0 ELSE progress END) FROM jobs WHERE parent_id = ?1), progress_message = COALESCE(?2, progress_message), updated_at = ?3 WHERE id = ?1 AND state = 'running' AND lease_owner IS NULL";

/// The waiting parent, queued to join when every child succeeded: ?1 the parent, ?2 now,
/// ?3 the message.
const JOIN: &str = "UPDATE jobs SET state = 'queued', run_at = ?2, progress_message = ?3, updated_at = ?2 WHERE id = ?1 AND state = 'running' AND lease_owner IS NULL AND NOT EXISTS (SELECT 1 FROM jobs c WHERE c.parent_id = ?1 AND c.state <> 'succeeded')";

/// The waiting parent ends: ?1 the parent, ?2 the state, ?3 the error, ?4 now, ?5 the message.
const END: &str = "UPDATE jobs SET state = ?2, error = COALESCE(?3, error), cancel_requested = CASE WHEN ?2 = 'cancelled' THEN 1 ELSE cancel_requested END, finished_at = ?4, progress_message = ?5, updated_at = ?4 WHERE id = ?1 AND state = 'running' AND lease_owner IS NULL";

/// Its queued children end cancelled: ?1 the parent, ?2 now, ?3 the message.
const CANCEL_QUEUED_CHILDREN: &str = "UPDATE jobs SET state = 'cancelled', cancel_requested = 1, finished_at = ?2, progress_message = ?3, updated_at = ?2 WHERE parent_id = ?1 AND state = 'queued'";

/// Its running children are asked to stop: ?1 the parent, ?2 now.
const CANCEL_RUNNING_CHILDREN: &str =
    "UPDATE jobs SET cancel_requested = 1, updated_at = ?2 WHERE parent_id = ?1 AND state = 'running'";

/// After the state of job `child` changed (in the same transaction): its parent, if it
/// has one, follows ([`parent_step`]).
pub(super) async fn after_child(
    conn: &mut SqliteConnection,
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
    conn: &mut SqliteConnection,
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
    conn: &mut SqliteConnection,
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

/// The children's inputs and results, oldest first.
const CHILDREN_RESULTS: &str = "SELECT j.input, r.result FROM jobs j LEFT JOIN job_results r ON r.job_id = j.id WHERE j.parent_id = ?1 ORDER BY j.id";

/// The inputs and results of a parent's children, oldest first (one statement: one
/// snapshot).
pub(super) async fn children_results(
    db: &Pools,
    parent: &str,
) -> Result<Vec<(String, Option<String>)>, StoreError> {
    let rows = sqlx::query(CHILDREN_RESULTS)
        .bind(parent)
        .fetch_all(&mut *db.read().await?)
        .await?;
    rows.iter()
        .map(|r| Ok((r.try_get("input")?, r.try_get("result")?)))
        .collect()
}
