//! Angular-synchronous averaging (ASA): the signal resampled on a uniform grid of the target
//! shaft's angle and averaged over whole target revolutions (paper section 2.2, end).
//!
//! The target's angle is the encoder shaft's angle times the kinematic ratio (target
//! revolutions per encoder revolution, any positive real). Revolutions start where the target
//! angle is a multiple of 2π from the encoder's zero. For every grid angle the fractional
//! sample position is found by inverting the sampled angle linearly between neighbouring
//! samples (the angle is smooth on a sample's scale), and the signal is read there with a
//! band-limited (Kaiser-windowed sinc) interpolator, flat to 0.35 fs ([`super::interpolation`]).
//!
//! Aliasing: the grid is never coarser than the time sampling. Internally each revolution gets
//! `N_hi` = the next power of two at or above the largest number of time samples in one target
//! revolution (and at least the requested N). If the requested N is smaller, the average is
//! then reduced to N points by truncating its order spectrum, an ideal low-pass at N/2 orders.

use std::f64::consts::TAU;
use std::sync::atomic::{AtomicBool, Ordering};

use super::encoder::AngleTrack;
use super::fft;
use super::interpolation::SincInterpolator;

/// An angular-synchronous average of one or more channels.
#[derive(Debug, Clone, PartialEq)]
pub struct SynchronousAverage {
    /// One average per channel, `samples_per_rev` points each, one target revolution.
    pub averages: Vec<Vec<f64>>,
    /// Points per target revolution (N).
    pub samples_per_rev: usize,
    /// Whole target revolutions averaged.
    pub revolutions: usize,
    /// Fractional sample position of the first averaged revolution's start.
    pub start_sample: f64,
    /// Fractional sample position of the last averaged revolution's end.
    pub end_sample: f64,
    /// Mean duration of one target revolution (samples).
    pub mean_period_samples: f64,
    /// Shortest target revolution (samples).
    pub min_period_samples: f64,
    /// Longest target revolution (samples).
    pub max_period_samples: f64,
}

/// Why no average can be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AsaError {
    /// The record spans fewer than two whole target revolutions.
    #[error("the encoder's span holds only {revolutions:.2} revolutions of the target shaft; at least 2 whole revolutions are needed (record longer, or a faster target)")]
    TooFewRevolutions {
        /// Revolutions available (fractional).
        revolutions: f64,
    },
    /// Invalid request.
    #[error("{0}")]
    BadParameter(String),
    /// Cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
}

/// Shortest mean target revolution (in samples) that can be averaged.
pub const MIN_PERIOD_SAMPLES: f64 = 4.0;

/// Largest grid the average may use per revolution (2^22 points).
pub const MAX_SAMPLES_PER_REV: usize = 1 << 22;

