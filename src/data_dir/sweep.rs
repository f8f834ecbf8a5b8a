//! The orphan sweep: files of the data directory that no row references and no live
//! writer holds, removed and reported. Run at start-up (a `kill -9` leaves `.part` uploads
//! and files of jobs that never settled) and then periodically.
//!
//! A file is decided by the id in its name, from one snapshot of the references, and every
//! file that snapshot would remove is checked again on its own just before it is removed:
//! - `uploads/{record}.csv`, `.encoder.csv`: kept while the record exists (and the retention
//!   rule has not removed its upload); `uploads/*.part`: kept while its writer holds its
//!   lock ([`super::file_lock`]); a final upload file is locked too until its record is
//!   committed, so an upload in flight is never taken for an orphan;
//! - `spectra/{record}-a{attempt}-{position}.json`: kept while a channel references it or
//!   the record's analysis is queued or running (its spectra are written before the
//!   completion that references them commits);
//! - `simulations/{job}.csv`: kept while the job is queued, running or succeeded (its series
//!   is served); `simulations/{job}.*.partial`: while the job is queued or running;
//! - `campaigns/{job}/` (a campaign's scratch directory of earlier versions; a campaign now
//!   writes no file): while the job is queued or running.
//!
//! - `scratch/{uuid}/` (a shared file fetched for one reader): while the reader holds its
//!   `lock`; with PostgreSQL the shared files' keys are swept by the same rules
//!   (`shared_sweep.rs`).
//!
//! A job that is not queued or running never writes again (a completion is fenced on the
//! running state), so a file found dead on the second look stays dead. Names the sweep does
//! not know are reported and left alone.

use std::path::{Path, PathBuf};

use crate::store::files::FileReferences;
use crate::store::{Store, StoreError};

use super::file_lock::try_lock_idle;
use super::layout::DataDir;
use super::orphan_rules::{alive_in, alive_now, classify, Entry};
use super::shared_sweep;

/// What a sweep did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepReport {
    /// Files and directories removed.
    pub removed: Vec<PathBuf>,
    /// Their size (bytes).
    pub removed_bytes: u64,
    /// Entries the sweep does not know (left alone).
    pub unknown: Vec<PathBuf>,
    /// Entries that could not be removed.
    pub failed: usize,
}

/// The entries of the data directory's sub-directories that the snapshot does not show
/// alive, and those it does not know (blocking I/O).
fn candidates(dir: &DataDir, refs: &FileReferences) -> (Vec<(PathBuf, Entry)>, Vec<PathBuf>) {
    let mut found = Vec::new();
    let mut unknown = Vec::new();
    // At the top: the store and the four directories (the fourth, `campaigns`, of earlier
    // versions), nothing else motorgear writes.
    if let Ok(listing) = std::fs::read_dir(dir.root()) {
        for item in listing.flatten() {
            let name = item.file_name().to_string_lossy().into_owned();
            let known = ["uploads", "spectra", "simulations", "campaigns", "scratch"]
                .contains(&name.as_str())
                || name.starts_with("motorgear.db");
            if !known {
                unknown.push(item.path());
            }
        }
    }
    for (sub, path) in [
        ("uploads", dir.uploads()),
        ("spectra", dir.spectra()),
        ("simulations", dir.simulations()),
        ("campaigns", dir.campaigns()),
    ] {
        let Ok(listing) = std::fs::read_dir(&path) else {
            continue;
        };
        for item in listing.flatten() {
            let name = item.file_name().to_string_lossy().into_owned();
            let is_dir = item.file_type().is_ok_and(|t| t.is_dir());
            match classify(sub, &name, is_dir) {
                Some(e) if !alive_in(refs, &e) => found.push((item.path(), e)),
                Some(_) => {}
                None => unknown.push(item.path()),
            }
        }
    }
    (found, unknown)
}

fn size_of(path: &Path) -> u64 {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return 0;
    };
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path)
        .map(|d| d.flatten().map(|e| size_of(&e.path())).sum())
        .unwrap_or(0)
}

