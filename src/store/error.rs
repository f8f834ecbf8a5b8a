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
    /// Whether the database did not answer (no live connection in time, a cut one, a server
    /// shutting down, starting up or refusing connections), as opposed to refusing the
    /// operation: worth a retry once it is back.
    pub fn is_unavailable(&self) -> bool {
        match self {
            StoreError::Db(
                sqlx::Error::PoolTimedOut | sqlx::Error::PoolClosed | sqlx::Error::Io(_),
            ) => true,
            StoreError::Db(sqlx::Error::Database(e)) => {
                e.code().is_some_and(|c| unavailable_code(&c, e.message()))
            }
            _ => false,
        }
    }
}

/// PostgreSQL's SQLSTATEs of a server that is not there for us: class 08 (connection
/// exception), 57P01-57P03 (shut down by an administrator, crashed, starting up), 53300
/// (too many connections), and 55000 when it is a database that does not accept
/// connections now (`ALTER DATABASE … ALLOW_CONNECTIONS false`, as while it is restored).
fn unavailable_code(code: &str, message: &str) -> bool {
    code.starts_with("08")
        || matches!(code, "57P01" | "57P02" | "57P03" | "53300")
        || (code == "55000" && message.contains("accepting connections"))
}

#[cfg(test)]
mod tests {
    use super::unavailable_code;

    #[test]
    fn a_server_away_is_unavailable_and_a_refused_statement_is_not() {
        assert!(unavailable_code("08006", "connection failure"));
        assert!(unavailable_code(
            "57P01",
            "terminating connection due to administrator command"
        ));
        assert!(unavailable_code(
            "57P03",
            "the database system is starting up"
        ));
        assert!(unavailable_code(
            "55000",
            "database \"x\" is not currently accepting connections"
        ));
        assert!(!unavailable_code(
            "55000",
            "cannot refresh materialized view"
        ));
        assert!(!unavailable_code("23505", "duplicate key value"));
        assert!(!unavailable_code("42P01", "relation does not exist"));
    }
}
