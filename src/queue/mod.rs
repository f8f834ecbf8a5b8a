//! Workers that run queued jobs: claim with a lease, heartbeat from a separate task, run the
//! job on a computation thread, and a settler per worker that writes the outcome fenced by
//! the lease. Plus the maintenance tasks (expired-lease rescue, WAL checkpoint). What a job
//! computes and how its result is finished is its kind's business ([`crate::jobs::attempt`]).

mod compute_pool;
mod config;
mod joined_input;
mod local_input;
mod outcome;
mod settle;
pub mod worker;

pub use config::{WorkerConfig, SETTLE_BACKLOG};
pub use worker::{spawn_maintenance, spawn_workers};
