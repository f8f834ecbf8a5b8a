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

/// A cancellation flag that can be shared with another thread.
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
