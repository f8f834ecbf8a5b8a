//! The service's durable store: SQLite through sqlx, one writer connection and a pool of
//! readers (WAL lets readers run beside the single writer), pragmas set in the connect
//! options so every connection has them, migrations from `migrations/`.
//!
//! Every multi-statement write runs in `BEGIN IMMEDIATE`, so it takes the write lock up front
//! and cannot fail half-way with SQLITE_BUSY (a deferred transaction's read-to-write upgrade
//! bypasses busy_timeout).

/// The job columns, as a literal for `concat!` (sqlx only takes static SQL strings).
macro_rules! job_columns {
    () => {
        "id, kind, lane, state, priority, asset, input, attempts, max_attempts, run_at, lease_owner, lease_until, cancel_requested, progress, progress_message, error, created_at, started_at, finished_at, updated_at"
    };
}

pub(crate) mod batch;
mod error;
pub mod files;
pub mod jobs;
mod planner_stability;
mod read_pool;
pub mod records;
#[cfg(test)]
mod tests;

use std::path::Path;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::SqlitePool;

pub use error::StoreError;
pub use jobs::{
    CancelOutcome, ClaimLanes, Completion, JobFilter, JobRow, JobState, NewJob, QueueDepth,
};
pub use records::{
    BaselineRow, ChannelPlacement, ChannelRow, HistoryPoint, IdempotencyKey, NewRecord, Placement,
    RecordOrder, RecordRow, SubmitOutcome,
};

/// Durability of commits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Durability {
    /// `synchronous=FULL`: a commit survives power loss (the default).
    Full,
    /// `synchronous=NORMAL`: the last commits may be lost on power loss (never on a crash
    /// of the process).
    Normal,
}

/// The store.
#[derive(Clone)]
pub struct Store {
    write: SqlitePool,
    read: Arc<read_pool::ReadPool>,
    batcher: tokio::sync::mpsc::Sender<batch::Op>,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

impl Store {
    /// Opens (creating if needed) and migrates the database file.
    pub async fn open(
        path: &Path,
        durability: Durability,
        readers: u32,
    ) -> Result<Store, StoreError> {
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
        let read = Arc::new(read_pool::ReadPool::open(&base.read_only(true), readers).await?);
        let batcher = batch::spawn(write.clone());
        Ok(Store {
            write,
            read,
            batcher,
        })
    }

    /// Whether both pools answer.
    pub async fn ping(&self) -> bool {
        let read = match self.read().await {
            Ok(mut c) => sqlx::query("SELECT 1").execute(&mut *c).await.is_ok(),
            Err(_) => false,
        };
        read && sqlx::query("SELECT 1").execute(&self.write).await.is_ok()
    }

    /// Folds the WAL back into the database and truncates it (run periodically: long-lived
    /// readers can starve SQLite's passive auto-checkpoint).
    pub async fn checkpoint(&self) -> Result<(), StoreError> {
        sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)")
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// Closes both pools (after `PRAGMA optimize`).
    pub async fn close(&self) {
        let _ = sqlx::query("PRAGMA optimize").execute(&self.write).await;
        self.read.close().await;
        self.write.close().await;
    }

    pub(crate) fn writer(&self) -> &SqlitePool {
        &self.write
    }

    /// A read-only connection (WAL: readers never wait for the writer).
    pub(crate) async fn read(&self) -> Result<read_pool::ReadConn<'_>, StoreError> {
        self.read.get().await
    }
}
