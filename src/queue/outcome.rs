//! How an attempt ended, as the worker hands it to its settler: one enum, so the settler
//! writes each way an attempt can end in exactly one place and none is left unmatched.

use std::time::Duration;

use tokio::task::JoinHandle;

use crate::jobs::{Computed, JobError, JobKind};
use crate::store::JobRow;

use super::compute_pool::Answer;

/// How the computation of an attempt ended.
pub(crate) enum Outcome {
    /// It produced an output, to be finished by its kind and stored.
    Done(JobKind, Box<Computed>),
    /// The job said why it has no output (never [`JobError::Cancelled`]: see `Stopped`).
    Failed(JobError),
    /// It stopped at a cancellation check, for this reason.
    Stopped(Stop),
    /// The heartbeat found the lease gone (this worker was presumed dead and the job
    /// re-claimed), and the computation stopped: the job belongs to another attempt.
    Lost,
    /// It panicked (the message).
    Panicked(String),
    /// The computation thread went away before answering.
    ThreadStopped,
    /// No worker of this process runs jobs of its kind.
    UnknownKind,
}

/// Why a computation was asked to stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Stop {
    /// A user asked to cancel the job.
    User,
    /// It computed longer than this limit (`--job-timeout-seconds`).
    TimedOut(Duration),
    /// The shutdown grace period ran out: the job goes back to the queue.
    Shutdown,
}

/// What the heartbeat and the worker saw while the job computed, which tells why a
/// cancelled computation stopped.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StopSignals {
    /// The heartbeat found the lease gone.
    pub lost: bool,
    /// A user asked to cancel.
    pub user_cancel: bool,
    /// The attempt was stopped after computing this long.
    pub timed_out: Option<Duration>,
}

impl Outcome {
    /// The outcome of a computation's answer. A cancelled computation stopped for the
    /// first reason that applies: a lost lease (nothing may be written), a user's cancel,
    /// the time limit, else the shutdown.
    pub fn of(
        kind: JobKind,
        answer: Answer<Result<Computed, JobError>>,
        seen: StopSignals,
    ) -> Outcome {
        match answer {
            Answer::Value(Ok(c)) => Outcome::Done(kind, Box::new(c)),
            Answer::Value(Err(JobError::Cancelled)) => match seen {
                StopSignals { lost: true, .. } => Outcome::Lost,
                StopSignals {
                    user_cancel: true, ..
                } => Outcome::Stopped(Stop::User),
                StopSignals {
                    timed_out: Some(limit),
                    ..
                } => Outcome::Stopped(Stop::TimedOut(limit)),
                _ => Outcome::Stopped(Stop::Shutdown),
            },
            Answer::Value(Err(e)) => Outcome::Failed(e),
            Answer::Panicked(message) => Outcome::Panicked(message),
            Answer::Stopped => Outcome::ThreadStopped,
        }
    }
}

/// One attempt at a job, computed, waiting to be written.
pub(crate) struct Attempt {
    /// The job as claimed.
    pub job: JobRow,
    /// Time from claim to the end of the computation (s).
    pub seconds: f64,
    /// How it ended.
    pub outcome: Outcome,
    /// The heartbeat, stopped once the outcome is written.
    pub beat: Option<JoinHandle<()>>,
}

impl Attempt {
    /// A job of a kind no worker runs.
    pub fn unknown_kind(job: JobRow) -> Attempt {
        Attempt {
            job,
            seconds: 0.0,
            outcome: Outcome::UnknownKind,
            beat: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cancelled() -> Answer<Result<Computed, JobError>> {
        Answer::Value(Err(JobError::Cancelled))
    }

    fn stop_of(seen: StopSignals) -> Option<Stop> {
        match Outcome::of(JobKind::TestSleep, cancelled(), seen) {
            Outcome::Stopped(s) => Some(s),
            Outcome::Lost => None,
            _ => panic!("a cancelled computation is stopped or lost"),
        }
    }

    #[test]
    fn a_cancelled_computation_stops_for_the_first_reason_that_applies() {
        let limit = Some(Duration::from_secs(5));
        let all = StopSignals {
            lost: true,
            user_cancel: true,
            timed_out: limit,
        };
        assert_eq!(stop_of(all), None, "a lost lease comes first");
        let user = StopSignals { lost: false, ..all };
        assert_eq!(stop_of(user), Some(Stop::User));
        let timeout = StopSignals {
            user_cancel: false,
            ..user
        };
        assert_eq!(
            stop_of(timeout),
            Some(Stop::TimedOut(Duration::from_secs(5)))
        );
        assert_eq!(stop_of(StopSignals::default()), Some(Stop::Shutdown));
    }

    #[test]
    fn other_answers_keep_their_meaning_whatever_was_seen() {
        let seen = StopSignals {
            lost: true,
            user_cancel: true,
            timed_out: None,
        };
        let failed = Answer::Value(Err(JobError::Invalid("bad".into())));
        assert!(matches!(
            Outcome::of(JobKind::TestSleep, failed, seen),
            Outcome::Failed(JobError::Invalid(m)) if m == "bad"
        ));
        let panicked = Answer::Panicked("boom".into());
        assert!(matches!(
            Outcome::of(JobKind::TestSleep, panicked, seen),
            Outcome::Panicked(m) if m == "boom"
        ));
        assert!(matches!(
            Outcome::of(JobKind::TestSleep, Answer::Stopped, seen),
            Outcome::ThreadStopped
        ));
    }
}
