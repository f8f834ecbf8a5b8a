//! SQLite's query planner stability guarantee (`SQLITE_DBCONFIG_ENABLE_QPSG`), turned on for
//! every connection.
//!
//! Without it SQLite marks some statements with bound parameters (joins, `ORDER BY … LIMIT`)
//! as "re-prepare when rebound", and sqlx clears the bindings after every execution, so such
//! a statement was parsed and planned again on every run: measured with the bundled SQLite
//! (3.54) through its C API, 99 re-prepares in 100 runs of `Store::placement`, and 6–10 % of
//! the read threads' time under the service benchmark. With the guarantee the plan is made
//! once per connection, from the schema alone, which is also what a service wants: plans do
//! not change with the values a client sends.

use std::os::raw::c_int;

use sqlx::SqliteConnection;

/// Turns the guarantee on for `conn`.
pub(crate) async fn enable(conn: &mut SqliteConnection) -> Result<(), sqlx::Error> {
    let mut handle = conn.lock_handle().await?;
    let db = handle.as_raw_handle().as_ptr();
    let mut enabled: c_int = 0;
    // SAFETY: `db` is the open connection's handle, held exclusively through the lock for
    // the duration of the call; SQLITE_DBCONFIG_ENABLE_QPSG takes an int (1 = on) and an int
    // pointer that receives the new setting.
    let rc = unsafe {
        libsqlite3_sys::sqlite3_db_config(
            db,
            libsqlite3_sys::SQLITE_DBCONFIG_ENABLE_QPSG,
            1 as c_int,
            &mut enabled as *mut c_int,
        )
    };
    if rc != libsqlite3_sys::SQLITE_OK || enabled != 1 {
        return Err(sqlx::Error::Configuration(
            format!("SQLite refused the query planner stability guarantee (code {rc})").into(),
        ));
    }
    Ok(())
}

/// Whether the guarantee is on for `conn`.
#[cfg(test)]
pub(crate) async fn is_enabled(conn: &mut SqliteConnection) -> bool {
    let Ok(mut handle) = conn.lock_handle().await else {
        return false;
    };
    let db = handle.as_raw_handle().as_ptr();
    let mut enabled: c_int = -1;
    // SAFETY: as in `enable`; a negative first argument queries without changing.
    let rc = unsafe {
        libsqlite3_sys::sqlite3_db_config(
            db,
            libsqlite3_sys::SQLITE_DBCONFIG_ENABLE_QPSG,
            -1 as c_int,
            &mut enabled as *mut c_int,
        )
    };
    rc == libsqlite3_sys::SQLITE_OK && enabled == 1
}
