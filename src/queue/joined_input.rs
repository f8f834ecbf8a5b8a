//! A parent job's input with its children's results: a fanned-out campaign, claimed once
//! every scenario job succeeded, reads their results from the store here (async, before
//! its run step) and joins them on its computation thread ([`crate::jobs::campaign`]).

use crate::jobs::campaign::{fans_out, join_input};
use crate::jobs::{JobError, JobKind};
use crate::store::{now_ms, JobRow, Store};

/// The input the run step of `job` reads: the stored one, or for a fanned-out campaign the
/// stored one with its children's results.
pub(crate) async fn joined_input(
    store: &Store,
    kind: JobKind,
    job: &JobRow,
) -> Result<String, JobError> {
    if kind != JobKind::Campaign || !fans_out(&job.input) {
        return Ok(job.input.clone());
    }
    let children = store
        .children_results(&job.id)
        .await
        .map_err(|e| JobError::Transient(format!("reading the scenario jobs' results: {e}")))?;
    let wall_s = (now_ms() - job.created_at).max(0) as f64 / 1000.0;
    join_input(&job.input, &children, wall_s)
}
