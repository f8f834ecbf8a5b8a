//! The fast phase demodulation: the same band-pass and analytic signal as the full-rate one
//! ([`super::demodulation`]), computed at a low rate.
//!
//! 1. The line is brought to baseband and decimated to `n_low` points over the FFT's span
//!    ([`super::decimation::to_baseband`]): bin q of their DFT is full-rate bin c + q, where
//!    c is the whole number of the line's cycles over the span.
//! 2. The band SNR and the band-pass (the same bins, the same weights) on that DFT; its
//!    inverse is the analytic signal of the band, brought down by c cycles, at the low-rate
//!    points.
//! 3. Its phase, unwrapped (circularly, as the span is periodic), is read at every full-rate
//!    point by cubic Lagrange interpolation, and c cycles and the perfect angle's phase are
//!    put back: ψ(j) = ψ_low(j·n_low/n) + 2π·c·j/n − o·2π·j/m.
//!
//! The band-passed baseband signal holds only |f| ≤ one half-width (plus the line's offset
//! from bin c, under one bin), and the low rate has [`super::demodulation::OVERSAMPLING`]
//! points per half-width, so the phase moves by at most 2π/32 rad between low-rate points
//! and the cubic's error, of the order of (2π/32)⁴/24·(9/16) ≈ 3·10⁻⁵ of the phase
//! modulation's own amplitude, is far below the phase noise.
//!
//! Cost: the decimation's taps (about ten multiply-adds of three flops per full-rate point),
//! two FFTs of `n_low` points (n/100 to n/1000 on the tracker's records), and one
//! interpolation per full-rate point, against two complex FFTs of n points and an `atan2` per
//! point at full rate.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

use super::band::Bins;
use super::decimation::{to_baseband, LowPass};

/// The angle error (rad of the shaft) at each of the span's `bins.n` points, not yet
/// centred, and the band SNR, of the line of order `order` in `y`, through `n_low` low-rate points and the low-pass `lp`.
pub fn demodulate_baseband(
    y: &[f64],
    order: f64,
    bins: &Bins,
    n_low: usize,
    lp: &LowPass,
) -> (Vec<f64>, f64) {
    let n = bins.n;
    let c = bins.centre.round().max(0.0) as u64;
    let mut z = to_baseband(y, n, c, n_low, lp);
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(n_low).process(&mut z);
    let at = |k: usize| (k as i64 - c as i64).rem_euclid(n_low as i64) as usize;
    let snr = bins.snr(|k| z[at(k)].norm_sqr());
    let mut band = vec![Complex::new(0.0, 0.0); n_low];
    for k in bins.k1..=bins.k2 {
        band[at(k)] = z[at(k)] * bins.weight(k);
    }
    drop(z);
    planner.plan_fft_inverse(n_low).process(&mut band);
    let phase = circular_phase(&band);
    // The residual frequency of the heterodyne against the perfect angle's phase, radians
    // per full-rate point: 2π (c/n − o/m), c − o·n/m being under half a bin.
    let slope = TAU * (c as f64 - bins.centre) / n as f64;
    let scale = n_low as f64 / n as f64;
    let error = (0..n)
        .map(|j| {
            let u = j as f64 * scale;
            let i = (u.floor() as usize).min(n_low - 1);
            let f = u - i as f64;
            (cubic(&phase[i..i + 4], f) + slope * j as f64) / order
        })
        .collect();
    (error, snr)
}

/// The unwrapped phase of the circular signal `v`, extended by one point before its start
/// and two after its end (taken from its other end, unwrapped on), so that a cubic through
/// points i − 1 … i + 2 has them all for every i of the signal: element i + 1 is point i.
fn circular_phase(v: &[Complex<f64>]) -> Vec<f64> {
    let n = v.len();
    let wrap = |d: f64| d - TAU * (d / TAU).round();
    let mut phase = Vec::with_capacity(n + 3);
    let first = v[0].arg();
    phase.push(first + wrap(v[n - 1].arg() - first));
    let mut previous = first;
    let mut unwrapped = first;
    phase.push(first);
    for z in v[1..].iter().chain(&v[..2.min(n)]) {
        let raw = z.arg();
        unwrapped += wrap(raw - previous);
        previous = raw;
        phase.push(unwrapped);
    }
    while phase.len() < n + 3 {
        let last = phase[phase.len() - 1];
        phase.push(last);
    }
    phase
}

