//! The files that more than one process needs (an upload the API received and a worker
//! analyses, the spectra a worker wrote and any API process serves), kept where every
//! process of the deployment can read them.
//!
//! With SQLite every process runs on one host and shares one data directory, so the files
//! stay where they were written and [`LocalFiles`] does nothing. With PostgreSQL the
//! processes may run on different hosts with separate data directories, so a file is
//! *published* into the database once written (`postgres_files.rs`) and *fetched* into the
//! reader's own data directory when it is not there. A file is named by its key, the path
//! under the data directory (`uploads/{record}.csv`, `spectra/{name}.json`,
//! `simulations/{job}.csv`), which is the same on every host.

use std::path::Path;

use super::backend::StoreFuture;

/// Where the shared files are kept.
pub trait SharedFiles: Send + Sync + 'static {
    /// Whether every process reads the files from the same disk (nothing is copied).
    fn is_local(&self) -> bool;

    /// Keeps the file at `path` under `key`, replacing an earlier one: once this returns,
    /// any process can fetch it. Streams the file (bounded memory, whatever its size).
    fn publish<'a>(&'a self, key: &'a str, path: &'a Path) -> StoreFuture<'a, ()>;

    /// Writes the file kept under `key` to `to` (through a temporary file renamed at the
    /// end, so a reader never sees half a file); false when no file is kept under `key`.
    fn fetch<'a>(&'a self, key: &'a str, to: &'a Path) -> StoreFuture<'a, bool>;

    /// Removes the files kept under `keys` (missing ones are fine).
    fn remove<'a>(&'a self, keys: &'a [String]) -> StoreFuture<'a, ()>;

    /// The keys of the files kept since before `before_ms`, for the orphan sweep (a newer
    /// file may be an upload whose record is not committed yet).
    fn keys_before(&self, before_ms: i64) -> StoreFuture<'_, Vec<String>>;
}

/// Files on the one disk every process shares (the SQLite deployment): nothing to copy.
#[derive(Debug, Default, Clone, Copy)]
pub struct LocalFiles;

impl SharedFiles for LocalFiles {
    fn is_local(&self) -> bool {
        true
    }

    fn publish<'a>(&'a self, _key: &'a str, _path: &'a Path) -> StoreFuture<'a, ()> {
        Box::pin(async { Ok(()) })
    }

    fn fetch<'a>(&'a self, _key: &'a str, to: &'a Path) -> StoreFuture<'a, bool> {
        Box::pin(async move { Ok(tokio::fs::try_exists(to).await.unwrap_or(false)) })
    }

    fn remove<'a>(&'a self, _keys: &'a [String]) -> StoreFuture<'a, ()> {
        Box::pin(async { Ok(()) })
    }

    fn keys_before(&self, _before_ms: i64) -> StoreFuture<'_, Vec<String>> {
        Box::pin(async { Ok(Vec::new()) })
    }
}
