//! [`Store`], the handle the rest of the program holds: a cheap `Clone` over the backend in
//! use, that dereferences to [`Backend`] so callers write `store.claim(..).await` whichever
//! database is behind it.

use std::path::Path;
use std::sync::Arc;

use super::backend::Backend;
use super::durability::Durability;
use super::error::StoreError;
use super::sqlite::SqliteBackend;

/// The store: a shared backend.
#[derive(Clone)]
pub struct Store {
    backend: Arc<dyn Backend>,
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
            #[cfg(test)]
            sqlite: Some(sqlite),
        })
    }

    /// A store over any backend.
    pub fn with_backend(backend: Arc<dyn Backend>) -> Store {
        Store {
            backend,
            #[cfg(test)]
            sqlite: None,
        }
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