/// Cubic Lagrange interpolation through points −1, 0, 1, 2 (`p`), at 0 ≤ f < 1.
fn cubic(p: &[f64], f: f64) -> f64 {
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    let fm1 = f - 1.0;
    let fm2 = f - 2.0;
    let fp1 = f + 1.0;
    -a * f * fm1 * fm2 / 6.0 + b * fp1 * fm1 * fm2 / 2.0 - c * fp1 * f * fm2 / 2.0
        + d * fp1 * f * fm1 / 6.0
}

#[cfg(test)]
mod tests {
    use super::super::angle_domain::resample;
    use super::super::band::Bins;
    use super::super::demodulation::Demodulator;
    use super::super::synthetic::{paper_params, planetary, profiles};
    use super::*;

    /// The 2sf₁-like ripple of the synthetic planetary record (0.3 % at 3 Hz, an angle
    /// excursion of ±0.015 rad) left whole by a constant-speed estimate: the fast path's
    /// angle error equals the full-rate one's and the true one.
    #[test]
    fn matches_the_full_rate_phase_on_a_2sf1_ripple() {
        let (name, speed) = profiles()[3];
        assert_eq!(name, "2sf1 ripple");
        let (x, theta) = planetary(speed, 0.3, 7);
        let p = paper_params();
        let per_rev = p.nominal_period.round() as usize;
        let period = (x.len() - 1) as f64 * TAU / theta[x.len() - 1];
        let estimate: Vec<f64> = (0..x.len()).map(|n| TAU * n as f64 / period).collect();
        let y = &resample(&[&x], &estimate, per_rev).values[0];
        // The true error at grid point j, whose estimated angle α_j = 2πj/per_rev falls at
        // sample α_j·period/2π: θ there (linear between samples) less α_j.
        let truth: Vec<f64> = (0..y.len())
            .map(|j| {
                let alpha = TAU * j as f64 / per_rev as f64;
                let s = alpha * period / TAU;
                let i = (s.floor() as usize).min(x.len() - 2);
                let f = s - i as f64;
                theta[i] * (1.0 - f) + theta[i + 1] * f - alpha
            })
            .collect();
        let rms = |a: &[f64], b: &[f64], range: std::ops::Range<usize>| {
            let k = range.len() as f64;
            let mean = range.clone().map(|j| a[j] - b[j]).sum::<f64>() / k;
            (range.map(|j| (a[j] - b[j] - mean).powi(2)).sum::<f64>() / k).sqrt()
        };
        for (band, against_truth) in [(p.first_band(), true), (p.final_band(), false)] {
            let fast = Demodulator::new(per_rev, band);
            let bins = Bins::of(y.len(), per_rev, p.order, band).unwrap();
            let n_low = fast.low_rate(&bins).expect("the fast path");
            let a = fast.line(y, p.order).unwrap();
            let b = Demodulator::full_rate(per_rev, band)
                .line(y, p.order)
                .unwrap();
            let db = |s: f64| 10.0 * s.log10();
            let all = 0..y.len();
            let worst = all
                .clone()
                .map(|j| (a.error[j] - b.error[j]).abs())
                .fold(0.0, f64::max);
            // Inside the ends, where the band-pass has settled (1/(2B) revolutions).
            let edge = (0.5 / band * per_rev as f64).ceil() as usize;
            let inner = edge..y.len() - edge;
            let (fast_err, full_err) = (
                rms(&a.error, &truth, inner.clone()),
                rms(&b.error, &truth, inner.clone()),
            );
            eprintln!(
                "band ±{band:.3}: {} → {n_low} points; SNR {:.2} / {:.2} dB; fast − full: worst {worst:.2e} rad, RMS {:.2e}; against the truth {fast_err:.2e} / {full_err:.2e} rad RMS",
                bins.n,
                db(a.snr),
                db(b.snr),
                rms(&a.error, &b.error, all.clone()),
            );
            assert!(4 * n_low <= bins.n, "{n_low} of {}", bins.n);
            assert!((db(a.snr) - db(b.snr)).abs() < 0.01, "{} {}", a.snr, b.snr);
            assert!(worst < 2e-5, "{worst}");
            if against_truth {
                // The ripple (±0.015 rad) is found to the line's phase noise, about
                // 1/√(2·SNR) rad of the mesh, as at full rate.
                let noise = 1.0 / (p.order * (2.0 * a.snr).sqrt());
                assert!(
                    fast_err < 1.5 * noise && fast_err < full_err * 1.01 + 1e-6,
                    "{fast_err} {full_err} {noise}"
                );
            }
        }
    }
}
