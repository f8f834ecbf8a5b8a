//! The read-only connections: a fixed set handed out in turn.
//!
//! Not sqlx's pool, because that one pings every connection on its way back, from a task of
//! its own: with SQLite each statement is a round trip to the connection's thread, so the
//! ping doubled the thread hand-offs of the service's hottest requests (`GET /v1/jobs/{id}`
//! polled by clients) and kept each connection out of use for the extra hand-off. An
//! embedded database file has nothing to ping: a connection is only ever closed with the
//! process. A query whose future is dropped half-way leaves its connection usable: its
//! thread finishes or resets the statement before it takes the next command.

use std::sync::Mutex;

use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, SqliteConnection};
use tokio::sync::{Semaphore, SemaphorePermit};

use crate::store::error::StoreError;

/// A fixed set of read-only connections.
pub(crate) struct ReadPool {
    idle: Mutex<Vec<SqliteConnection>>,
    permits: Semaphore,
}

/// A connection lent out; it goes back when dropped.
pub(crate) struct ReadConn<'a> {
    pool: &'a ReadPool,
    conn: Option<SqliteConnection>,
    _permit: SemaphorePermit<'a>,
}

impl ReadPool {
    /// Opens `n` (at least one) connections.
    pub async fn open(options: &SqliteConnectOptions, n: u32) -> Result<ReadPool, StoreError> {
        let n = n.max(1) as usize;
        let mut idle = Vec::with_capacity(n);
        for _ in 0..n {
            let mut conn = options.connect().await?;
            super::planner_stability::enable(&mut conn).await?;
            idle.push(conn);
        }
        Ok(ReadPool {
            idle: Mutex::new(idle),
            permits: Semaphore::new(n),
        })
    }

    /// Waits for a free connection.
    pub async fn get(&self) -> Result<ReadConn<'_>, StoreError> {
        let permit = self
            .permits
            .acquire()
            .await
            .map_err(|_| StoreError::Batch("the store is closed".into()))?;
        // A permit guarantees an idle connection.
        let conn = self.idle.lock().ok().and_then(|mut idle| idle.pop());
        match conn {
            Some(conn) => Ok(ReadConn {
                pool: self,
                conn: Some(conn),
                _permit: permit,
            }),
            None => Err(StoreError::Batch("no read connection is available".into())),
        }
    }

    /// Refuses further use and closes the connections.
    pub async fn close(&self) {
        self.permits.close();
        let conns: Vec<SqliteConnection> = self
            .idle
            .lock()
            .map(|mut idle| idle.drain(..).collect())
            .unwrap_or_default();
        for c in conns {
            let _ = sqlx::Connection::close(c).await;
        }
    }
}

impl std::ops::Deref for ReadConn<'_> {
    type Target = SqliteConnection;
    fn deref(&self) -> &SqliteConnection {
        self.conn
            .as_ref()
            .expect("a lent connection is present until dropped")
    }
}

impl std::ops::DerefMut for ReadConn<'_> {
    fn deref_mut(&mut self) -> &mut SqliteConnection {
        self.conn
            .as_mut()
            .expect("a lent connection is present until dropped")
    }
}

impl Drop for ReadConn<'_> {
    fn drop(&mut self) {
        if let (Some(conn), Ok(mut idle)) = (self.conn.take(), self.pool.idle.lock()) {
            idle.push(conn);
        }
    }
}
