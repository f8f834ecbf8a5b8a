//! The iteration that turns the ridge's first speed profile into the shaft's angle, and the
//! quality figures of the result (Bonnardot et al. 2005, section 3.3: iterate the
//! demodulation on the resampled signal; Combet & Gelman 2007: combine the harmonics).
//!
//! Stage 1 demodulates the tracked order alone in [`TrackParams::first_band`]; stage 2 in
//! [`TrackParams::final_band`] with up to [`HARMONICS`] harmonics of it, each channel's and
//! each harmonic's angle error weighted by its inverse variance, (h·o)²·SNR (the phase noise
//! of a line is about 1/√(2·SNR) rad, its angle noise that over its order). Each iteration
//! resamples the record on the current angle θ̂, measures the error e(α) and sets
//! θ̂(n) ← θ̂(n) + e(θ̂(n)). A stage ends when the RMS correction of the tracked order's phase
//! falls below [`CONVERGED_CYCLES`], or after [`MAX_ITERATIONS`].
//!
//! Quality figures:
//! - band SNR: the tracked order's, in the best channel, in the final band;
//! - phase jitter (rad RMS of the tracked order): the weighted spread of the estimates
//!   combined in the last iteration about their combination (noise and any modulation they
//!   do not share); with a single estimate, 1/√(2·SNR).
//!
//! The ends: the final band-pass of half-width B orders responds over about 1/(2B)
//! revolutions, so within that of either end of the record the phase it gives is pulled by
//! the missing data (on the simulator's coupled b1g0 record, B = 0.087 orders: the speed of
//! the first and last 0.4 s off by up to 0.4 % where the middle agrees with the true angle to
//! 10⁻⁵). A high order k of the average smears by k times the angle error, so the angle is
//! trusted only on [`TrackedAngle::reliable`], the record less [`settling_samples`] at each
//! end.

use std::f64::consts::TAU;

use super::angle_domain::{at_samples, resample};
use super::demodulation::{Demodulator, LinePhase};
use super::failure::TrackFailure;
use super::params::{
    TrackParams, CONVERGED_CYCLES, DIVERGED_CYCLES, HARMONICS, MAX_ITERATIONS, MIN_BAND_SNR_DB,
};
use super::ridge::{find_ridge, Ridge};

/// A tracked angle and how good it is.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedAngle {
    /// The shaft's angle (rad) at every sample of the record, increasing, 0 at sample 0.
    pub angle: Vec<f64>,
    /// The samples whose angle the final band-pass has settled on (the record less
    /// [`settling_samples`] at each end): the span an average may use.
    pub reliable: std::ops::Range<usize>,
    /// The tracked order's band SNR (dB) in the final band.
    pub band_snr_db: f64,
    /// Residual phase jitter of the tracked order (rad RMS).
    pub jitter_rad: f64,
    /// The ridge's median height over the band's floor (dB).
    pub line_db: f64,
    /// Iterations run (both stages).
    pub iterations: usize,
    /// Estimates (channel × harmonic) combined in the last iteration.
    pub estimates: usize,
    /// The shaft's speed (cycles per sample), each value the mean over one nominal revolution
    /// centred on the sample position it is paired with; at most 512 points.
    pub speed: Vec<(f64, f64)>,
}

/// Points of the speed profile.
const SPEED_POINTS: usize = 512;

/// Tracks the angle of the shaft whose order `p.order` is a line of `channels` (see the
/// module's docs).
pub fn track_angle(channels: &[&[f64]], p: &TrackParams) -> Result<TrackedAngle, TrackFailure> {
    p.check().map_err(TrackFailure::BadParameter)?;
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let ridge = find_ridge(channels, p)?;
    let mut angle = angle_from_ridge(&ridge, len, p.order);
    let per_rev = (p.nominal_period.round() as usize).max(16);
    let mut iterations = 0;
    let mut last = Iteration::default();
    for (band, harmonics) in [(p.first_band(), 1), (p.final_band(), HARMONICS)] {
        let demod = Demodulator::new(per_rev, band);
        for _ in 0..MAX_ITERATIONS {
            last = iterate(channels, &mut angle, per_rev, p, &demod, band, harmonics);
            iterations += 1;
            if last.correction_cycles < CONVERGED_CYCLES {
                break;
            }
        }
    }
    let band_snr_db = 10.0 * last.best_snr.max(1e-3).log10();
    if band_snr_db < MIN_BAND_SNR_DB {
        return Err(TrackFailure::TooLittleSnr {
            snr_db: band_snr_db,
            threshold_db: MIN_BAND_SNR_DB,
        });
    }
    let increasing = angle.windows(2).all(|w| w[1] > w[0]);
    if !(last.correction_cycles <= DIVERGED_CYCLES && increasing) {
        return Err(TrackFailure::Diverged {
            cycles: if increasing {
                last.correction_cycles
            } else {
                f64::INFINITY
            },
            iterations,
        });
    }
    let origin = angle.first().copied().unwrap_or(0.0);
    angle.iter_mut().for_each(|a| *a -= origin);
    let margin = settling_samples(p, len);
    let reliable = margin..len - margin;
    let speed = speed_profile(&angle[reliable.clone()], p.nominal_period)
        .into_iter()
        .map(|(n, v)| (n + margin as f64, v))
        .collect();
    Ok(TrackedAngle {
        angle,
        reliable,
        band_snr_db,
        jitter_rad: last.jitter_rad,
        line_db: ridge.line_db,
        iterations,
        estimates: last.estimates,
        speed,
    })
}

