//! The claim, the queue's hottest statement: the best due job of the allowed lanes, locked
//! with `FOR UPDATE SKIP LOCKED` and taken under a lease by the same `UPDATE … WHERE id =
//! (SELECT … LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING`. A job another claimer is taking
//! (its row locked by that claimer's statement) is skipped rather than waited for; a row
//! that changed before the lock is re-checked against the subquery's conditions
//! (PostgreSQL re-evaluates them on the latest version), so no two claims get the same job.

use super::job_row::job_from_row;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::{ClaimLanes, JobRow};

/// The claim's `UPDATE` around the chosen job (`$1` owner, `$2` lease end, `$3` now), as a
/// literal for `concat!`.
macro_rules! claim {
    ($lanes:literal) => {
        concat!(
            "UPDATE jobs SET state = 'running', attempts = attempts + 1, lease_owner = $1, lease_until = $2, started_at = COALESCE(started_at, $3), updated_at = $3 WHERE state = 'queued' AND id = (",
            "SELECT id FROM jobs WHERE state = 'queued'",
            $lanes,
            " AND run_at <= $3 ORDER BY priority DESC, run_at, id LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING ",
            job_columns!()
        )
    };
}

/// [`claim`] of either lane (the `jobs_claim` index).
const CLAIM_ANY: &str = claim!("");

/// [`claim`] of the short lane only (the `jobs_claim_lane` index).
const CLAIM_SHORT: &str = claim!(" AND lane = 'short'");

/// Claims the next due job of the allowed lanes: highest priority, then earliest due, then
/// oldest.
pub(super) async fn claim(
    pool: &sqlx::PgPool,
    owner: &str,
    lease_ms: i64,
    lanes: ClaimLanes,
) -> Result<Option<JobRow>, StoreError> {
    let now = now_ms();
    let sql = match lanes {
        ClaimLanes::Any => CLAIM_ANY,
        ClaimLanes::ShortOnly => CLAIM_SHORT,
    };
    let row = sqlx::query(sql)
        .bind(owner)
        .bind(now + lease_ms)
        .bind(now)
        .fetch_optional(pool)
        .await?;
    Ok(row.map(|r| job_from_row(&r)).transpose()?)
}
