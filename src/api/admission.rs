//! Admission of new work: a submission is refused before its body is read when the queue is
//! full (503, in all; 429, for its asset) or the data directory's disk is nearly full (507),
//! so nothing the service already holds is put at risk by more than it can take.
//!
//! The queue limits are checked when the request arrives: concurrent submissions may pass
//! them by the number of requests in flight, which is bounded by the connection cap.

use axum::http::StatusCode;

use crate::data_dir::free_space::available_bytes;

use super::problem::Problem;
use super::state::AppState;

/// Seconds a refused client is asked to wait.
const RETRY_AFTER_S: u64 = 30;

/// Whether a submission for `asset` that will write about `bytes` may be accepted.
pub async fn admit(state: &AppState, asset: Option<&str>, bytes: u64) -> Result<(), Problem> {
    let a = state.admission;
    let depth = state
        .store
        .queue_depth(asset, a.max_queued.max(a.max_queued_per_asset))
        .await?;
    if depth.queued >= a.max_queued {
        return Err(Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "Queue full",
            format!(
                "{} jobs are queued, the server's limit (--max-queued-jobs); retry later",
                a.max_queued
            ),
        )
        .retry_after(RETRY_AFTER_S));
    }
    if let Some(asset) = asset {
        if depth.queued_for_asset >= a.max_queued_per_asset {
            return Err(Problem::new(
                StatusCode::TOO_MANY_REQUESTS,
                "Too many requests",
                format!(
                    "asset {asset:?} has {} jobs queued, the server's limit per asset (--max-queued-per-asset); retry once some have run",
                    a.max_queued_per_asset
                ),
            )
            .retry_after(RETRY_AFTER_S));
        }
    }
    check_space(state, bytes)
}

/// Whether writing `bytes` more keeps the disk's free space above the minimum (507 if not).
pub fn check_space(state: &AppState, bytes: u64) -> Result<(), Problem> {
    let min = state.admission.min_free_space;
    let free = available_bytes(state.data.root()).map_err(Problem::internal)?;
    if free.saturating_sub(bytes) < min {
        return Err(Problem::new(
            StatusCode::INSUFFICIENT_STORAGE,
            "Insufficient storage",
            format!(
                "the server's disk has {free} bytes free and keeps at least {min} (--min-free-space); nothing was stored"
            ),
        ));
    }
    Ok(())
}