/// Samples at each end of a record of `len` samples where the final band-pass of `p` has
/// not settled: 1/(2B) nominal revolutions for a half-width of B orders (see the module's
/// docs), at most a quarter of the record so that its centre half always remains.
pub fn settling_samples(p: &TrackParams, len: usize) -> usize {
    let revolutions = 0.5 / p.final_band();
    let samples = (revolutions * p.nominal_period).ceil();
    if samples.is_finite() && samples >= 0.0 {
        (samples as usize).min(len / 4)
    } else {
        len / 4
    }
}

/// What one iteration measured.
#[derive(Debug, Clone, Default)]
struct Iteration {
    correction_cycles: f64,
    best_snr: f64,
    jitter_rad: f64,
    estimates: usize,
}

/// One iteration: resample, demodulate the harmonics of every channel, combine their errors
/// and correct `angle`.
fn iterate(
    channels: &[&[f64]],
    angle: &mut [f64],
    per_rev: usize,
    p: &TrackParams,
    demod: &Demodulator,
    band: f64,
    harmonics: usize,
) -> Iteration {
    let domain = resample(channels, angle, per_rev);
    let top = 0.4 * per_rev as f64;
    let mut found: Vec<(f64, LinePhase)> = Vec::new();
    let mut best_snr = 0.0f64;
    for y in &domain.values {
        for h in 1..=harmonics {
            let order = p.order * h as f64;
            if order + band > top {
                break;
            }
            let Some(line) = demod.line(y, order) else {
                continue;
            };
            if h == 1 {
                best_snr = best_snr.max(line.snr);
            }
            // Harmonics join only above the SNR threshold; the tracked order always does.
            if h == 1 || 10.0 * line.snr.max(1e-12).log10() >= MIN_BAND_SNR_DB {
                found.push((order * order * line.snr.max(1e-12), line));
            }
        }
    }
    let total: f64 = found.iter().map(|(w, _)| w).sum();
    if found.is_empty() || total.is_nan() || total <= 0.0 {
        return Iteration {
            correction_cycles: f64::INFINITY,
            ..Iteration::default()
        };
    }
    let points = found[0].1.error.len();
    let combined: Vec<f64> = (0..points)
        .map(|j| found.iter().map(|(w, l)| w * l.error[j]).sum::<f64>() / total)
        .collect();
    let jitter_rad = if found.len() > 1 {
        let spread: f64 = found
            .iter()
            .map(|(w, l)| {
                w * l
                    .error
                    .iter()
                    .zip(&combined)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    / points as f64
            })
            .sum::<f64>()
            / total;
        p.order * spread.sqrt()
    } else {
        1.0 / (2.0 * best_snr.max(1e-12)).sqrt()
    };
    let rms = (combined.iter().map(|e| e * e).sum::<f64>() / points as f64).sqrt();
    let correction = at_samples(&combined, domain.start, per_rev, angle);
    for (a, c) in angle.iter_mut().zip(&correction) {
        *a += c;
    }
    Iteration {
        correction_cycles: p.order * rms / TAU,
        best_snr,
        jitter_rad,
        estimates: found.len(),
    }
}

/// The angle (rad) at every sample from the ridge: the shaft's frequency (the ridge's over
/// the order) linear between frame centres, constant beyond, integrated by the trapezoidal
/// rule.
fn angle_from_ridge(ridge: &Ridge, len: usize, order: f64) -> Vec<f64> {
    let c = &ridge.centres;
    let f = &ridge.frequency;
    let mut j = 0usize;
    let shaft = |n: f64, j: &mut usize| -> f64 {
        while *j + 2 < c.len() && c[*j + 1] <= n {
            *j += 1;
        }
        if n <= c[0] {
            return f[0] / order;
        }
        if n >= c[c.len() - 1] {
            return f[f.len() - 1] / order;
        }
        let r = (n - c[*j]) / (c[*j + 1] - c[*j]);
        (f[*j] * (1.0 - r) + f[*j + 1] * r) / order
    };
    let mut angle = Vec::with_capacity(len);
    let mut acc = 0.0;
    let mut prev = shaft(0.0, &mut j);
    for n in 0..len {
        let now = shaft(n as f64, &mut j);
        if n > 0 {
            acc += TAU * 0.5 * (prev + now);
        }
        prev = now;
        angle.push(acc);
    }
    angle
}

/// The speed (cycles per sample) at up to [`SPEED_POINTS`] positions: the angle's advance
/// over one nominal revolution centred there.
fn speed_profile(angle: &[f64], nominal_period: f64) -> Vec<(f64, f64)> {
    let half = ((nominal_period / 2.0).round() as usize).max(1);
    if angle.len() <= 2 * half + 1 {
        return Vec::new();
    }
    let span = angle.len() - 2 * half - 1;
    let points = SPEED_POINTS.min(span + 1);
    (0..points)
        .map(|k| {
            let n = half + (k * span) / (points - 1).max(1);
            let v = (angle[n + half] - angle[n - half]) / (TAU * 2.0 * half as f64);
            (n as f64, v)
        })
        .collect()
}
