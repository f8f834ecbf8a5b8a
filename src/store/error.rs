//! The store's error, in a module of its own so the interface, the handle and every backend
//! share it without depending on each other.

/// Store errors.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// Database or pool error (sqlx's, whichever database it drives).
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
    /// Migration error.
    #[error("database migration failed: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored JSON document does not parse (a bug or a corrupted row).
    #[error("stored JSON is invalid: {0}")]
    Json(#[from] serde_json::Error),
    /// The database server cannot be reached (its address and the cause).
    #[error("{0}")]
    Connect(String),
    /// A file the store reads or writes (a shared file's content).
    #[error("file {0}")]
    File(String),
    /// The group-commit task could not run the operation.
    #[error("database write failed: {0}")]
    Batch(String),
}

impl StoreError {
    /// Whether the database did not answer (no live connection in time, a cut one), as
    /// opposed to refusing the operation: worth a retry once it is back.
    pub fn is_unavailable(&self) -> bool {
        matches!(
            self,
            StoreError::Db(
                sqlx::Error::PoolTimedOut | sqlx::Error::PoolClosed | sqlx::Error::Io(_)
            )
        )
    }
}
