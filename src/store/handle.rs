//! [`Store`], the handle the rest of the program holds: a cheap `Clone` over the backend in
//! use, that dereferences to [`Backend`] so callers write `store.claim(..).await` whichever
//! database is behind it.

use std::path::Path;
use std::sync::Arc;

use super::backend::Backend;
use super::database_url::DatabaseUrl;
use super::durability::Durability;
use super::error::StoreError;
use super::postgres::PgBackend;
use super::postgres_files::PgSharedFiles;
use super::shared_files::{LocalFiles, SharedFiles};
use super::sqlite::SqliteBackend;

/// The store: a shared backend.
#[derive(Clone)]
pub struct Store {
    backend: Arc<dyn Backend>,
    /// Where the files several processes need are kept (beside the rows that name them).
    files: Arc<dyn SharedFiles>,
    /// The same backend, typed, for the tests that reach into SQLite.
    #[cfg(test)]
    sqlite: Option<Arc<SqliteBackend>>,
}

impl Store {
    /// Opens (creating if needed) and migrates the SQLite database file, with `readers`
    /// read-only connections (at least one) beside the writer.
    pub async fn open(
        path: &Path,
        durability: Durability,
        readers: u32,
    ) -> Result<Store, StoreError> {
        let sqlite = Arc::new(SqliteBackend::open(path, durability, readers).await?);
        Ok(Store {
            backend: sqlite.clone(),
            files: Arc::new(LocalFiles),
            #[cfg(test)]
            sqlite: Some(sqlite),
        })
    }

    /// Opens the database of `url`: a SQLite file as [`Store::open`] does (with
    /// `connections` readers), or a PostgreSQL database with a pool of `connections`
    /// (migrated at connect, under an advisory lock so processes starting together are
    /// safe). An unreachable PostgreSQL fails within a few seconds, naming its host and port
    /// and the cause.
    pub async fn connect(
        url: &DatabaseUrl,
        durability: Durability,
        connections: u32,
    ) -> Result<Store, StoreError> {
        match url {
            DatabaseUrl::Sqlite(path) => Store::open(path, durability, connections).await,
            DatabaseUrl::Postgres(url) => {
                let pg = PgBackend::connect(url.expose(), durability, connections).await?;
                // The files share the store's pool: one set of connections per process.
                let files = Arc::new(PgSharedFiles::new(pg.pool().clone()));
                Ok(Store::with_backend(Arc::new(pg), files))
            }
        }
    }

    /// A store over any backend, its shared files kept by `files`.
    pub fn with_backend(backend: Arc<dyn Backend>, files: Arc<dyn SharedFiles>) -> Store {
        Store {
            backend,
            files,
            #[cfg(test)]
            sqlite: None,
        }
    }

    /// Where the files several processes need are kept.
    pub fn shared_files(&self) -> &dyn SharedFiles {
        &*self.files
    }

    /// The SQLite backend, for tests that need its internals (a trigger that makes it
    /// refuse a write, its connections' settings).
    #[cfg(test)]
    pub(crate) fn sqlite(&self) -> &SqliteBackend {
        self.sqlite
            .as_deref()
            .expect("the store was opened on SQLite")
    }
}

impl std::ops::Deref for Store {
    type Target = dyn Backend;

    fn deref(&self) -> &dyn Backend {
        &*self.backend
    }
}
