//! Progress reporting and cooperative cancellation for long computations.
//!
//! The CLI ignores progress; the service's workers forward it to the job row and set the
//! cancellation flag when a user cancels the job.

use std::sync::atomic::{AtomicBool, Ordering};

/// Receives progress and answers whether the work should stop.
pub trait Progress: Sync {
    /// Fraction done in [0, 1] and a short phrase saying what is being done.
    fn report(&self, _fraction: f64, _phrase: &str) {}
    /// Whether the caller asked to stop; polled between steps.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Progress that goes nowhere and never cancels.
pub struct Silent;

impl Progress for Silent {}

/// A sub-task's progress mapped into the share [lo, hi] of the caller's progress; the
/// cancellation request passes through unchanged.
pub struct Scaled<'a> {
    inner: &'a dyn Progress,
    lo: f64,
    hi: f64,
}

impl<'a> Scaled<'a> {
    /// Reports fraction f of the sub-task as lo + (hi − lo) f of `inner`.
    pub fn new(inner: &'a dyn Progress, lo: f64, hi: f64) -> Scaled<'a> {
        Scaled { inner, lo, hi }
    }
}

impl Progress for Scaled<'_> {
    fn report(&self, fraction: f64, phrase: &str) {
        self.inner.report(
            self.lo + (self.hi - self.lo) * fraction.clamp(0.0, 1.0),
            phrase,
        );
    }
    fn cancelled(&self) -> bool {
        self.inner.cancelled()
    }
}

/// A cancellation flag that can be shared with another thread. Part of the library's API, for
/// a caller that cancels a computation from another thread (the binary cancels through its
/// jobs' own progress; `tests/pipeline.rs` cancels an analysis with it).
#[derive(Debug, Default)]
pub struct CancelFlag(AtomicBool);

impl CancelFlag {
    /// Asks the work to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Progress for CancelFlag {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
