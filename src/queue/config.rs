//! The settings the workers and their settlers share.

use std::path::PathBuf;
use std::time::Duration;

/// Outcomes a worker may hand to its settler before it waits for them to be written.
pub const SETTLE_BACKLOG: usize = 4;

/// Worker settings.
#[derive(Debug, Clone)]
pub struct WorkerConfig {
    /// Prefix of the lease owner names (host, process, start time).
    pub owner_prefix: String,
    /// Lease length.
    pub lease: Duration,
    /// Heartbeat interval (well below the lease).
    pub heartbeat: Duration,
    /// Poll interval when the queue is empty (new submissions also wake the workers).
    pub poll: Duration,
    /// First retry delay; doubles per attempt, capped at 5 minutes.
    pub backoff_base: Duration,
    /// How long running jobs may take to finish at shutdown before they are released.
    pub shutdown_grace: Duration,
    /// Data directory (the files of the jobs' results).
    pub data_dir: PathBuf,
    /// Whether the test-only job kinds may run.
    pub test_jobs: bool,
    /// Most workers of this process that may run jobs of the long lane
    /// ([`crate::jobs::Lane::Long`]) at once; the others only take short ones.
    pub long_workers: usize,
    /// Longest an attempt may compute: then it is stopped and the job fails for good.
    pub job_timeout: Duration,
}
