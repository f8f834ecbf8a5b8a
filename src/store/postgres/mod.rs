//! The PostgreSQL backend of the store: PostgreSQL through sqlx, one pool of connections
//! (`PgPoolOptions`), migrations from `migrations/postgres/` run at connect under an
//! advisory lock ([`connect`]).
//!
//! No group commit, unlike SQLite's backend: PostgreSQL has many concurrent writers, row
//! locks instead of one database lock, and commits that share WAL flushes among the
//! connections committing at once (`commit_delay` aside, a flush covers every commit
//! record written before it), so one transaction per operation on a pool of connections
//! already shares the fsyncs under load, and funnelling the hot writes through one task
//! would only serialize them again.
//!
//! The operations keep the SQLite backend's semantics with PostgreSQL's means:
//! - the claim locks the head of the queue with `FOR UPDATE SKIP LOCKED` inside its
//!   `UPDATE`, so concurrent claimers (of this process or others) take different jobs
//!   without waiting for each other ([`claim`]);
//! - every write that reads before it writes locks the job row first (`FOR UPDATE`), and
//!   the operations that change a job and its record (completion, deletion of a record)
//!   lock the job before the record, so they serialize without deadlocking;
//! - a submission under an Idempotency-Key inserts the key last, `ON CONFLICT DO NOTHING`:
//!   a concurrent submission with the same key waits for the first and then replays it
//!   ([`submission`]);
//! - a trigger (migration 0001) notifies `motorgear_jobs` whenever a job becomes
//!   claimable, and [`listener`] turns the notifications into wake-ups of the workers.
//!
//! Statements number their parameters (`$1`…); the ones several share are macros expanding
//! to literals, for `concat!`: `job_columns!` and `lease_fence!` here.

/// The job columns, as a literal for `concat!`.
macro_rules! job_columns {
    () => {
        "id, kind, lane, state, priority, asset, input, attempts, max_attempts, run_at, lease_owner, lease_until, cancel_requested, progress, progress_message, error, created_at, started_at, finished_at, updated_at, parent_id"
    };
}

/// The lease fence of every write of an attempt's outcome (heartbeat, fail, mark_cancelled,
/// release, complete), as a literal for `concat!`: the job is still running under the
/// lease of this owner for this attempt. It takes `$1` the job id, `$2` the lease owner and
/// `$3` the attempt (`fence::bind`, which binds them first); a fenced statement numbers its
/// other parameters from `$4`.
macro_rules! lease_fence {
    () => {
        "id = $1 AND lease_owner = $2 AND attempts = $3 AND state = 'running'"
    };
}

mod backend;
mod claim;
mod completion;
mod connect;
mod family;
mod fence;
mod files;
mod job_row;
mod jobs;
mod listener;
mod placement;
mod records;
mod submission;

pub(crate) use backend::PgBackend;

#[cfg(test)]
mod tests;
