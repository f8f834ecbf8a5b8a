//! What the rows say about the data directory's files: the references a sweep needs, the
//! liveness of one file, and the retention rule's reads and writes.

use sqlx::postgres::PgPool;
use sqlx::Row;

use super::jobs::limit;
use super::records::SPECTRA_OF_RECORD;
use crate::store::error::StoreError;
use crate::store::files::{file_name, FileReferences, PurgeableUpload};

/// One snapshot for every statement of a transaction (PostgreSQL's default, READ
/// COMMITTED, takes one per statement).
const BEGIN_SNAPSHOT: &str = "BEGIN ISOLATION LEVEL REPEATABLE READ, READ ONLY";

/// Records whose upload is kept.
const LIVE_UPLOADS: &str = "SELECT id FROM records WHERE upload_purged_at IS NULL";

/// Every spectra file the channels reference.
const SPECTRA_PATHS: &str =
    "SELECT spectra_path FROM record_channels WHERE spectra_path IS NOT NULL";

/// Records whose analysis is queued or running.
const RECORDS_IN_FLIGHT: &str = "SELECT r.id FROM jobs j JOIN records r ON r.job_id = j.id WHERE j.state IN ('queued', 'running')";

/// Reads every reference a sweep needs, from one snapshot.
pub(super) async fn file_references(pool: &PgPool) -> Result<FileReferences, StoreError> {
    let mut out = FileReferences::default();
    let mut tx = pool.begin_with(BEGIN_SNAPSHOT).await?;
    let uploads: Vec<String> = sqlx::query_scalar(LIVE_UPLOADS).fetch_all(&mut *tx).await?;
    out.live_uploads.extend(uploads);
    let spectra: Vec<String> = sqlx::query_scalar(SPECTRA_PATHS)
        .fetch_all(&mut *tx)
        .await?;
    out.spectra_names
        .extend(spectra.iter().map(|p| file_name(p).to_string()));
    let flying: Vec<String> = sqlx::query_scalar(RECORDS_IN_FLIGHT)
        .fetch_all(&mut *tx)
        .await?;
    out.records_in_flight.extend(flying);
    tx.commit().await?;
    Ok(out)
}

/// Whether a record ($1) exists with its upload kept.
const UPLOAD_IS_LIVE: &str =
    "SELECT EXISTS (SELECT 1 FROM records WHERE id = $1 AND upload_purged_at IS NULL)";

/// Whether a record exists with its upload kept.
pub(super) async fn upload_is_live(pool: &PgPool, record_id: &str) -> Result<bool, StoreError> {
    Ok(sqlx::query_scalar(UPLOAD_IS_LIVE)
        .bind(record_id)
        .fetch_one(pool)
        .await?)
}

/// Whether a record's ($1) analysis is queued or running.
const RECORD_IN_FLIGHT: &str = "SELECT EXISTS (SELECT 1 FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.id = $1 AND j.state IN ('queued', 'running'))";

/// Whether a spectra file of a record is referenced by one of its channels, or may still
/// be (the record's analysis is queued or running).
pub(super) async fn spectra_is_live(
    pool: &PgPool,
    record_id: &str,
    name: &str,
) -> Result<bool, StoreError> {
    let paths: Vec<Option<String>> = sqlx::query_scalar(SPECTRA_OF_RECORD)
        .bind(record_id)
        .fetch_all(pool)
        .await?;
    if paths.iter().flatten().any(|p| file_name(p) == name) {
        return Ok(true);
    }
    Ok(sqlx::query_scalar(RECORD_IN_FLIGHT)
        .bind(record_id)
        .fetch_one(pool)
        .await?)
}

/// [`purgeable_uploads`]: $1 the time, $2 the limit.
const PURGEABLE_UPLOADS: &str = "SELECT r.id, r.upload_path, r.encoder_path FROM jobs j JOIN records r ON r.job_id = j.id WHERE j.state IN ('failed', 'cancelled') AND j.finished_at < $1 AND r.upload_purged_at IS NULL ORDER BY j.finished_at, r.id LIMIT $2";

/// Uploads of records whose analysis failed or was cancelled before `before_ms`, not yet
/// removed, oldest first, at most `n`.
pub(super) async fn purgeable_uploads(
    pool: &PgPool,
    before_ms: i64,
    n: i64,
) -> Result<Vec<PurgeableUpload>, StoreError> {
    let rows = sqlx::query(PURGEABLE_UPLOADS)
        .bind(before_ms)
        .bind(limit(n))
        .fetch_all(pool)
        .await?;
    rows.iter()
        .map(|r| {
            let mut files = vec![r.try_get::<String, _>("upload_path")?];
            if let Some(e) = r.try_get::<Option<String>, _>("encoder_path")? {
                files.push(e);
            }
            Ok(PurgeableUpload {
                record_id: r.try_get("id")?,
                files,
            })
        })
        .collect()
}

/// [`delete_finished_jobs`]: $1 the time, $2 the limit.
const DELETE_FINISHED_JOBS: &str = "DELETE FROM jobs WHERE id IN (SELECT j.id FROM jobs j WHERE j.parent_id IS NULL AND j.finished_at IS NOT NULL AND j.finished_at < $1 AND NOT EXISTS (SELECT 1 FROM records r WHERE r.job_id = j.id) LIMIT $2)";

/// Deletes jobs that finished before `before_ms` and have no record (their results,
/// Idempotency-Keys and child jobs go with them; a child goes only with its parent), at most `n`; returns how many.
pub(super) async fn delete_finished_jobs(
    pool: &PgPool,
    before_ms: i64,
    n: i64,
) -> Result<u64, StoreError> {
    let done = sqlx::query(DELETE_FINISHED_JOBS)
        .bind(before_ms)
        .bind(limit(n))
        .execute(pool)
        .await?;
    Ok(done.rows_affected())
}

/// [`mark_upload_purged`]: $1 the time, $2 the record.
const MARK_UPLOAD_PURGED: &str =
    "UPDATE records SET upload_purged_at = $1 WHERE id = $2 AND upload_purged_at IS NULL";

/// Marks a record's upload removed (before its files are: a crash in between leaves
/// files that the sweep then removes).
pub(super) async fn mark_upload_purged(
    pool: &PgPool,
    record_id: &str,
    at_ms: i64,
) -> Result<(), StoreError> {
    sqlx::query(MARK_UPLOAD_PURGED)
        .bind(at_ms)
        .bind(record_id)
        .execute(pool)
        .await?;
    Ok(())
}
