//! The arguments of the lease fence (`lease_fence!`), bound in one place so each fenced
//! statement binds them alike.

use sqlx::query::Query;
use sqlx::sqlite::SqliteArguments;
use sqlx::Sqlite;

/// A statement of SQLite with its arguments so far.
pub(super) type SqliteQuery<'q> = Query<'q, Sqlite, SqliteArguments>;

/// Binds the fence's job id, lease owner and attempt, after the statement's other
/// arguments.
pub(super) fn bind<'q>(q: SqliteQuery<'q>, id: &str, owner: &str, attempt: i64) -> SqliteQuery<'q> {
    q.bind(id).bind(owner).bind(attempt)
}
