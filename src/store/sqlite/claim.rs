//! The claim, the queue's hottest statement: the best due job of each allowed lane, each
//! found at the head of its own range of the `jobs_claim` index, then the better of the two,
//! taken under a lease in one `UPDATE … WHERE id = (SELECT … LIMIT 1) RETURNING`. Atomic
//! under SQLite's single writer; run in a group-committed `BEGIN IMMEDIATE` transaction
//! ([`super::batch`]).

use sqlx::SqliteConnection;

use super::job_row::job_from_row;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::{ClaimLanes, JobRow};

/// [`claim_in`]: ?1 owner, ?2 lease end, ?3 now, ?4 whether the long lane may be taken.
const CLAIM: &str = concat!(
    "UPDATE jobs SET state = 'running', attempts = attempts + 1, lease_owner = ?1, lease_until = ?2, started_at = COALESCE(started_at, ?3), updated_at = ?3 WHERE id = (SELECT id FROM (",
    "SELECT * FROM (SELECT id, priority, run_at FROM jobs WHERE state = 'queued' AND lane = 'short' AND run_at <= ?3 ORDER BY priority DESC, run_at, id LIMIT 1) ",
    "UNION ALL SELECT * FROM (SELECT id, priority, run_at FROM jobs WHERE state = 'queued' AND lane = 'long' AND ?4 AND run_at <= ?3 ORDER BY priority DESC, run_at, id LIMIT 1)",
    ") ORDER BY priority DESC, run_at, id LIMIT 1) RETURNING ",
    job_columns!()
);

/// The claim inside a write transaction: highest priority, then earliest due, then oldest.
pub(super) async fn claim_in(
    conn: &mut SqliteConnection,
    owner: &str,
    lease_ms: i64,
    lanes: ClaimLanes,
) -> Result<Option<JobRow>, StoreError> {
    let now = now_ms();
    let row = sqlx::query(CLAIM)
        .bind(owner)
        .bind(now + lease_ms)
        .bind(now)
        .bind(lanes == ClaimLanes::Any)
        .fetch_optional(&mut *conn)
        .await?;
    Ok(row.map(|r| job_from_row(&r)).transpose()?)
}
