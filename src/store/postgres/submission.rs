//! The submission: a job, optionally with its record (and the record's asset), under an
//! optional Idempotency-Key, in one transaction.
//!
//! The key is inserted last, `ON CONFLICT DO NOTHING`: when another submission with the
//! same key and route is in flight, PostgreSQL makes this insert wait for it; if it
//! committed, nothing is inserted, this transaction is rolled back (its job and record
//! with it) and the key's job is read as it is now, so the outcome is the one a
//! serialized run gives (a replay or a conflict), never an error.

use sqlx::postgres::PgPool;
use sqlx::Row;

use super::job_row::{job_by_id, job_from_row};
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::NewJob;
use crate::store::records::{IdempotencyKey, NewRecord, SubmitOutcome};

/// The job of an Idempotency-Key on a route, and the fingerprint it came with.
const SEEN_KEY: &str =
    "SELECT fingerprint, job_id FROM idempotency_keys WHERE key = $1 AND route = $2";

/// The job, queued: `$1` id … `$8` now.
const INSERT_JOB: &str = concat!(
    "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, created_at, updated_at) VALUES ($1, $2, $3, 'queued', $4, $5, $6, $7, $8, $8, $8) RETURNING ",
    job_columns!()
);

/// The record's asset, if new: `$1` name, `$2` now.
const INSERT_ASSET: &str =
    "INSERT INTO assets (name, created_at) VALUES ($1, $2) ON CONFLICT (name) DO NOTHING";

/// The record.
const INSERT_RECORD: &str = "INSERT INTO records (id, asset, job_id, measured_at, label, baseline, upload_path, upload_bytes, encoder_path, created_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10)";

/// The Idempotency-Key, unless another submission stored it first (then no row).
const INSERT_KEY: &str = "INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) VALUES ($1, $2, $3, $4, $5) ON CONFLICT (key, route) DO NOTHING RETURNING job_id";

/// Submits a job with its record and key (see the module's documentation).
pub(super) async fn submit(
    pool: &PgPool,
    job: &NewJob,
    record: Option<&NewRecord>,
    key: Option<&IdempotencyKey>,
) -> Result<SubmitOutcome, StoreError> {
    if let Some(k) = key {
        if let Some(seen) = seen(pool, k).await? {
            return Ok(seen);
        }
    }
    let now = now_ms();
    let mut tx = pool.begin().await?;
    let row = sqlx::query(INSERT_JOB)
        .bind(&job.id)
        .bind(&job.kind)
        .bind(job.lane)
        .bind(job.priority)
        .bind(&job.asset)
        .bind(job.input.to_string())
        .bind(job.max_attempts)
        .bind(now)
        .fetch_one(&mut *tx)
        .await?;
    let stored = job_from_row(&row)?;
    if let Some(r) = record {
        sqlx::query(INSERT_ASSET)
            .bind(&r.asset)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        sqlx::query(INSERT_RECORD)
            .bind(&r.id)
            .bind(&r.asset)
            .bind(&job.id)
            .bind(r.measured_at)
            .bind(&r.label)
            .bind(r.baseline)
            .bind(&r.upload_path)
            .bind(r.upload_bytes)
            .bind(&r.encoder_path)
            .bind(now)
            .execute(&mut *tx)
            .await?;
    }
    if let Some(k) = key {
        let inserted = sqlx::query(INSERT_KEY)
            .bind(&k.key)
            .bind(&k.route)
            .bind(&k.fingerprint)
            .bind(&job.id)
            .bind(now)
            .fetch_optional(&mut *tx)
            .await?;
        if inserted.is_none() {
            // A concurrent submission stored the key first: answer as it would have been
            // answered after it.
            tx.rollback().await?;
            return seen(pool, k)
                .await?
                .ok_or(StoreError::Db(sqlx::Error::RowNotFound));
        }
    }
    tx.commit().await?;
    Ok(SubmitOutcome::Created(stored))
}

/// What a key already stored answers: a replay of its job (same fingerprint) or a
/// conflict; None when the key is new.
pub(super) async fn seen(
    pool: &PgPool,
    k: &IdempotencyKey,
) -> Result<Option<SubmitOutcome>, StoreError> {
    let Some(seen) = sqlx::query(SEEN_KEY)
        .bind(&k.key)
        .bind(&k.route)
        .fetch_optional(pool)
        .await?
    else {
        return Ok(None);
    };
    let fingerprint: String = seen.try_get("fingerprint")?;
    if fingerprint != k.fingerprint {
        return Ok(Some(SubmitOutcome::KeyConflict));
    }
    let job_id: String = seen.try_get("job_id")?;
    let job = job_by_id(pool, &job_id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(Some(SubmitOutcome::Replayed(job)))
}
