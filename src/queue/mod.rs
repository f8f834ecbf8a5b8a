//! Workers that run queued jobs: claim with a lease, heartbeat from a separate task, run the
//! job on a computation thread, and a settler per worker that writes the outcome fenced by
//! the lease. Plus the maintenance tasks (expired-lease rescue, WAL checkpoint).

mod compute_pool;
pub mod finish;
mod settle;
pub mod worker;

pub use worker::{spawn_maintenance, spawn_workers, WorkerConfig};
