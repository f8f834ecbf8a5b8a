//! The backend's connections: one writer (a pool of one, which the group-commit task and
//! the other writes take in turn) and a fixed set of read-only connections, all opened
//! with the same pragmas, the database migrated on open.

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::SqlitePool;

use super::planner_stability;
use super::read_pool::{ReadConn, ReadPool};
use crate::store::durability::Durability;
use crate::store::error::StoreError;

/// Answers whether a connection is alive.
const PING: &str = "SELECT 1";
/// Folds the WAL back into the database and truncates it.
const CHECKPOINT: &str = "PRAGMA wal_checkpoint(TRUNCATE)";
/// Lets SQLite refresh its statistics before the connections close.
const OPTIMIZE: &str = "PRAGMA optimize";

/// The writer and the readers.
pub(super) struct Pools {
    write: SqlitePool,
    read: ReadPool,
}

impl Pools {
    /// Opens (creating if needed) and migrates the database file.
    pub(super) async fn open(
        path: &Path,
        durability: Durability,
        readers: u32,
    ) -> Result<Pools, StoreError> {
        let url = format!("sqlite://{}", path.display());
        let base = SqliteConnectOptions::from_str(&url)?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(match durability {
                Durability::Full => SqliteSynchronous::Full,
                Durability::Normal => SqliteSynchronous::Normal,
            })
            .busy_timeout(Duration::from_secs(30))
            .foreign_keys(true)
            .pragma("journal_size_limit", "67108864")
            .pragma("temp_store", "memory");
        // No ping before each acquire (sqlx's default): an embedded database file cannot lose
        // its connection, and with SQLite every statement, the ping included, is a round trip
        // to the connection's thread.
        let write = SqlitePoolOptions::new()
            .max_connections(1)
            .min_connections(1)
            .test_before_acquire(false)
            .after_connect(|conn, _| Box::pin(planner_stability::enable(conn)))
            .acquire_timeout(Duration::from_secs(60))
            .connect_with(base.clone())
            .await?;
        sqlx::migrate!("./migrations").run(&write).await?;
        let read = ReadPool::open(&base.read_only(true), readers).await?;
        Ok(Pools { write, read })
    }

    /// The writer.
    pub(super) fn writer(&self) -> &SqlitePool {
        &self.write
    }

    /// A read-only connection (WAL: readers never wait for the writer).
    pub(super) async fn read(&self) -> Result<ReadConn<'_>, StoreError> {
        self.read.get().await
    }

    /// Whether a reader and the writer answer.
    pub(super) async fn ping(&self) -> bool {
        let read = match self.read().await {
            Ok(mut c) => sqlx::query(PING).execute(&mut *c).await.is_ok(),
            Err(_) => false,
        };
        read && sqlx::query(PING).execute(&self.write).await.is_ok()
    }

    /// Folds the WAL back into the database and truncates it (run periodically: long-lived
    /// readers can starve SQLite's passive auto-checkpoint).
    pub(super) async fn checkpoint(&self) -> Result<(), StoreError> {
        sqlx::query(CHECKPOINT).execute(&self.write).await?;
        Ok(())
    }

    /// Closes the readers and the writer (after `PRAGMA optimize`).
    pub(super) async fn close(&self) {
        let _ = sqlx::query(OPTIMIZE).execute(&self.write).await;
        self.read.close().await;
        self.write.close().await;
    }
}
