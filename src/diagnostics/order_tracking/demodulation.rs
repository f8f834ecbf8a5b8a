//! Phase demodulation of one line in the angle domain (Bonnardot et al. 2005, section 3.2;
//! Combet & Gelman 2007, section 2.2): band-pass around the line's order, analytic signal by
//! FFT (the band's positive orders only, doubled), unwrapped phase.
//!
//! On the grid of an angle estimate θ̂, a line of order o of the true angle θ reads
//! A cos(o·θ(α) + φ) = A cos(o·α + o·e(α) + φ) with e = θ − θ̂ the estimate's error, so the
//! unwrapped phase ψ(α) gives e(α) = (ψ(α) − o·α − φ)/o, known up to the constant φ (taken as
//! the mean: the angle's origin is arbitrary without an encoder).
//!
//! The FFT spans a whole number of the line's cycles (the few grid points after it keep the
//! last value), so the line is periodic on it and the circular analytic signal does not jump
//! at the ends. The band's edges are tapered (raised cosine over a quarter of the band on each
//! side) to keep the filter's ringing short.
//!
//! Two ways to the same analytic signal ([`Demodulator`]): at full rate (an FFT of the whole
//! span, forward and back), or, when the band is narrow enough that the FFTs get at least
//! four times shorter, through baseband and a decimation to [`OVERSAMPLING`] points per
//! half-width of the band ([`super::baseband`]): the same bins, the same weights, the phase
//! interpolated back to every point. On the tracker's long records (10 M grid points, 7 500
//! to 30 000 bins of band) the full-rate FFTs were nearly all of the tracker's time and
//! memory.
//!
//! Band SNR: the band's power over the power the noise floor would put in the band, the floor
//! being the median bin power within four half-widths of the line divided by ln 2 (the median
//! of an exponentially distributed power is ln 2 times its mean); robust to the line's
//! sidebands, which hold few bins.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

use super::band::Bins;
use super::baseband::demodulate_baseband;
use super::decimation::LowPass;

/// The angle error one line gives.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePhase {
    /// e(α) (rad of the shaft) at every grid point, mean zero.
    pub error: Vec<f64>,
    /// The band's SNR (linear power ratio, ≥ 0).
    pub snr: f64,
}

/// Low-rate points per half-width of the band, for the fast path: the band sits well inside
/// the low rate's Nyquist range, and the low-pass has room for a short transition (from five
/// half-widths, the SNR's reach of four and a margin, to the low rate less that).
pub const OVERSAMPLING: f64 = 32.0;

/// Half-widths (of the band) kept flat by the fast path's low-pass: the band SNR's reach of
/// four half-widths and one of margin.
const PASS_HALF_WIDTHS: f64 = 5.0;

/// The demodulation of the lines of one band half-width, at one grid density: at full rate,
/// or through baseband and a decimation ([`super::baseband`]) when that makes the FFTs at
/// least four times shorter; both give the same bins' analytic signal.
#[derive(Debug, Clone)]
pub struct Demodulator {
    per_rev: usize,
    half_width: f64,
    low_pass: Option<LowPass>,
}

impl Demodulator {
    /// For signals of `per_rev` points per revolution and bands of `half_width` orders.
    pub fn new(per_rev: usize, half_width: f64) -> Self {
        let unit = half_width / per_rev as f64;
        let low_pass = (half_width > 0.0 && OVERSAMPLING * unit < 0.25).then(|| {
            LowPass::new(
                PASS_HALF_WIDTHS * unit,
                (OVERSAMPLING - PASS_HALF_WIDTHS) * unit,
            )
        });
        Self {
            per_rev,
            half_width,
            low_pass,
        }
    }

    /// The same, always at full rate (the reference the fast path is tested against).
    pub fn full_rate(per_rev: usize, half_width: f64) -> Self {
        Self {
            per_rev,
            half_width,
            low_pass: None,
        }
    }

    /// Demodulates the line of order `order` in `y` (see [`demodulate`]).
    pub fn line(&self, y: &[f64], order: f64) -> Option<LinePhase> {
        let bins = Bins::of(y.len(), self.per_rev, order, self.half_width)?;
        if let (Some(lp), Some(n_low)) = (&self.low_pass, self.low_rate(&bins)) {
            let (error, snr) = demodulate_baseband(y, order, &bins, n_low, lp);
            return Some(finish(error, y.len(), snr));
        }
        Some(demodulate_full_rate(y, self.per_rev, order, &bins))
    }

