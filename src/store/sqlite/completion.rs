//! The completion of a job with its result and its record's channels, inside a
//! group-committed write transaction ([`super::batch`]); a child's parent follows in the
//! same transaction ([`super::family`]).

use sqlx::SqliteConnection;

use super::family;
use super::fence;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::Completion;
use crate::store::records::ChannelRow;

/// [`complete_in`]'s first part: the fenced cancellation of a job whose cancel was
/// requested (now, now, the fence), the fenced update to `succeeded` (now, now, the fence),
/// and the result (the job, the result, now).
const COMPLETE: &str = concat!(
    "UPDATE jobs SET state = 'cancelled', finished_at = ?, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled; its result was discarded', updated_at = ? WHERE ",
    lease_fence!(),
    " AND cancel_requested = 1;\n",
    "UPDATE jobs SET state = 'succeeded', progress = 1, progress_message = 'done', finished_at = ?, lease_owner = NULL, lease_until = NULL, error = NULL, updated_at = ? WHERE ",
    lease_fence!(),
    ";\n",
    "INSERT INTO job_results (job_id, result, created_at) SELECT ?, ?, ? WHERE changes() = 1;\n"
);

/// [`complete_in`]'s statement per channel: its columns, then its record again (for the
/// existence check).
const COMPLETE_CHANNEL: &str = "INSERT INTO record_channels (record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path) SELECT ?, ?, ?, ?, ?, ?, ?, ?, ? WHERE changes() = 1 AND EXISTS (SELECT 1 FROM records WHERE id = ?);\n";

/// The completion inside a write transaction, in one round trip to the connection's thread:
/// the fenced cancellation of a job whose cancel was requested, then the fenced update to
/// `succeeded` (which no longer matches a cancelled job), then the result and the record
/// channels, each inserted only when the statement before it changed a row
/// (`changes() = 1`), so nothing is written when the fence fails, and no channel when the
/// record is gone. The changed-row total tells the outcomes apart: 0 lost, 1 cancelled, 2 or
/// more stored. Positional `?` parameters, because sqlx numbers the arguments of a
/// multi-statement query across its statements in order.
pub(super) async fn complete_in(
    conn: &mut SqliteConnection,
    id: &str,
    owner: &str,
    attempt: i64,
    result: &str,
    channels: &[ChannelRow],
) -> Result<Completion, StoreError> {
    let mut sql = String::with_capacity(COMPLETE.len() + channels.len() * COMPLETE_CHANNEL.len());
    sql.push_str(COMPLETE);
    for _ in channels {
        sql.push_str(COMPLETE_CHANNEL);
    }
    let now = now_ms();
    let cancel = sqlx::query(sqlx::AssertSqlSafe(sql)).bind(now).bind(now);
    let succeed = fence::bind(cancel, id, owner, attempt).bind(now).bind(now);
    let mut q = fence::bind(succeed, id, owner, attempt)
        .bind(id)
        .bind(result)
        .bind(now);
    for c in channels {
        q = q
            .bind(&c.record_id)
            .bind(&c.channel)
            .bind(c.position)
            .bind(c.indicators.to_string())
            .bind(c.residual_m2)
            .bind(c.residual_m4)
            .bind(c.residual_n)
            .bind(c.report.to_string())
            .bind(&c.spectra_path)
            .bind(&c.record_id);
    }
    let done = q.execute(&mut *conn).await?;
    let completion = match done.rows_affected() {
        0 => Completion::LeaseLost,
        1 => Completion::Cancelled,
        // The update and the result row, plus the channels written.
        _ => Completion::Stored,
    };
    if completion != Completion::LeaseLost {
        family::after_child(conn, id, now).await?;
    }
    Ok(completion)
}
