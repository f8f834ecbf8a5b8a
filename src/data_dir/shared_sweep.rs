//! The orphan sweep's part for shared files (`shared.rs`): the scratch copies a killed
//! reader left, and, when files are not local (PostgreSQL), the kept files no row
//! references, decided by their key with the same rules as the data directory's files
//! (`sweep.rs`).

use std::path::{Path, PathBuf};

use crate::store::files::FileReferences;
use crate::store::{now_ms, Store, StoreError};

use super::file_lock::try_lock_idle;
use super::orphan_rules::{alive_in, alive_now, classify};

/// How old a kept file must be before the sweep may take it for an orphan: an upload is
/// published just before the transaction that commits its record.
const GRACE_MS: i64 = 3_600_000;

/// Removes the scratch copies whose reader is gone (their `lock` is free) (blocking I/O);
/// returns them and how many could not be removed.
pub(super) fn idle_scratch(scratch: &Path) -> (Vec<PathBuf>, usize) {
    let (mut removed, mut failed) = (Vec::new(), 0);
    let Ok(listing) = std::fs::read_dir(scratch) else {
        return (removed, failed);
    };
    for item in listing.flatten() {
        let path = item.path();
        let lock = path.join("lock");
        // Held by a live reader: keep. A copy without a lock file was left between the
        // directory's creation and its lock's, by a reader that is gone.
        let _held = match (lock.exists(), try_lock_idle(&lock)) {
            (true, Ok(Some(l))) => Some(l),
            (true, _) => continue,
            (false, _) => None,
        };
        match std::fs::remove_dir_all(&path) {
            Ok(()) => removed.push(path),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                tracing::warn!(dir = %path.display(), error = %e, "could not remove a scratch copy");
                failed += 1;
            }
        }
    }
    (removed, failed)
}

/// Removes the kept shared files that no row references (files not local only); returns
/// them, named `shared:{key}`.
pub(super) async fn shared_orphans(
    store: &Store,
    refs: &FileReferences,
) -> Result<Vec<PathBuf>, StoreError> {
    let files = store.shared_files();
    if files.is_local() {
        return Ok(Vec::new());
    }
    let mut dead = Vec::new();
    for key in files.keys_before(now_ms() - GRACE_MS).await? {
        let Some((dir, name)) = key.split_once('/') else {
            continue;
        };
        let Some(entry) = classify(dir, name, false) else {
            continue;
        };
        if !alive_in(refs, &entry) && !alive_now(store, &entry).await? {
            dead.push(key);
        }
    }
    if !dead.is_empty() {
        files.remove(&dead).await?;
    }
    Ok(dead
        .into_iter()
        .map(|k| PathBuf::from(format!("shared:{k}")))
        .collect())
}
