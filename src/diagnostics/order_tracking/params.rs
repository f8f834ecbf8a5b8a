//! What the tracker needs to know about the machine, and the thresholds it decides with.

/// The least median ratio (dB) of the ridge's power to the median power of the band, frame
/// by frame, for the band to hold a line. White noise gives about 9 dB: the largest of a few
/// hundred exponentially distributed bin powers is ln(bins) ≈ 6 times their mean, 8.7 times
/// their median.
pub const MIN_LINE_DB: f64 = 12.0;

/// A second ridge, away from the first by more than a main lobe, whose median power is
/// within this many dB of the first competes with it: the tracker cannot tell which line
/// is the tracked order and refuses.
pub const COMPETING_DB: f64 = 3.0;

/// The least band SNR (dB) of the tracked order after the iteration. Below it the phase
/// noise, about 1/√(2·SNR) rad, exceeds 0.22 rad of the tracked order (3.6 % of its period).
pub const MIN_BAND_SNR_DB: f64 = 10.0;

/// The iteration has converged when the RMS of one iteration's correction of the tracked
/// order's phase is below this many cycles (0.0063 rad).
pub const CONVERGED_CYCLES: f64 = 1e-3;

/// An iteration whose last correction is still larger than this many cycles of the tracked
/// order (RMS) has not converged, and its angle is refused.
pub const DIVERGED_CYCLES: f64 = 0.05;

/// Iterations allowed in each of the two stages.
pub const MAX_ITERATIONS: usize = 12;

/// Harmonics of the tracked order combined in the second stage (those above the angle
/// domain's usable band or below [`MIN_BAND_SNR_DB`] are left out).
pub const HARMONICS: usize = 4;

/// The tracker's inputs, all in samples of the record and orders of the shaft whose angle
/// is tracked (the encoder shaft of the analysis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackParams {
    /// Nominal period (samples per revolution).
    pub nominal_period: f64,
    /// The tracked order (cycles per revolution): the mesh order, or a shaft harmonic.
    pub order: f64,
    /// Relative half-width of the speed range around the nominal (0.2 = ±20 %).
    pub speed_range: f64,
    /// Spacing (orders) of the sidebands around the tracked line: the carrier order on a
    /// ring-fixed planetary stage, whose rotation modulates the mesh a housing sensor sees.
    pub sideband_spacing: f64,
    /// Spacing (orders) of the planet-passing sidebands, the strongest ones: planets times
    /// the carrier order. Not less than `sideband_spacing`.
    pub pass_spacing: f64,
}

impl TrackParams {
    /// Half-width (orders) of the first stage's band: half the planet-passing spacing, so
    /// that those sidebands stay out of the phase while a fast speed ripple's own sidebands
    /// stay in, and no wider than the speed range itself.
    pub fn first_band(&self) -> f64 {
        (0.5 * self.pass_spacing).min(self.order * self.speed_range)
    }

    /// Half-width (orders) of the second stage's band: half the carrier's sideband spacing,
    /// between a quarter and a half of the first band.
    pub fn final_band(&self) -> f64 {
        let first = self.first_band();
        (0.5 * self.sideband_spacing).clamp(0.25 * first, 0.5 * first)
    }

    /// Checks the values; the message names the parameter.
    pub fn check(&self) -> Result<(), String> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(self.nominal_period) && self.nominal_period >= 8.0) {
            return Err(format!(
                "the nominal period must be at least 8 samples, got {}",
                self.nominal_period
            ));
        }
        if !ok(self.order) {
            return Err(format!(
                "the tracked order must be positive, got {}",
                self.order
            ));
        }
        if !(ok(self.speed_range) && self.speed_range < 0.5) {
            return Err(format!(
                "the speed range must be in (0, 0.5), got {}",
                self.speed_range
            ));
        }
        if !(ok(self.sideband_spacing) && ok(self.pass_spacing)) {
            return Err(format!(
                "the sideband spacings must be positive, got {} and {}",
                self.sideband_spacing, self.pass_spacing
            ));
        }
        let highest = self.order * (1.0 + self.speed_range) / self.nominal_period;
        if highest >= 0.45 {
            return Err(format!(
                "the tracked order {} at {:.3} cycles per sample at the top of the speed range is above 0.45 of the sample rate",
                self.order, highest
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_follow_the_sidebands() {
        // The paper's stage on the sun: carrier order 13/75, four planets.
        let c = 13.0 / 75.0;
        let p = TrackParams {
            nominal_period: 1000.0,
            order: 13.0 * 62.0 / 75.0,
            speed_range: 0.2,
            sideband_spacing: c,
            pass_spacing: 4.0 * c,
        };
        assert!((p.first_band() - 2.0 * c).abs() < 1e-12);
        assert!((p.final_band() - 0.5 * c).abs() < 1e-12);
        assert!(p.check().is_ok());
        let narrow = TrackParams {
            speed_range: 0.01,
            ..p
        };
        assert!((narrow.first_band() - p.order * 0.01).abs() < 1e-12);
        let fast = TrackParams {
            nominal_period: 25.0,
            ..p
        };
        assert!(fast.check().unwrap_err().contains("0.45"));
    }
}
