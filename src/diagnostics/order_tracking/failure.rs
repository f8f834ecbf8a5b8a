//! Why the tracker refuses to give an angle.

/// The typed reason a record cannot be order-tracked. The analysis then falls back to one
/// constant period and says why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackFailure {
    /// The parameters make no sense for this record.
    #[error("{0}")]
    BadParameter(String),
    /// The record is too short for the time-frequency map.
    #[error("the record has {len} samples, too few to track the speed (at least {needed})")]
    TooShort {
        /// Samples in the record.
        len: usize,
        /// Samples needed.
        needed: usize,
    },
    /// No line in the band of the tracked order.
    #[error("no line of order {order:.4} within the speed range: the ridge stands {line_db:.1} dB above the band's median power, less than {threshold_db} dB{edge}")]
    NoLine {
        /// The tracked order.
        order: f64,
        /// Median ridge-to-floor ratio (dB).
        line_db: f64,
        /// [`super::params::MIN_LINE_DB`].
        threshold_db: f64,
        /// Extra explanation (the ridge runs along the band's edge).
        edge: String,
    },
    /// Two lines of similar strength in the band.
    #[error("two competing lines within the speed range of order {order:.4}: the second ridge, on average {separation_percent:.1} % away in frequency, is only {difference_db:.1} dB weaker than the first; narrow speed_range or choose another track_order")]
    CompetingLines {
        /// The tracked order.
        order: f64,
        /// Mean relative distance between the two ridges (percent of the first).
        separation_percent: f64,
        /// How much weaker the second is (dB).
        difference_db: f64,
    },
    /// The tracked order's band holds too little signal over the noise.
    #[error("too little SNR: the tracked order's band is {snr_db:.1} dB above the noise, less than {threshold_db} dB")]
    TooLittleSnr {
        /// Band SNR (dB).
        snr_db: f64,
        /// [`super::params::MIN_BAND_SNR_DB`].
        threshold_db: f64,
    },
    /// The iteration did not settle.
    #[error("the angle did not converge: the last correction of the tracked order's phase was {cycles:.3} cycles RMS after {iterations} iterations")]
    Diverged {
        /// RMS of the last correction (cycles of the tracked order).
        cycles: f64,
        /// Iterations run.
        iterations: usize,
    },
}
