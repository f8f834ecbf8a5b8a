//! The completion of a job with its result and its record's channels, in one transaction;
//! a child's parent follows in it ([`super::family`]).
//!
//! The first statement locks the job row (the fence's `UPDATE`), as the deletion of a
//! record does before it touches the record (`records::delete_record`): a completion and a
//! deletion of the job's record run one after the other. A deletion that came first has
//! set `cancel_requested`, which the completion's first statement then sees (PostgreSQL
//! re-checks an updated row's conditions on its latest version), so the job ends
//! cancelled and no channel is written; a completion that came first is undone by the
//! deletion like any stored result.

use sqlx::postgres::PgPool;
use sqlx::Row;

use super::family;
use super::fence;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::Completion;
use crate::store::records::ChannelRow;

/// The fenced cancellation of a job whose cancel was requested: `$4` now.
const CANCEL_INSTEAD: &str = concat!(
    "UPDATE jobs SET state = 'cancelled', finished_at = $4, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled; its result was discarded', updated_at = $4 WHERE ",
    lease_fence!(),
    " AND cancel_requested RETURNING parent_id"
);

/// The fenced update to `succeeded`: `$4` now.
const SUCCEED: &str = concat!(
    "UPDATE jobs SET state = 'succeeded', progress = 1, progress_message = 'done', finished_at = $4, lease_owner = NULL, lease_until = NULL, error = NULL, updated_at = $4 WHERE ",
    lease_fence!(),
    " RETURNING parent_id"
);

/// The result: `$1` the job, `$2` the result, `$3` now.
const INSERT_RESULT: &str =
    "INSERT INTO job_results (job_id, result, created_at) VALUES ($1, $2, $3)";

/// A channel, if its record still exists (`$1` is the record).
const INSERT_CHANNEL: &str = "INSERT INTO record_channels (record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path) SELECT $1, $2, $3, $4, $5, $6, $7, $8, $9 WHERE EXISTS (SELECT 1 FROM records WHERE id = $1)";

/// Completes a job (fenced): cancelled instead when a cancel was requested, else
/// succeeded with its result and the channels of its record (if the record still exists).
/// Nothing is written when the fence fails.
pub(super) async fn complete(
    pool: &PgPool,
    id: &str,
    owner: &str,
    attempt: i64,
    result: &serde_json::Value,
    channels: &[ChannelRow],
) -> Result<Completion, StoreError> {
    let now = now_ms();
    let mut tx = pool.begin().await?;
    let cancelled = fence::bind(sqlx::query(CANCEL_INSTEAD), id, owner, attempt)
        .bind(now)
        .fetch_optional(&mut *tx)
        .await?;
    if let Some(row) = cancelled {
        if row.try_get::<Option<String>, _>("parent_id")?.is_some() {
            family::after_child(&mut tx, id, now).await?;
        }
        tx.commit().await?;
        return Ok(Completion::Cancelled);
    }
    let succeeded = fence::bind(sqlx::query(SUCCEED), id, owner, attempt)
        .bind(now)
        .fetch_optional(&mut *tx)
        .await?;
    let Some(row) = succeeded else {
        tx.rollback().await?;
        return Ok(Completion::LeaseLost);
    };
    let child = row.try_get::<Option<String>, _>("parent_id")?.is_some();
    sqlx::query(INSERT_RESULT)
        .bind(id)
        .bind(result.to_string())
        .bind(now)
        .execute(&mut *tx)
        .await?;
    for c in channels {
        sqlx::query(INSERT_CHANNEL)
            .bind(&c.record_id)
            .bind(&c.channel)
            .bind(c.position)
            .bind(c.indicators.to_string())
            .bind(c.residual_m2)
            .bind(c.residual_m4)
            .bind(c.residual_n)
            .bind(c.report.to_string())
            .bind(&c.spectra_path)
            .execute(&mut *tx)
            .await?;
    }
    if child {
        family::after_child(&mut tx, id, now).await?;
    }
    tx.commit().await?;
    Ok(Completion::Stored)
}