/// Removes `path` unless a writer holds it (uploads) (blocking I/O); returns its size, or
/// None when it was kept.
fn remove_idle(path: &Path, e: &Entry) -> std::io::Result<Option<u64>> {
    let _held = match e {
        Entry::Partial | Entry::Upload { .. } => match try_lock_idle(path)? {
            Some(lock) => Some(lock),
            None => return Ok(None),
        },
        _ => None,
    };
    let bytes = size_of(path);
    let removed = if matches!(e, Entry::Campaign { .. }) {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    match removed {
        Ok(()) => Ok(Some(bytes)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}

/// Sweeps the data directory once.
pub async fn sweep(store: &Store, dir: &DataDir) -> Result<SweepReport, StoreError> {
    let refs = store.file_references().await?;
    // The shared files first, while the snapshot is still here to borrow.
    let shared = shared_sweep::shared_orphans(store, &refs).await?;
    let listing_dir = dir.clone();
    let (found, unknown) = tokio::task::spawn_blocking(move || candidates(&listing_dir, &refs))
        .await
        .map_err(|e| StoreError::Batch(format!("the sweep's listing failed: {e}")))?;
    let mut report = SweepReport {
        unknown,
        ..SweepReport::default()
    };
    let scratch = dir.scratch();
    let (removed, failed) =
        tokio::task::spawn_blocking(move || shared_sweep::idle_scratch(&scratch))
            .await
            .map_err(|e| {
                StoreError::Batch(format!("the sweep of the scratch copies failed: {e}"))
            })?;
    report.removed.extend(removed);
    report.removed.extend(shared);
    report.failed += failed;
    for (path, entry) in found {
        if alive_now(store, &entry).await? {
            continue;
        }
        let (p, e) = (path.clone(), entry.clone());
        match tokio::task::spawn_blocking(move || remove_idle(&p, &e)).await {
            Ok(Ok(Some(bytes))) => {
                report.removed_bytes += bytes;
                report.removed.push(path);
            }
            Ok(Ok(None)) => {}
            Ok(Err(err)) => {
                tracing::warn!(file = %path.display(), error = %err, "could not remove an orphaned file");
                report.failed += 1;
            }
            Err(err) => {
                tracing::warn!(file = %path.display(), error = %err, "could not remove an orphaned file");
                report.failed += 1;
            }
        }
    }
    Ok(report)
}

/// Logs what a sweep did (a summary line, with the first names).
pub fn log_report(report: &SweepReport) {
    let names = |v: &[PathBuf]| -> String {
        let mut s: Vec<String> = v.iter().take(10).map(|p| p.display().to_string()).collect();
        if v.len() > 10 {
            s.push(format!("and {} more", v.len() - 10));
        }
        s.join(", ")
    };
    if !report.removed.is_empty() {
        tracing::warn!(
            files = report.removed.len(),
            bytes = report.removed_bytes,
            removed = %names(&report.removed),
            "removed files of the data directory that no row references"
        );
    }
    if !report.unknown.is_empty() {
        tracing::warn!(
            entries = report.unknown.len(),
            unknown = %names(&report.unknown),
            "left alone entries of the data directory that motorgear did not write"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: &str = "01a27f67-9ced-7354-976f-7ec6a00cbc30";

    #[test]
    fn names_are_classified_by_place() {
        assert_eq!(classify("uploads", "x.part", false), Some(Entry::Partial));
        assert_eq!(
            classify("uploads", &format!("{R}.encoder.csv"), false),
            Some(Entry::Upload { record: R.into() })
        );
        let name = format!("{R}-a2-0.json");
        assert_eq!(
            classify("spectra", &name, false),
            Some(Entry::Spectra {
                record: R.into(),
                name: name.clone()
            })
        );
        assert_eq!(classify("spectra", "notes.txt", false), None);
        assert_eq!(
            classify("simulations", &format!("{R}.abc.partial"), false),
            Some(Entry::Series {
                job: R.into(),
                partial: true
            })
        );
        assert_eq!(
            classify("campaigns", R, true),
            Some(Entry::Campaign { job: R.into() })
        );
        assert_eq!(classify("campaigns", R, false), None);
        assert_eq!(classify("uploads", "README", false), None);
    }

    #[test]
    fn the_snapshot_keeps_referenced_and_in_flight_files() {
        let mut refs = FileReferences::default();
        refs.live_uploads.insert(R.into());
        let up = Entry::Upload { record: R.into() };
        assert!(alive_in(&refs, &up));
        let sp = Entry::Spectra {
            record: R.into(),
            name: format!("{R}-a1-0.json"),
        };
        assert!(!alive_in(&refs, &sp));
        refs.records_in_flight.insert(R.into());
        assert!(alive_in(&refs, &sp));
        assert!(!alive_in(&refs, &Entry::Partial));
    }
}
