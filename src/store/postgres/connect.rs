//! Connecting: the connect options (durability), a first connection that tells an
//! unreachable server apart quickly and by name, the migrations under an advisory lock, and
//! the pool.
//!
//! On the migrations' lock: sqlx 0.9's PostgreSQL migrator already takes
//! `pg_advisory_lock` for the whole run (its key is derived from the database name; it is
//! taken before the migrations table is created and released after the last migration), so
//! two of its runs on one database never interleave. The store does not rely on that
//! detail: it takes its own session lock, [`MIGRATION_LOCK_KEY`], around the run, on a
//! dedicated connection that is closed afterwards, and runs the migrator on a connection
//! of its own, closed afterwards too. So the guarantee holds whatever sqlx's locking does
//! (`set_locking`, a changed key), and a migration that fails (sqlx then returns before
//! its unlock) cannot leave a lock held on a connection the store goes on using. Advisory locks belong to one database, so stores on different
//! databases of a server do not wait for each other.

use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgPool, PgPoolOptions};
use sqlx::{ConnectOptions, Connection, PgConnection};

use crate::store::durability::Durability;
use crate::store::error::StoreError;

/// The key of the session advisory lock the migrations run under: "motorgea" in ASCII, as
/// a big-endian 64-bit integer (`pg_advisory_lock(7885649494558598497)`).
pub(super) const MIGRATION_LOCK_KEY: i64 = 0x6d6f_746f_7267_6561;

/// Longest the first connection attempt may take: an unreachable server fails the start
/// within this, with its address and the cause.
pub(super) const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);

/// Takes the migrations' lock (waiting for another process's migrations to end).
const LOCK: &str = "SELECT pg_advisory_lock($1)";
/// Releases it.
const UNLOCK: &str = "SELECT pg_advisory_unlock($1)";

/// The connect options of `url` (already checked by `DatabaseUrl`) with the durability
/// asked for: `synchronous_commit` on (a commit survives a crash of the server or the
/// machine) or off (the last commits may be lost on such a crash, never on a crash of the
/// process; the database stays consistent).
pub(super) fn options(url: &str, durability: Durability) -> Result<PgConnectOptions, StoreError> {
    let sync = match durability {
        Durability::Full => "on",
        Durability::Normal => "off",
    };
    let options: PgConnectOptions = url.parse()?;
    Ok(options
        .application_name("motorgear")
        .options([("synchronous_commit", sync)]))
}

/// Where the options point, for messages: `host:port/database`.
pub(super) fn target(options: &PgConnectOptions) -> String {
    format!(
        "{}:{}/{}",
        options.get_host(),
        options.get_port(),
        options.get_database().unwrap_or("(default database)")
    )
}

/// Opens one connection within [`CONNECT_TIMEOUT`], or says which server could not be
/// reached and why.
pub(super) async fn connect_once(options: &PgConnectOptions) -> Result<PgConnection, StoreError> {
    let unreachable = |cause: String| {
        StoreError::Connect(format!(
            "cannot connect to PostgreSQL at {}: {cause}",
            target(options)
        ))
    };
    match tokio::time::timeout(CONNECT_TIMEOUT, options.connect()).await {
        Ok(Ok(conn)) => Ok(conn),
        Ok(Err(e)) => Err(unreachable(e.to_string())),
        Err(_) => Err(unreachable(format!(
            "no answer within {} s",
            CONNECT_TIMEOUT.as_secs()
        ))),
    }
}

/// Runs the migrations of `migrations/postgres/` under the migrations' lock, held by a
/// dedicated connection that is closed afterwards (which releases the lock in any case).
/// The migrator runs on a pool of one connection of its own (a pool, because sqlx's
/// migrator on a bare connection makes the future not `Send` for every lifetime), closed
/// afterwards too.
pub(super) async fn migrate(options: &PgConnectOptions) -> Result<(), StoreError> {
    let mut lock = connect_once(options).await?;
    sqlx::query(LOCK)
        .bind(MIGRATION_LOCK_KEY)
        .execute(&mut lock)
        .await?;
    let migrator = PgPoolOptions::new()
        .max_connections(1)
        .acquire_timeout(CONNECT_TIMEOUT)
        .connect_lazy_with(options.clone());
    let run = sqlx::migrate!("./migrations/postgres").run(&migrator).await;
    migrator.close().await;
    if run.is_ok() {
        sqlx::query(UNLOCK)
            .bind(MIGRATION_LOCK_KEY)
            .execute(&mut lock)
            .await?;
    }
    // Closing ends the session, and with it any lock it still holds.
    let _ = lock.close().await;
    Ok(run?)
}

/// Longest an operation waits for a connection of the pool (all busy, or the server gone
/// meanwhile) before it fails.
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(30);

/// The pool of `size` connections (at least one), opened lazily: [`connect_once`] has
/// already shown the server answers. A connection is checked before it is lent (sqlx's
/// default): a server connection can drop, unlike an embedded file.
pub(super) fn pool(options: PgConnectOptions, size: u32) -> PgPool {
    PgPoolOptions::new()
        .max_connections(size.max(1))
        .acquire_timeout(ACQUIRE_TIMEOUT)
        .connect_lazy_with(options)
}
