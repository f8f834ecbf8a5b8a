//! The retention rules:
//! - the upload of a record whose analysis failed or was cancelled is kept for a while (so
//!   its owner can fetch it again, fix it and upload it anew), then removed; the record
//!   itself stays, with its job and the job's error, and says when its upload was removed
//!   (`upload_purged_at`). A deleted record's files go at once, with the record;
//! - a finished job without a record (a deleted record's, a simulation or campaign not
//!   attached to an asset, a test job) is kept for a while, then deleted with its result;
//!   the sweep then removes the files it left (a simulation's series).

use std::time::Duration;

use super::shared::key_of;
use crate::store::{now_ms, Store, StoreError};

/// Most uploads removed per pass (the next pass continues).
const BATCH: i64 = 500;

/// What a pass removed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RetentionReport {
    /// Records whose upload was removed.
    pub records: usize,
    /// Bytes freed.
    pub bytes: u64,
    /// Finished jobs deleted.
    pub jobs: usize,
}

/// How long what is kept.
#[derive(Debug, Clone, Copy)]
pub struct Retention {
    /// Uploads of failed or cancelled records.
    pub failed_uploads: Duration,
    /// Finished jobs without a record.
    pub finished_jobs: Duration,
}

fn cutoff(keep: Duration) -> i64 {
    now_ms().saturating_sub(keep.as_millis().min(i64::MAX as u128) as i64)
}

/// Applies both rules.
pub async fn apply(store: &Store, keep: Retention) -> Result<RetentionReport, StoreError> {
    let mut report = purge_uploads(store, keep.failed_uploads).await?;
    loop {
        let n = store
            .delete_finished_jobs(cutoff(keep.finished_jobs), BATCH)
            .await?;
        report.jobs += n as usize;
        if (n as i64) < BATCH {
            return Ok(report);
        }
    }
}

/// Removes the uploads of records whose job failed or was cancelled more than `keep` ago.
async fn purge_uploads(store: &Store, keep: Duration) -> Result<RetentionReport, StoreError> {
    let cutoff = cutoff(keep);
    let mut report = RetentionReport::default();
    loop {
        let batch = store.purgeable_uploads(cutoff, BATCH).await?;
        let n = batch.len();
        for upload in batch {
            // The mark first: a crash before the files are gone leaves them to the sweep.
            store
                .mark_upload_purged(&upload.record_id, now_ms())
                .await?;
            let files = upload.files.clone();
            let bytes = tokio::task::spawn_blocking(move || remove(&files))
                .await
                .unwrap_or(0);
            let shared = store.shared_files();
            if !shared.is_local() {
                let keys: Vec<String> = upload.files.iter().filter_map(|f| key_of(f)).collect();
                shared.remove(&keys).await?;
            }
            report.records += 1;
            report.bytes += bytes;
        }
        if (n as i64) < BATCH {
            return Ok(report);
        }
    }
}

fn remove(files: &[String]) -> u64 {
    let mut bytes = 0;
    for f in files {
        let size = std::fs::metadata(f).map_or(0, |m| m.len());
        match std::fs::remove_file(f) {
            Ok(()) => bytes += size,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => tracing::warn!(file = %f, error = %e, "could not remove an expired upload"),
        }
    }
    bytes
}
