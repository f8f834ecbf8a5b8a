//! The data directory's side of the files several processes share
//! ([`crate::store::SharedFiles`]): which key a stored path has, a local copy of a shared
//! file for as long as it is read, and publishing a file once it is written.
//!
//! On SQLite ([`SharedFiles::is_local`]) every process shares one data directory, a stored
//! path is read where it is, and none of this copies anything. On PostgreSQL each process
//! has its own data directory, which then holds only scratch files: a file is published to
//! the database as soon as it is written and removed from the disk, and a reader fetches a
//! copy into `scratch/{uuid}/{dir}/{name}`, which goes when the reader drops it. The copy's
//! directory holds a `lock` file locked by the reader ([`super::file_lock`]), so the sweep
//! removes the copies a killed process left and never one in use.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::store::{SharedFiles, Store, StoreError};

use super::file_lock::lock_for_writing;
use super::DataDir;

/// The sub-directories whose files are shared.
const SHARED_DIRS: [&str; 3] = ["uploads", "spectra", "simulations"];

/// The key of a stored path: its directory's and its own name (`uploads/{record}.csv`),
/// the same whichever host's data directory the path was written in. None for a path
/// outside the shared directories.
pub fn key_of(stored: &str) -> Option<String> {
    let path = Path::new(stored);
    let name = path.file_name()?.to_str()?;
    let dir = path.parent()?.file_name()?.to_str()?;
    SHARED_DIRS.contains(&dir).then(|| format!("{dir}/{name}"))
}

/// Why a shared file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SharedError {
    /// No process kept the file (deleted with its record, or never written).
    #[error("the file {0} is gone")]
    Missing(String),
    /// The database refused.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The local disk refused.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SharedError + '_ {
    move |source| SharedError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A shared file readable on this host, for as long as this value lives.
#[derive(Debug)]
pub struct LocalCopy {
    path: PathBuf,
    /// The scratch directory of a fetched copy (removed on drop) and its lock.
    scratch: Option<(PathBuf, File)>,
}

impl LocalCopy {
    /// Where to read it.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for LocalCopy {
    fn drop(&mut self) {
        if let Some((dir, _lock)) = self.scratch.take() {
            if let Err(e) = std::fs::remove_dir_all(&dir) {
                tracing::warn!(dir = %dir.display(), error = %e, "could not remove a scratch copy; the sweep will");
            }
        }
    }
}

/// The file of a stored path, readable here: the path itself when files are local, else a
/// copy fetched into the scratch directory.
pub async fn local_copy(
    store: &Store,
    dir: &DataDir,
    stored: &str,
) -> Result<LocalCopy, SharedError> {
    let files = store.shared_files();
    if files.is_local() {
        let path = PathBuf::from(stored);
        return match tokio::fs::try_exists(&path).await {
            Ok(true) => Ok(LocalCopy {
                path,
                scratch: None,
            }),
            Ok(false) => Err(SharedError::Missing(stored.to_string())),
            Err(e) => Err(io(&path)(e)),
        };
    }
    let key = key_of(stored).ok_or_else(|| SharedError::Missing(stored.to_string()))?;
    let scratch = dir
        .scratch()
        .join(uuid::Uuid::now_v7().simple().to_string());
    let target = scratch.join(&key);
    let lock = {
        let (dir, target) = (scratch.clone(), target.clone());
        tokio::task::spawn_blocking(move || -> std::io::Result<File> {
            std::fs::create_dir_all(target.parent().unwrap_or(&dir))?;
            let lock = File::create(dir.join("lock"))?;
            lock_for_writing(&lock)?;
            Ok(lock)
        })
        .await
        .map_err(|e| SharedError::Io {
            path: scratch.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?
        .map_err(io(&scratch))?
    };
    let copy = LocalCopy {
        path: target,
        scratch: Some((scratch, lock)),
    };
    if files.fetch(&key, &copy.path).await? {
        Ok(copy)
    } else {
        Err(SharedError::Missing(key))
    }
}

/// The whole content of the file of a stored path.
pub async fn read(store: &Store, dir: &DataDir, stored: &str) -> Result<Vec<u8>, SharedError> {
    let copy = local_copy(store, dir, stored).await?;
    tokio::fs::read(copy.path()).await.map_err(io(copy.path()))
}

/// Makes a file just written at `path` readable by every process: published under its key
/// and, once published, removed from this disk (files not local only).
pub async fn publish(files: &dyn SharedFiles, path: &Path) -> Result<(), StoreError> {
    if files.is_local() {
        return Ok(());
    }
    let Some(key) = path.to_str().and_then(key_of) else {
        return Ok(());
    };
    files.publish(&key, path).await?;
    if let Err(e) = tokio::fs::remove_file(path).await {
        tracing::warn!(file = %path.display(), error = %e, "could not remove a published file; the sweep will");
    }
    Ok(())
}

/// Removes the files of stored paths, from this disk and from the shared store.
pub async fn remove(files: &dyn SharedFiles, stored: &[String]) {
    for f in stored {
        match tokio::fs::remove_file(f).await {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => tracing::warn!(file = %f, error = %e, "could not remove a file"),
        }
    }
    if files.is_local() {
        return;
    }
    let keys: Vec<String> = stored.iter().filter_map(|s| key_of(s)).collect();
    if let Err(e) = files.remove(&keys).await {
        tracing::warn!(error = %e, "could not remove shared files; the sweep will");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_directory_and_the_name() {
        assert_eq!(
            key_of("/srv/a/uploads/0192-x.csv").as_deref(),
            Some("uploads/0192-x.csv")
        );
        assert_eq!(
            key_of("rel/spectra/r-a1-0.json").as_deref(),
            Some("spectra/r-a1-0.json")
        );
        assert_eq!(key_of("/srv/a/other/x.csv"), None);
        assert_eq!(key_of("x.csv"), None);
    }
}
