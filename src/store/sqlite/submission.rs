//! The submission: a job, optionally with its record (and the record's asset), under an
//! optional Idempotency-Key, inside a group-committed write transaction
//! ([`super::batch`]).

use sqlx::{Row, SqliteConnection};

use super::job_row::{job_by_id, job_from_row};
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::jobs::NewJob;
use crate::store::records::{IdempotencyKey, NewRecord, SubmitOutcome};

/// The job of an Idempotency-Key on a route, and the fingerprint it came with.
const SEEN_KEY: &str =
    "SELECT fingerprint, job_id FROM idempotency_keys WHERE key = ?1 AND route = ?2";

/// [`submit_in`]'s one run: the job, its asset, its record, the key (each of the last three
/// skipped when absent), then the job as stored.
const SUBMIT: &str = concat!(
    "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, created_at, updated_at) VALUES (?, ?, ?, 'queued', ?, ?, ?, ?, ?, ?, ?);\n",
    "INSERT OR IGNORE INTO assets (name, created_at) SELECT ?, ? WHERE ? IS NOT NULL;\n",
    "INSERT INTO records (id, asset, job_id, measured_at, label, baseline, upload_path, upload_bytes, encoder_path, created_at) SELECT ?, ?, ?, ?, ?, ?, ?, ?, ?, ? WHERE ? IS NOT NULL;\n",
    "INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) SELECT ?, ?, ?, ?, ? WHERE ? IS NOT NULL;\n",
    select_job!()
);

/// The submission inside a write transaction. After the Idempotency-Key lookup (when there
/// is a key), one round trip to the connection's thread: the job, its asset and record, the
/// key, each insert skipped when its part is absent (`WHERE ? IS NOT NULL`), and the job as
/// stored. Positional `?` parameters, because sqlx numbers the arguments of a
/// multi-statement query across its statements in order.
pub(super) async fn submit_in(
    conn: &mut SqliteConnection,
    job: &NewJob,
    record: Option<&NewRecord>,
    key: Option<&IdempotencyKey>,
) -> Result<SubmitOutcome, StoreError> {
    let now = now_ms();
    if let Some(k) = key {
        if let Some(seen) = seen_key(&mut *conn, k).await? {
            return Ok(seen);
        }
    }
    let record_id = record.map(|r| r.id.as_str());
    let row = sqlx::query(SUBMIT)
        // The job.
        .bind(&job.id)
        .bind(&job.kind)
        .bind(job.lane)
        .bind(job.priority)
        .bind(&job.asset)
        .bind(job.input.to_string())
        .bind(job.max_attempts)
        .bind(now)
        .bind(now)
        .bind(now)
        // Its asset.
        .bind(record.map(|r| r.asset.as_str()))
        .bind(now)
        .bind(record_id)
        // Its record.
        .bind(record_id)
        .bind(record.map(|r| r.asset.as_str()))
        .bind(&job.id)
        .bind(record.map(|r| r.measured_at))
        .bind(record.and_then(|r| r.label.as_deref()))
        .bind(record.map(|r| r.baseline))
        .bind(record.map(|r| r.upload_path.as_str()))
        .bind(record.map(|r| r.upload_bytes))
        .bind(record.and_then(|r| r.encoder_path.as_deref()))
        .bind(now)
        .bind(record_id)
        // The Idempotency-Key.
        .bind(key.map(|k| k.key.as_str()))
        .bind(key.map(|k| k.route.as_str()))
        .bind(key.map(|k| k.fingerprint.as_str()))
        .bind(&job.id)
        .bind(now)
        .bind(key.map(|k| k.key.as_str()))
        // The job as stored.
        .bind(&job.id)
        .fetch_optional(&mut *conn)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(SubmitOutcome::Created(job_from_row(&row)?))
}

/// What a key already stored answers: a replay of its job (same fingerprint) or a
/// conflict; None when the key is new.
pub(super) async fn seen_key(
    conn: &mut SqliteConnection,
    k: &IdempotencyKey,
) -> Result<Option<SubmitOutcome>, StoreError> {
    let Some(seen) = sqlx::query(SEEN_KEY)
        .bind(&k.key)
        .bind(&k.route)
        .fetch_optional(&mut *conn)
        .await?
    else {
        return Ok(None);
    };
    let fingerprint: String = seen.try_get("fingerprint")?;
    if fingerprint != k.fingerprint {
        return Ok(Some(SubmitOutcome::KeyConflict));
    }
    let job_id: String = seen.try_get("job_id")?;
    let job = job_by_id(&mut *conn, &job_id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(Some(SubmitOutcome::Replayed(job)))
}