/// Averages `channels` (all sampled with the track's record) over whole revolutions of the
/// target shaft. `ratio` is target revolutions per encoder-shaft revolution; `samples_per_rev`
/// (a power of two) fixes N, `None` picks the next power of two above the largest revolution
/// length in samples. `cancelled` is polled once per revolution.
pub fn synchronous_average(
    channels: &[&[f64]],
    track: &AngleTrack,
    ratio: f64,
    samples_per_rev: Option<usize>,
    cancelled: &dyn Fn() -> bool,
) -> Result<SynchronousAverage, AsaError> {
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(AsaError::BadParameter(format!(
            "the kinematic ratio must be positive, got {ratio}"
        )));
    }
    if let Some(n) = samples_per_rev {
        if !n.is_power_of_two() || !(8..=MAX_SAMPLES_PER_REV).contains(&n) {
            return Err(AsaError::BadParameter(format!(
                "samples_per_rev must be a power of two between 8 and {MAX_SAMPLES_PER_REV}, got {n}"
            )));
        }
    }
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let first = track.first;
    let end = track.end().min(len);
    if channels.is_empty() || end < first + 4 {
        return Err(AsaError::TooFewRevolutions { revolutions: 0.0 });
    }
    let theta = |i: usize| ratio * track.angle[i - first];
    let th_first = theta(first);
    let th_last = theta(end - 1);
    let phi0 = (th_first / TAU).ceil() * TAU;
    let available = (th_last - th_first) / TAU;
    let revs = ((th_last - phi0) / TAU).floor();
    if revs.is_nan() || revs < 2.0 {
        return Err(AsaError::TooFewRevolutions {
            revolutions: available.max(0.0),
        });
    }
    let revs = revs as usize;

    // Sample positions of the revolution boundaries, and where the search for each one's
    // first grid point starts.
    let mut cursor = first;
    let mut starts = Vec::with_capacity(revs + 1);
    let mut locate = |phi: f64| -> f64 {
        while cursor + 2 < end && theta(cursor + 1) <= phi {
            cursor += 1;
        }
        starts.push(cursor);
        let (a, b) = (theta(cursor), theta(cursor + 1));
        if b > a {
            cursor as f64 + ((phi - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            cursor as f64
        }
    };
    let bounds: Vec<f64> = (0..=revs).map(|r| locate(phi0 + TAU * r as f64)).collect();
    let spans: Vec<f64> = bounds.windows(2).map(|w| w[1] - w[0]).collect();
    let max_span = spans.iter().copied().fold(0.0, f64::max);
    let min_span = spans.iter().copied().fold(f64::INFINITY, f64::min);
    let mean_span = (bounds[revs] - bounds[0]) / revs as f64;
    if mean_span < MIN_PERIOD_SAMPLES {
        return Err(AsaError::BadParameter(format!(
            "one target revolution lasts only {mean_span:.2} samples on average; at least {MIN_PERIOD_SAMPLES} are needed (check the encoder's ppr and units, or average a slower shaft)"
        )));
    }
    let native = (max_span.ceil() as usize).max(8).next_power_of_two();
    if native > MAX_SAMPLES_PER_REV {
        return Err(AsaError::BadParameter(format!(
            "one target revolution lasts up to {max_span:.0} samples, more than the {MAX_SAMPLES_PER_REV}-point limit of the average; choose a faster target shaft"
        )));
    }
    let n_out = samples_per_rev.unwrap_or(native);
    let n_hi = native.max(n_out);

    let grid = Grid {
        channels,
        angle: &track.angle,
        first,
        end,
        ratio,
        phi0,
        n_hi,
        starts: &starts,
    };
    let sums = grid.sum_revolutions(revs, cancelled)?;
    let scale = 1.0 / revs as f64;
    let averages = sums
        .into_iter()
        .map(|mut s| {
            s.iter_mut().for_each(|v| *v *= scale);
            if n_out < n_hi {
                reduce(&s, n_out)
            } else {
                s
            }
        })
        .collect();
    Ok(SynchronousAverage {
        averages,
        samples_per_rev: n_out,
        revolutions: revs,
        start_sample: bounds[0],
        end_sample: bounds[revs],
        mean_period_samples: mean_span,
        min_period_samples: min_span,
        max_period_samples: max_span,
    })
}

/// Revolutions summed as one chunk: the chunks' sums are added in chunk order, so the average
/// does not depend on how many threads sum them.
const REVOLUTIONS_PER_CHUNK: usize = 64;

/// The uniform angle grid of the average over a record, and what reading the record on it
/// needs.
struct Grid<'a> {
    channels: &'a [&'a [f64]],
    /// The encoder shaft's angle at samples `first..end`.
    angle: &'a [f64],
    first: usize,
    end: usize,
    /// Target revolutions per encoder revolution.
    ratio: f64,
    /// Target angle of the first revolution's start.
    phi0: f64,
    /// Grid points per revolution.
    n_hi: usize,
    /// For each revolution, the sample at or before its start.
    starts: &'a [usize],
}

