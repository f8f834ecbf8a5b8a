//! A job as a row of the `jobs` table: its decoding, and the one statement that reads a job
//! by id (through the pool or inside a transaction).

use sqlx::postgres::PgRow;
use sqlx::{PgExecutor, Row};

use crate::store::error::StoreError;
use crate::store::jobs::{JobRow, JobState};

/// A job by id.
const SELECT_JOB: &str = concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = $1");

/// Reads a job through `conn`.
pub(super) async fn job_by_id<'c>(
    conn: impl PgExecutor<'c>,
    id: &str,
) -> Result<Option<JobRow>, StoreError> {
    let row = sqlx::query(SELECT_JOB)
        .bind(id)
        .fetch_optional(conn)
        .await?;
    Ok(row.map(|r| job_from_row(&r)).transpose()?)
}

/// A job from a row of its columns (`job_columns!`).
pub(super) fn job_from_row(r: &PgRow) -> Result<JobRow, sqlx::Error> {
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
        cancel_requested: r.try_get("cancel_requested")?,
        progress: r.try_get("progress")?,
        progress_message: r.try_get("progress_message")?,
        error: r.try_get("error")?,
        created_at: r.try_get("created_at")?,
        started_at: r.try_get("started_at")?,
        finished_at: r.try_get("finished_at")?,
        updated_at: r.try_get("updated_at")?,
        parent_id: r.try_get("parent_id")?,
    })
}
