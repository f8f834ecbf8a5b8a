//! The wake-up of the workers when a job becomes claimable: a task holding a `PgListener`
//! on `motorgear_jobs` (the channel migration 0001's trigger notifies) that wakes every
//! waiter of a `Notify` on each notification.
//!
//! When its connection drops, the task logs a warning and connects again (backing off while
//! the server is away); once it listens again it wakes everyone, because notifications sent
//! meanwhile were lost. It ends when the store closes.

use std::sync::Arc;
use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions};
use tokio::sync::Notify;

use super::connect::CONNECT_TIMEOUT;
use crate::store::error::StoreError;

/// The channel of the notifications.
pub(super) const CHANNEL: &str = "motorgear_jobs";

/// First wait before connecting again after a failed attempt; it doubles up to
/// [`BACKOFF_MAX`].
const BACKOFF_MIN: Duration = Duration::from_millis(250);
/// Longest wait between two attempts to connect again.
const BACKOFF_MAX: Duration = Duration::from_secs(30);

/// The listener's own pool of one connection, so it never takes one of the operations'.
pub(super) fn pool(options: PgConnectOptions) -> PgPool {
    PgPoolOptions::new()
        .max_connections(1)
        .acquire_timeout(CONNECT_TIMEOUT)
        .connect_lazy_with(options)
}

/// A listener on [`CHANNEL`], connected. It reports a lost connection (instead of
/// reconnecting by itself), so the task knows when to wake everyone.
async fn listen(pool: &PgPool) -> Result<PgListener, sqlx::Error> {
    let mut listener = PgListener::connect_with(pool).await?;
    listener.eager_reconnect(false);
    listener.listen(CHANNEL).await?;
    Ok(listener)
}

/// Starts listening (an error if the first connection fails) and spawns the task that
/// wakes `wake`'s waiters.
pub(super) async fn start(
    pool: PgPool,
    wake: Arc<Notify>,
) -> Result<tokio::task::AbortHandle, StoreError> {
    let listener = listen(&pool).await?;
    let task = tokio::spawn(run(listener, pool, wake));
    Ok(task.abort_handle())
}

/// Wakes the waiters on every notification, and once after each reconnection.
async fn run(mut listener: PgListener, pool: PgPool, wake: Arc<Notify>) {
    loop {
        match listener.try_recv().await {
            Ok(Some(_)) => {
                wake.notify_waiters();
                continue;
            }
            Ok(None) => {
                tracing::warn!(
                    "the PostgreSQL connection listening for new jobs dropped; connecting again"
                );
            }
            Err(sqlx::Error::PoolClosed) => return,
            Err(e) => {
                tracing::warn!("listening for new jobs failed ({e}); connecting again");
            }
        }
        drop(listener);
        let Some(again) = reconnect(&pool).await else {
            return;
        };
        listener = again;
        tracing::info!("listening for new jobs again");
        // Notifications sent while the connection was down are lost: every waiter looks.
        wake.notify_waiters();
    }
}

/// Connects a new listener, backing off between failed attempts; None once the store is
/// closed.
async fn reconnect(pool: &PgPool) -> Option<PgListener> {
    let mut backoff = BACKOFF_MIN;
    loop {
        match listen(pool).await {
            Ok(listener) => return Some(listener),
            Err(sqlx::Error::PoolClosed) => return None,
            Err(e) => {
                tracing::warn!(
                    "cannot listen for new jobs yet ({e}); trying again in {} ms",
                    backoff.as_millis()
                );
                tokio::time::sleep(backoff).await;
                backoff = (backoff * 2).min(BACKOFF_MAX);
            }
        }
    }
}
