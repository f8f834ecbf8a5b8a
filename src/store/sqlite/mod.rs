//! The SQLite backend of the store: SQLite through sqlx, one writer connection and a set of
//! readers (WAL lets readers run beside the single writer), pragmas set in the connect
//! options so every connection has them, migrations from `migrations/`.
//!
//! Every multi-statement write runs in `BEGIN IMMEDIATE`, so it takes the write lock up front
//! and cannot fail half-way with SQLITE_BUSY (a deferred transaction's read-to-write upgrade
//! bypasses busy_timeout). The queue's hot writes (submissions, claims, completions) are
//! group-committed ([`batch`]).
//!
//! Each statement is a named constant beside its caller (the two that two operations share
//! say so), written nowhere else. The statements are static text (sqlx takes only static
//! SQL), so the parts several share are macros expanding to literals, for `concat!`:
//! `job_columns!`, `select_job!` and `lease_fence!` here, the record and history columns in
//! `records.rs`.

/// The job columns, as a literal for `concat!`.
macro_rules! job_columns {
    () => {
        "id, kind, lane, state, priority, asset, input, attempts, max_attempts, run_at, lease_owner, lease_until, cancel_requested, progress, progress_message, error, created_at, started_at, finished_at, updated_at, parent_id"
    };
}

/// The job of one id (one `?`), as a literal for `concat!`: read on its own
/// (`job_row::job_by_id`) and at the end of a submission's run.
macro_rules! select_job {
    () => {
        concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = ?")
    };
}

/// The lease fence of every write of an attempt's outcome (heartbeat, fail, mark_cancelled,
/// release, complete), as a literal for `concat!`: the job is still running under the
/// lease of this owner for this attempt. Its three `?` take the job id, the lease owner and
/// the attempt (`fence::bind`), so a fenced statement numbers none of its parameters
/// (sqlx counts unnumbered `?` from the first argument, whatever numbered ones come
/// before) and the fence is the last of them.
macro_rules! lease_fence {
    () => {
        "id = ? AND lease_owner = ? AND attempts = ? AND state = 'running'"
    };
}

mod backend;
mod batch;
mod claim;
mod completion;
mod family;
mod fence;
mod files;
mod job_row;
mod jobs;
mod placement;
mod planner_stability;
mod pools;
mod read_pool;
mod records;
mod submission;

pub(crate) use backend::SqliteBackend;

#[cfg(test)]
mod tests;
