//! The shaft angle an analysis averages on, with how it was obtained.

use crate::diagnostics::encoder::AngleTrack;
use crate::diagnostics::period::PeriodEstimate;
use crate::diagnostics::sync_energy::Refinement;

/// The angle of the encoder shaft at every sample, and its provenance for the report.
#[derive(Debug, Clone)]
pub struct Angle {
    /// The angle track the average resamples against.
    pub track: AngleTrack,
    /// Angle source as reported (`pulses`, ..., `period-estimated`, `order-tracked`).
    pub source: &'static str,
    /// The constant period behind it, when there is no encoder and no tracked angle.
    pub period: Option<PeriodEstimate>,
    /// The synchronous-energy refinement of that period.
    pub refinement: Option<Refinement>,
    /// The order tracking behind a tracked angle.
    pub tracking: Option<Tracking>,
}

/// How an order-tracked angle was obtained and how good it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// The tracked order (orders of the encoder shaft).
    pub order: f64,
    /// The speed range searched (fraction of the nominal).
    pub speed_range: f64,
    /// The tracked order's band SNR (dB).
    pub band_snr_db: f64,
    /// Residual phase jitter of the tracked order (rad RMS).
    pub jitter_rad: f64,
    /// Iterations of the demodulation.
    pub iterations: usize,
    /// The encoder shaft's speed (cycles per sample) against the sample position.
    pub speed: Vec<(f64, f64)>,
}

impl Angle {
    /// An encoder's angle.
    pub fn encoder(track: AngleTrack, source: &'static str) -> Self {
        Self {
            track,
            source,
            period: None,
            refinement: None,
            tracking: None,
        }
    }
}
