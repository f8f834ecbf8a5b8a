//! The constant period of a steady record refined on the quantity the synchronous average
//! exists to keep: its own energy.
//!
//! Whatever estimated the period before (successive revolutions' likeness, the mesh's lines),
//! a period off by δ samples shifts order k of the average by k·R·δ/P cycles over R averaged
//! revolutions of P samples, and the average keeps |sinc| of that share of it; the high
//! orders where a fault's impulses live go first. Here the period maximises the synchronous
//! energy E(P) = Σ_channels var(average over P), the variance of the average formed exactly as
//! the analysis forms it ([`synchronous_average`]), searched around the estimate.
//!
//! E is not unimodal: content at frequency f (cycles per sample) slips by f·L·δ/P cycles over
//! the L samples used, so each component's share has a main lobe of first null δ = P/(f·L) and
//! sidelobes beyond, and a record with content up to the Nyquist frequency has main lobes as
//! narrow as ±2P/L samples (±0.05 samples on the real rig's records, 41 revolutions). A bare
//! golden section could stop on a sidelobe, so a scan at steps of P/L samples (at least four
//! points across the narrowest main lobe) finds the best lobe, and a golden section within ±one
//! step of the best scan point locates its top.
//!
//! The bracket is ±1 sample for records of up to [`BRACKET_REVOLUTIONS`] revolutions, and
//! ±[`BRACKET_REVOLUTIONS`]·P/L samples for longer ones. Why: the estimates before it are good
//! to a fraction of a sample on records of some 40 revolutions (the worst seen, on the real
//! rig's high-load records, was 0.74 samples from the best period), and their error falls as
//! the record grows (the autocorrelation is sharpened at multiples of the period up to half
//! the record); the bracket holds that with a margin while staying far inside the estimate's
//! own search (±5 % of the period by default), so the refinement cannot move to another
//! candidate such as a whole number of mesh periods a few per cent away. The scan then takes
//! at most 2·[`BRACKET_REVOLUTIONS`] + 1 averages.

use super::asa::{synchronous_average, AsaError};
use super::encoder::AngleTrack;
use super::golden_section;

/// Largest half-width of the search around the estimate (samples).
pub const BRACKET_SAMPLES: f64 = 1.0;

/// Revolutions of the used span above which the bracket narrows as P/L (see the module's
/// docs).
pub const BRACKET_REVOLUTIONS: f64 = 40.0;

/// Tolerance of the golden section (samples; a hundredth of a step for long records).
const TOLERANCE_SAMPLES: f64 = 1e-3;

/// Samples used: the centre of longer records (26 s at 20 kHz), to bound the cost of the
/// some 80 averages the search forms.
pub const MAX_SAMPLES: usize = 1 << 19;

/// A refined period and what it gained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// The refined period (samples per revolution of the encoder shaft).
    pub period_samples: f64,
    /// The estimate it started from.
    pub start_samples: f64,
    /// Synchronous RMS (√E) at the start.
    pub rms_start: f64,
    /// Synchronous RMS at the refined period.
    pub rms_refined: f64,
}

impl Refinement {
    /// The synchronous RMS gained, percent of the start's.
    pub fn gain_percent(&self) -> f64 {
        if self.rms_start > 0.0 {
            100.0 * (self.rms_refined / self.rms_start - 1.0)
        } else {
            0.0
        }
    }
}

/// The synchronous energy of `channels` averaged over a constant encoder-shaft period of
/// `period` samples, `ratio` target revolutions per encoder revolution, as the analysis's
/// average with `samples_per_rev`.
pub fn synchronous_energy(
    channels: &[&[f64]],
    period: f64,
    ratio: f64,
    samples_per_rev: Option<usize>,
) -> Result<f64, AsaError> {
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let track = AngleTrack {
        angle: (0..len)
            .map(|n| std::f64::consts::TAU * n as f64 / period)
            .collect(),
        first: 0,
        pulses: 0,
        warnings: Vec::new(),
    };
    let avg = synchronous_average(channels, &track, ratio, samples_per_rev, &|| false)?;
    Ok(avg
        .averages
        .iter()
        .map(|a| {
            let mean = a.iter().sum::<f64>() / a.len() as f64;
            a.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / a.len() as f64
        })
        .sum())
}

/// Refines `start` (samples per encoder-shaft revolution) to the period of largest
/// synchronous energy (see the module's docs). `cancelled` is polled between averages.
pub fn refine_period(
    channels: &[&[f64]],
    start: f64,
    ratio: f64,
    samples_per_rev: Option<usize>,
    cancelled: &dyn Fn() -> bool,
) -> Result<Refinement, AsaError> {
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let used = len.min(MAX_SAMPLES);
    let offset = (len - used) / 2;
    let centre: Vec<&[f64]> = channels.iter().map(|c| &c[offset..offset + used]).collect();
    let energy = |p: f64| synchronous_energy(&centre, p, ratio, samples_per_rev);
    let e_start = energy(start)?;
    let step = start / used as f64;
    let bracket = BRACKET_SAMPLES.min(BRACKET_REVOLUTIONS * step);
    let steps = (bracket / step).ceil() as i64;
    let (mut best, mut e_best) = (start, e_start);
    for k in -steps..=steps {
        if cancelled() {
            return Err(AsaError::Cancelled);
        }
        let p = start + k as f64 * step;
        let e = if k == 0 { e_start } else { energy(p)? };
        if e > e_best {
            (best, e_best) = (p, e);
        }
    }
    let top = golden_section::maximise(
        |p| energy(p).unwrap_or(f64::NEG_INFINITY),
        best - step,
        best + step,
        TOLERANCE_SAMPLES.min(0.01 * step),
    );
    let e_top = energy(top)?;
    let (period, e_final) = if e_top >= e_best {
        (top, e_top)
    } else {
        (best, e_best)
    };
    Ok(Refinement {
        period_samples: period,
        start_samples: start,
        rms_start: e_start.sqrt(),
        rms_refined: e_final.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn finds_the_period_of_a_periodic_record_from_half_a_sample_off() {
        // Orders 3, 17 and 40 of a 500.3-sample period, 60 revolutions.
        let period = 500.3;
        let x: Vec<f64> = (0..30_000)
            .map(|n| {
                let a = TAU * n as f64 / period;
                (3.0 * a).sin() + 0.5 * (17.0 * a + 1.0).cos() + 0.3 * (40.0 * a).sin()
            })
            .collect();
        let r = refine_period(&[&x], period + 0.5, 1.0, None, &|| false).unwrap();
        assert!((r.period_samples - period).abs() < 0.01, "{r:?}");
        assert!(
            r.gain_percent() > 0.0 && r.rms_refined > r.rms_start,
            "{r:?}"
        );
        // Cancellation is honoured.
        assert!(matches!(
            refine_period(&[&x], period, 1.0, None, &|| true),
            Err(AsaError::Cancelled)
        ));
    }
}
