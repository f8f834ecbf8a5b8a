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
//! Band SNR: the band's power over the power the noise floor would put in the band, the floor
//! being the median bin power within four half-widths of the line divided by ln 2 (the median
//! of an exponentially distributed power is ln 2 times its mean); robust to the line's
//! sidebands, which hold few bins.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// The angle error one line gives.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePhase {
    /// e(α) (rad of the shaft) at every grid point, mean zero.
    pub error: Vec<f64>,
    /// The band's SNR (linear power ratio, ≥ 0).
    pub snr: f64,
}

/// Demodulates the line of order `order` in `y` (an angle-domain signal of `per_rev` points
/// per revolution) in the band `order ± half_width`. `None` when the band does not fit in the
/// signal's order range or the signal is too short to resolve it.
pub fn demodulate(y: &[f64], per_rev: usize, order: f64, half_width: f64) -> Option<LinePhase> {
    let m = per_rev as f64;
    let cycles = (y.len() as f64 * order / m).floor();
    let n = (cycles * m / order).round() as usize;
    let n = n.min(y.len());
    let bin = |o: f64| o * n as f64 / m;
    let (k1, k2) = (
        bin(order - half_width).ceil() as usize,
        bin(order + half_width).floor() as usize,
    );
    if n < 16 || k1 < 1 || k2 + 1 >= n / 2 || k2 < k1 + 2 {
        return None;
    }
    let mut planner = FftPlanner::<f64>::new();
    let mut spec: Vec<Complex<f64>> = y[..n].iter().map(|&v| Complex::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut spec);
    let snr = band_snr(&spec, bin(order), k1, k2, n);
    let centre = bin(order);
    let half = bin(order + half_width) - centre;
    let mut band = vec![Complex::new(0.0, 0.0); n];
    for (k, slot) in band.iter_mut().enumerate().take(k2 + 1).skip(k1) {
        let r = ((k as f64 - centre).abs() / half).min(1.0);
        let w = if r <= 0.5 {
            1.0
        } else {
            0.5 + 0.5 * (std::f64::consts::PI * (r - 0.5) / 0.5).cos()
        };
        *slot = spec[k] * (2.0 * w / n as f64);
    }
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
    let last = error.last().copied().unwrap_or(0.0);
    error.resize(y.len(), last);
    let mean = error.iter().sum::<f64>() / error.len() as f64;
    error.iter_mut().for_each(|e| *e -= mean);
    Some(LinePhase { error, snr })
}

/// The band's SNR (see the module's docs).
fn band_snr(spec: &[Complex<f64>], centre: f64, k1: usize, k2: usize, n: usize) -> f64 {
    let reach = 4.0 * (k2 - k1) as f64 / 2.0;
    let lo = ((centre - reach).floor() as usize).max(1);
    let hi = ((centre + reach).ceil() as usize).min(n / 2 - 1);
    let mut around: Vec<f64> = spec[lo..=hi].iter().map(|c| c.norm_sqr()).collect();
    around.sort_by(f64::total_cmp);
    let floor = around[around.len() / 2] / std::f64::consts::LN_2;
    let count = (k2 - k1 + 1) as f64;
    let power: f64 = spec[k1..=k2].iter().map(|c| c.norm_sqr()).sum();
    if floor <= 0.0 {
        return if power > 0.0 { f64::INFINITY } else { 0.0 };
    }
    ((power - count * floor) / (count * floor)).max(0.0)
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
