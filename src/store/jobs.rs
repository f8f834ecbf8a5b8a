//! The job queue's neutral types: a job as stored, what is submitted, and what each of the
//! queue's operations reports (docs/service.md, "The queue"). Every backend reads and writes
//! these; the statements are the backend's.

use serde::Serialize;

/// Job states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Waiting to be claimed (possibly after a retry backoff).
    Queued,
    /// Claimed by a worker holding a lease.
    Running,
    /// Finished with a result.
    Succeeded,
    /// Finished with an error.
    Failed,
    /// Cancelled by a user.
    Cancelled,
}

impl JobState {
    /// The name stored and reported.
    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Succeeded => "succeeded",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    /// Parses a stored or requested state.
    pub fn parse(s: &str) -> Option<JobState> {
        Some(match s {
            "queued" => JobState::Queued,
            "running" => JobState::Running,
            "succeeded" => JobState::Succeeded,
            "failed" => JobState::Failed,
            "cancelled" => JobState::Cancelled,
            _ => return None,
        })
    }

    /// All states, for metrics.
    pub const ALL: [JobState; 5] = [
        JobState::Queued,
        JobState::Running,
        JobState::Succeeded,
        JobState::Failed,
        JobState::Cancelled,
    ];
}

/// A job to insert.
#[derive(Debug, Clone)]
pub struct NewJob {
    /// Id (UUIDv7 text).
    pub id: String,
    /// Kind (`analyze`, ...).
    pub kind: String,
    /// Higher runs first.
    pub priority: i64,
    /// Asset the job belongs to, if any.
    pub asset: Option<String>,
    /// Validated input (JSON).
    pub input: serde_json::Value,
    /// Attempts before a transient failure becomes final.
    pub max_attempts: i64,
    /// Its lane: `short` or `long` (see [`ClaimLanes`]).
    pub lane: &'static str,
}

/// Which lanes a claim may take from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimLanes {
    /// Any job (the best due one of either lane).
    Any,
    /// Only short jobs: the worker's process already runs as many long ones as it allows.
    ShortOnly,
}

/// Jobs waiting in the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QueueDepth {
    /// Queued jobs in all.
    pub queued: i64,
    /// Queued jobs of the asset asked about.
    pub queued_for_asset: i64,
}

/// A job row.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    /// Id.
    pub id: String,
    /// Kind.
    pub kind: String,
    /// Lane (`short` or `long`).
    pub lane: String,
    /// State.
    pub state: JobState,
    /// Priority.
    pub priority: i64,
    /// Asset.
    pub asset: Option<String>,
    /// Input JSON text.
    pub input: String,
    /// Attempts started so far.
    pub attempts: i64,
    /// Attempt limit.
    pub max_attempts: i64,
    /// Not claimed before this time (ms).
    pub run_at: i64,
    /// Worker holding the lease.
    pub lease_owner: Option<String>,
    /// Lease expiry (ms).
    pub lease_until: Option<i64>,
    /// A user asked to cancel.
    pub cancel_requested: bool,
    /// Progress in [0, 1].
    pub progress: f64,
    /// What the job is doing.
    pub progress_message: Option<String>,
    /// Error (JSON object) of a failed job, or the last transient error of a retried one.
    pub error: Option<String>,
    /// Created (ms).
    pub created_at: i64,
    /// First started (ms).
    pub started_at: Option<i64>,
    /// Finished (ms).
    pub finished_at: Option<i64>,
    /// Last change (ms).
    pub updated_at: i64,
    /// The job this one is a part of (a campaign's scenario job names its campaign).
    pub parent_id: Option<String>,
}

impl JobRow {
    /// Whether this is a parent waiting for its children: `running` without a lease (a
    /// fan-out campaign's job while its scenario jobs run; see [`super::Backend::submit_family`]).
    pub fn waits_for_children(&self) -> bool {
        self.state == JobState::Running && self.lease_owner.is_none()
    }
}

/// Filters of a job listing.
#[derive(Debug, Clone, Default)]
pub struct JobFilter {
    /// Only this state.
    pub state: Option<JobState>,
    /// Only this kind.
    pub kind: Option<String>,
    /// Only this asset.
    pub asset: Option<String>,
    /// Only the children of this job.
    pub parent: Option<String>,
}

/// What a cancel request did.
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// A queued job is now cancelled.
    Cancelled(JobRow),
    /// A running job was asked to stop; its worker will stop it.
    Requested(JobRow),
    /// The job had already finished.
    AlreadyFinished(JobRow),
    /// No such job.
    NotFound,
}

/// What a heartbeat learnt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heartbeat {
    /// The lease is extended; `cancel` says whether a user asked to stop.
    Alive {
        /// Cancel requested.
        cancel: bool,
    },
    /// The lease is no longer ours (expired and re-claimed, or the job was deleted).
    Lost,
}

/// What a completion did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Completion {
    /// The result (and the record's channels) are stored; the job succeeded.
    Stored,
    /// A cancel was requested meanwhile (by a user, or by deleting the job's record): the
    /// job is cancelled and its result discarded.
    Cancelled,
    /// The lease is no longer ours: nothing was written.
    LeaseLost,
}

/// How a failed attempt ends.
#[derive(Debug, Clone, PartialEq)]
pub enum FailAction {
    /// Back to the queue, not before `run_at` (ms).
    Retry {
        /// Earliest next claim (ms).
        run_at: i64,
    },
    /// Final failure.
    Fail,
}