    /// The low-rate points the fast path would use for `bins`, when it is used.
    pub fn low_rate(&self, bins: &Bins) -> Option<usize> {
        let lp = self.low_pass.as_ref()?;
        let n_low = fft_size((OVERSAMPLING * bins.half).ceil().max(64.0) as usize);
        (4 * n_low <= bins.n && 2 * lp.half() < bins.n).then_some(n_low)
    }
}

/// The least 2^a·3^b·5^c ≥ `n`: a length rustfft transforms fast.
fn fft_size(n: usize) -> usize {
    (n.max(1)..)
        .find(|&k| {
            let mut r = k;
            for p in [2, 3, 5] {
                while r % p == 0 {
                    r /= p;
                }
            }
            r == 1
        })
        .unwrap_or(n)
}

/// Demodulates the line of order `order` in `y` (an angle-domain signal of `per_rev` points
/// per revolution) in the band `order ± half_width`. `None` when the band does not fit in the
/// signal's order range or the signal is too short to resolve it.
pub fn demodulate(y: &[f64], per_rev: usize, order: f64, half_width: f64) -> Option<LinePhase> {
    Demodulator::new(per_rev, half_width).line(y, order)
}

/// The error over the FFT's span extended to `len` points (the last value held) with its
/// mean removed.
fn finish(mut error: Vec<f64>, len: usize, snr: f64) -> LinePhase {
    let last = error.last().copied().unwrap_or(0.0);
    error.resize(len, last);
    let mean = error.iter().sum::<f64>() / error.len() as f64;
    error.iter_mut().for_each(|e| *e -= mean);
    LinePhase { error, snr }
}

/// The full-rate demodulation: the FFT of the whole span, the band's bins, the inverse FFT,
/// the unwrapped phase.
fn demodulate_full_rate(y: &[f64], per_rev: usize, order: f64, bins: &Bins) -> LinePhase {
    let m = per_rev as f64;
    let n = bins.n;
    let mut planner = FftPlanner::<f64>::new();
    let mut spec: Vec<Complex<f64>> = y[..n].iter().map(|&v| Complex::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut spec);
    let snr = bins.snr(|k| spec[k].norm_sqr());
    let mut band = vec![Complex::new(0.0, 0.0); n];
    for k in bins.k1..=bins.k2 {
        band[k] = spec[k] * (2.0 * bins.weight(k) / n as f64);
    }
    drop(spec);
    planner.plan_fft_inverse(n).process(&mut band);
    let mut error = Vec::with_capacity(y.len());
    let mut previous = 0.0;
    let mut unwrap = 0.0;
    for (j, z) in band.iter().enumerate() {
        let raw = z.arg();
        if j > 0 {
            let mut d = raw - previous;
            d -= TAU * (d / TAU).round();
            unwrap += d;
        } else {
            unwrap = raw;
        }
        previous = raw;
        error.push((unwrap - order * TAU * j as f64 / m) / order);
    }
    finish(error, y.len(), snr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn recovers_a_sinusoidal_angle_error() {
        // A line of order 12 whose angle lags by e(α) = 0.01 sin(0.05 α) rad (a slow wobble
        // left by the estimate), in noise.
        let m = 128;
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let e = |a: f64| 0.01 * (0.05 * a).sin();
        let y: Vec<f64> = (0..128 * 200)
            .map(|j| {
                let a = TAU * j as f64 / m as f64;
                (12.0 * (a + e(a)) + 0.3).cos() + 0.05 * (rng.gen::<f64>() - 0.5)
            })
            .collect();
        let p = demodulate(&y, m, 12.0, 0.4).unwrap();
        assert!(p.snr > 100.0, "{}", p.snr);
        // Inside the ends (the band-pass rings over a few revolutions there).
        let mean_e: f64 = (0..y.len())
            .map(|j| e(TAU * j as f64 / m as f64))
            .sum::<f64>()
            / y.len() as f64;
        let worst = (20 * m..180 * m)
            .map(|j| (p.error[j] - (e(TAU * j as f64 / m as f64) - mean_e)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "{worst}");
        // A band beyond the order range is refused.
        assert!(demodulate(&y, m, 63.9, 0.4).is_none());
    }
}