impl Grid<'_> {
    fn theta(&self, i: usize) -> f64 {
        self.ratio * self.angle[i - self.first]
    }

    /// Per channel, the sum over revolutions `0..revs` of the record read on the grid, in
    /// chunks of [`REVOLUTIONS_PER_CHUNK`] shared between two threads. `cancelled` is
    /// polled (on this thread) once per revolution.
    fn sum_revolutions(
        &self,
        revs: usize,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<Vec<Vec<f64>>, AsaError> {
        let chunks: Vec<std::ops::Range<usize>> = (0..revs.div_ceil(REVOLUTIONS_PER_CHUNK))
            .map(|c| c * REVOLUTIONS_PER_CHUNK..((c + 1) * REVOLUTIONS_PER_CHUNK).min(revs))
            .collect();
        let stop = AtomicBool::new(false);
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(2));
        // The other thread takes the first half of the chunks, this one the rest.
        let split = if threads > 1 { chunks.len() / 2 } else { 0 };
        let (theirs, mine) = chunks.split_at(split);
        let sum_chunks = |chunks: &[std::ops::Range<usize>], poll: &dyn Fn() -> bool| {
            chunks
                .iter()
                .map(|c| self.sum_chunk(c.clone(), poll))
                .collect::<Option<Vec<_>>>()
        };
        let (other, own) = std::thread::scope(|scope| {
            let other = scope.spawn(|| sum_chunks(theirs, &|| stop.load(Ordering::Relaxed)));
            let own = sum_chunks(mine, &|| {
                let c = cancelled();
                if c {
                    stop.store(true, Ordering::Relaxed);
                }
                c
            });
            if own.is_none() {
                stop.store(true, Ordering::Relaxed);
            }
            (other.join().ok().flatten(), own)
        });
        let (Some(other), Some(own)) = (other, own) else {
            return Err(AsaError::Cancelled);
        };
        let mut sums = vec![vec![0.0; self.n_hi]; self.channels.len()];
        for chunk in other.iter().chain(&own) {
            for (sum, part) in sums.iter_mut().zip(chunk) {
                sum.iter_mut().zip(part).for_each(|(s, p)| *s += p);
            }
        }
        Ok(sums)
    }

    /// Per channel, the sum over the revolutions `revs` of the record read on the grid;
    /// `None` when `stop` says so (polled once per revolution).
    fn sum_chunk(
        &self,
        revs: std::ops::Range<usize>,
        stop: &dyn Fn() -> bool,
    ) -> Option<Vec<Vec<f64>>> {
        let interp = SincInterpolator::shared();
        let n_hi = self.n_hi;
        let mut sums = vec![vec![0.0; n_hi]; self.channels.len()];
        let end = self.end;
        let mut cursor = *self.starts.get(revs.start)?;
        for r in revs {
            if stop() {
                return None;
            }
            let base = self.phi0 + TAU * r as f64;
            for k in 0..n_hi {
                let phi = base + TAU * k as f64 / n_hi as f64;
                while cursor + 2 < end && self.theta(cursor + 1) <= phi {
                    cursor += 1;
                }
                let (a, b) = (self.theta(cursor), self.theta(cursor + 1));
                let frac = if b > a {
                    ((phi - a) / (b - a)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                for (sum, x) in sums.iter_mut().zip(self.channels) {
                    sum[k] += interp.at(x, cursor, frac);
                }
            }
        }
        Some(sums)
    }
}

/// Reduces a one-revolution signal to `n` points by keeping orders below n/2.
fn reduce(x: &[f64], n: usize) -> Vec<f64> {
    let bins = fft::forward(x);
    let scale = n as f64 / x.len() as f64;
    let mut out: Vec<_> = bins[..n / 2 + 1].iter().map(|c| c * scale).collect();
    out[n / 2] = realfft::num_complex::Complex::new(0.0, 0.0);
    fft::inverse(&out, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::encoder::{angle_track, EncoderInput};

    fn never() -> bool {
        false
    }

    fn correlation(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for (x, y) in a.iter().zip(b) {
            ab += (x - ma) * (y - mb);
            aa += (x - ma) * (x - ma);
            bb += (y - mb) * (y - mb);
        }
        ab / (aa * bb).sqrt()
    }

    /// A waveform periodic in shaft angle: shaft orders and a mesh at order 24 with a
    /// once-per-revolution impulse.
    fn waveform(th: f64) -> f64 {
        (th).sin()
            + 0.7 * (24.0 * th).cos()
            + 0.2 * (48.0 * th + 0.3).sin()
            + 1.5 * (-((th.rem_euclid(TAU) - 2.0) / 0.05).powi(2)).exp()
    }

    #[test]
    fn recovers_angle_periodic_waveform_under_speed_fluctuation_with_60_pulse_encoder() {
        // Shaft at 10 Hz ± 10 % (1.3 Hz modulation), fs = 10 kHz, 60 pulses per revolution.
        let fs = 10_000.0;
        let n = 200_000;
        let f0 = 10.0;
        let angle =
            |t: f64| TAU * f0 * t + TAU * f0 * 0.1 / (TAU * 1.3) * (1.0 - (TAU * 1.3 * t).cos());
        let x: Vec<f64> = (0..n).map(|i| waveform(angle(i as f64 / fs))).collect();
        let pulses: Vec<f64> = (0..n)
            .map(|i| {
                let a = angle(i as f64 / fs) / TAU * 60.0;
                if a.fract() < 0.5 {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let track = angle_track(
            EncoderInput::PulseWaveform {
                samples: &pulses,
                ppr: 60,
            },
            n,
        )
        .unwrap();
        let avg = synchronous_average(&[&x], &track, 1.0, Some(1024), &never).unwrap();
        assert!(avg.revolutions >= 190, "{}", avg.revolutions);
        // The encoder's zero is its first rising edge: the square wave starts high, so that
        // is the second pulse, at shaft angle 2π/60.
        let truth: Vec<f64> = (0..1024)
            .map(|k| waveform(TAU * k as f64 / 1024.0 + TAU / 60.0))
            .collect();
        let c = correlation(&avg.averages[0], &truth);
        assert!(c > 0.999, "correlation {c}");
        // Without the encoder (constant nominal speed) the same record smears out.
        let naive = angle_track(EncoderInput::Period(fs / f0), n).unwrap();
        let smeared = synchronous_average(&[&x], &naive, 1.0, Some(1024), &never).unwrap();
        assert!(correlation(&smeared.averages[0], &truth) < 0.9);
        assert!(avg.min_period_samples < 950.0 && avg.max_period_samples > 1050.0);
    }

    #[test]
    fn non_integer_ratio_and_order_reduction() {
        // Encoder on the sun, target = carrier (13/75 rev per sun rev): a carrier-periodic
        // signal sampled 64 times per sun revolution.
        let ratio = 13.0 / 75.0;
        let per_sun_rev = 64.0;
        let n = 64 * 75 * 3 + 10;
        let sun = |i: usize| TAU * i as f64 / per_sun_rev;
        let x: Vec<f64> = (0..n)
            .map(|i| (3.0 * ratio * sun(i)).cos() + 0.1 * (62.0 * ratio * sun(i)).sin())
            .collect();
        let track = angle_track(
            EncoderInput::AngleSamples(&(0..n).map(sun).collect::<Vec<_>>()),
            n,
        )
        .unwrap();
        let avg = synchronous_average(&[&x], &track, ratio, Some(128), &never).unwrap();
        assert_eq!(avg.revolutions, 39);
        assert_eq!(avg.samples_per_rev, 128);
        for (k, v) in avg.averages[0].iter().enumerate() {
            let th = TAU * k as f64 / 128.0;
            let expect = (3.0 * th).cos() + 0.1 * (62.0 * th).sin();
            assert!((v - expect).abs() < 2e-3, "{k}: {v} vs {expect}");
        }
        // Reducing to 64 points drops order 62 (above 32) and keeps order 3 exactly.
        let small = synchronous_average(&[&x], &track, ratio, Some(64), &never).unwrap();
        for (k, v) in small.averages[0].iter().enumerate() {
            let expect = (3.0 * TAU * k as f64 / 64.0).cos();
            assert!((v - expect).abs() < 2e-3);
        }
    }

    #[test]
    fn too_short_and_bad_parameters() {
        let x = vec![0.0; 180];
        let track = angle_track(EncoderInput::Period(100.0), 180).unwrap();
        assert!(matches!(
            synchronous_average(&[&x], &track, 1.0, None, &never),
            Err(AsaError::TooFewRevolutions { .. })
        ));
        let x = vec![0.0; 250];
        let track = angle_track(EncoderInput::Period(100.0), 250).unwrap();
        assert!(synchronous_average(&[&x], &track, 1.0, None, &never).is_ok());
        assert!(synchronous_average(&[&x], &track, 1.0, Some(100), &never).is_err());
        assert!(synchronous_average(&[&x], &track, -1.0, None, &never).is_err());
        let x = vec![0.0; 1000];
        let track = angle_track(EncoderInput::Period(100.0), 1000).unwrap();
        assert_eq!(
            synchronous_average(&[&x], &track, 1.0, None, &|| true),
            Err(AsaError::Cancelled)
        );
    }
}
