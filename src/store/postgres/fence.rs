//! The arguments of the lease fence (`lease_fence!`), bound in one place so each fenced
//! statement binds them alike.

use sqlx::postgres::PgArguments;
use sqlx::query::Query;
use sqlx::Postgres;

/// A statement of PostgreSQL with its arguments so far.
pub(super) type PgQuery<'q> = Query<'q, Postgres, PgArguments>;

/// Binds the fence's job id (`$1`), lease owner (`$2`) and attempt (`$3`), before the
/// statement's other arguments.
pub(super) fn bind<'q>(q: PgQuery<'q>, id: &str, owner: &str, attempt: i64) -> PgQuery<'q> {
    q.bind(id).bind(owner).bind(attempt)
}
