//! Phase demodulation of one line in the angle domain (Bonnardot et al. 2005, section 3.2;
//! Combet & Gelman 2007, section 2.2): band-pass around the line's order, analytic signal,
//! unwrapped phase.
//!
//! On the grid of an angle estimate θ̂, a line of order o of the true angle θ reads
//! A cos(o·θ(α) + φ) = A cos(o·α + o·e(α) + φ) with e = θ − θ̂ the estimate's error, so the
//! phase ψ(α) of its analytic signal gives e(α) = (ψ(α) − o·α − φ)/o, known up to the
//! constant φ (taken as the mean: the angle's origin is arbitrary without an encoder).
//!
//! The band is narrow (a fraction of an order, against hundreds of orders in the grid), so the
//! line is first brought to baseband and decimated, as a digital down-converter does: the
//! signal times e^{−i·o·α} (which removes o·α from the phase), low-passed by a triangle of
//! 2D − 1 points (a second-order cascaded-integrator-comb filter, response
//! [sin(πfD/m)/(D sin(πf/m))]² at f orders on a grid of m points per revolution) and kept
//! every D points. The decimated rate r = m/D is at least [`OVERSAMPLING`] half-widths b
//! ([`decimation`]): the filter's zeros sit on the multiples of r, so a component that
//! aliases into the band (within b of a multiple of r) keeps at most (b/(r − b))² of its
//! amplitude (−72 dB), and the droop is 0.1 % at the band's edge and 1.3 % at the four
//! half-widths where the SNR's floor is measured. The decimated baseband is then band-passed
//! by FFT, |order offset| ≤ b, its edges tapered (raised cosine over a quarter of the band on
//! each side) to keep the filter's ringing short; its phase is ψ − o·α directly. The FFT
//! spans the whole record, so its bins are as fine as on the full-rate grid, at a D-th of
//! the cost.
//!
//! Band SNR: the band's power over the power the noise floor would put in the band, the floor
//! being the median bin power within four half-widths of the line divided by ln 2 (the median
//! of an exponentially distributed power is ln 2 times its mean); robust to the line's
//! sidebands, which hold few bins. Near the line the decimated spectrum keeps the full-rate
//! grid's noise density (the aliases fall on the filter's zeros), so the floor is the same.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// The decimated rate is at least this many band half-widths (see the module's docs).
pub const OVERSAMPLING: f64 = 64.0;

/// The angle error one line gives, on a decimated grid: value `q` is at grid point
/// `(q + 1) · step` of the angle domain.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePhase {
    /// e (rad of the shaft) at every decimated point, mean zero.
    pub error: Vec<f64>,
    /// Angle-domain grid points per decimated point.
    pub step: usize,
    /// The band's SNR (linear power ratio, ≥ 0).
    pub snr: f64,
}

/// The decimation (grid points per decimated point) for a band of `half_width` orders on a
/// grid of `per_rev` points per revolution: the largest that keeps the decimated rate at
/// least [`OVERSAMPLING`] half-widths (see the module's docs).
pub fn decimation(per_rev: usize, half_width: f64) -> usize {
    let d = (per_rev as f64 / (OVERSAMPLING * half_width)).floor();
    if d.is_finite() && d >= 1.0 {
        d as usize
    } else {
        1
    }
}

/// Demodulates the line of order `order` in `y` (an angle-domain signal of `per_rev` points
/// per revolution) in the band `order ± half_width`, decimating by `step` (see
/// [`decimation`]). `None` when the band does not fit in the signal's order range or the
/// signal is too short to resolve it.
pub fn demodulate(
    y: &[f64],
    per_rev: usize,
    order: f64,
    half_width: f64,
    step: usize,
) -> Option<LinePhase> {
    let m = per_rev as f64;
    let step = step.max(1);
    if order - half_width <= 0.0 || order + half_width >= 0.5 * m {
        return None;
    }
    let baseband = down_convert(y, TAU * order / m, step);
    let n = baseband.len();
    // Bins of the decimated record, in orders: k · m / (n · step).
    let half = half_width * (n * step) as f64 / m;
    let k2 = half.floor() as usize;
    if n < 16 || k2 < 1 || 2.0 * (4.0 * half + 1.0) >= n as f64 {
        return None;
    }
    let mut planner = FftPlanner::<f64>::new();
    let mut spec = baseband;
    planner.plan_fft_forward(n).process(&mut spec);
    let wrap = |k: isize| k.rem_euclid(n as isize) as usize;
    let snr = band_snr(&|k| spec[wrap(k)], half, k2);
    let mut band = vec![Complex::new(0.0, 0.0); n];
    for k in -(k2 as isize)..=k2 as isize {
        let r = (k.unsigned_abs() as f64 / half).min(1.0);
        let w = if r <= 0.5 {
            1.0
        } else {
            0.5 + 0.5 * (std::f64::consts::PI * (r - 0.5) / 0.5).cos()
        };
        band[wrap(k)] = spec[wrap(k)] * w;
    }
    planner.plan_fft_inverse(n).process(&mut band);
    let mut error = Vec::with_capacity(n);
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
        error.push(unwrap / order);
    }
    let mean = error.iter().sum::<f64>() / n as f64;
    error.iter_mut().for_each(|e| *e -= mean);
    Some(LinePhase { error, step, snr })
}

/// `y[j] · e^{−iωj}` low-passed by the triangle of 2·step − 1 points and decimated by `step`:
/// value `q` is centred on grid point `(q + 1) · step`, with unit gain at DC. The phasor
/// advances by complex multiplication, re-anchored every 1024 points to stay exact.
fn down_convert(y: &[f64], omega: f64, step: usize) -> Vec<Complex<f64>> {
    const ANCHOR: usize = 1024;
    let blocks = y.len() / step;
    // Per block q: S0 = Σ_t z[qD + t], S1 = Σ_t t·z[qD + t].
    let mut s0 = Vec::with_capacity(blocks);
    let mut s1 = Vec::with_capacity(blocks);
    let rotate = Complex::from_polar(1.0, -omega);
    let mut phasor = Complex::new(1.0, 0.0);
    for (q, block) in y.chunks_exact(step).enumerate() {
        let (mut a0, mut a1) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
        for (t, &v) in block.iter().enumerate() {
            let j = q * step + t;
            if j % ANCHOR == 0 {
                phasor = Complex::from_polar(1.0, -omega * j as f64);
            }
            let z = phasor * v;
            a0 += z;
            a1 += z * t as f64;
            phasor *= rotate;
        }
        s0.push(a0);
        s1.push(a1);
    }
    // The triangle centred on (q + 1)·D: weight t in block q, D − t in block q + 1.
    let d = step as f64;
    let scale = 1.0 / (d * d);
    (0..blocks.saturating_sub(1))
        .map(|q| (s1[q] + s0[q + 1] * d - s1[q + 1]) * scale)
        .collect()
}

/// The band's SNR (see the module's docs): `bin(k)` is the baseband spectrum `k` bins from
/// the line, `half` the band's half-width in bins, `k2` its last whole bin.
fn band_snr(bin: &dyn Fn(isize) -> Complex<f64>, half: f64, k2: usize) -> f64 {
    let reach = (4.0 * half).ceil() as isize;
    let mut around: Vec<f64> = (-reach..=reach).map(|k| bin(k).norm_sqr()).collect();
    around.sort_by(f64::total_cmp);
    let floor = around[around.len() / 2] / std::f64::consts::LN_2;
    let count = (2 * k2 + 1) as f64;
    let power: f64 = (-(k2 as isize)..=k2 as isize)
        .map(|k| bin(k).norm_sqr())
        .sum();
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
        let step = decimation(m, 0.4);
        assert_eq!(step, 5);
        for step in [1, step] {
            let p = demodulate(&y, m, 12.0, 0.4, step).unwrap();
            assert_eq!(p.step, step);
            assert!(p.snr > 100.0, "{}", p.snr);
            // Inside the ends (the band-pass rings over a few revolutions there).
            let at = |q: usize| TAU * ((q + 1) * step) as f64 / m as f64;
            let mean_e: f64 =
                (0..p.error.len()).map(|q| e(at(q))).sum::<f64>() / p.error.len() as f64;
            let worst = (20 * m / step..180 * m / step)
                .map(|q| (p.error[q] - (e(at(q)) - mean_e)).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-3, "{step}: {worst}");
        }
        // A band beyond the order range is refused.
        assert!(demodulate(&y, m, 63.9, 0.4, 1).is_none());
    }

    #[test]
    fn a_line_at_the_first_alias_leaves_the_phase_alone() {
        // A line ten times stronger than the tracked one, 0.1 order inside the first alias of
        // the band (the decimated rate minus the half-width above the tracked order).
        let m = 256;
        let step = decimation(m, 0.25);
        let rate = m as f64 / step as f64;
        let y: Vec<f64> = (0..m * 400)
            .map(|j| {
                let a = TAU * j as f64 / m as f64;
                (10.0 * a).cos() + 10.0 * ((10.0 + rate - 0.1) * a).cos()
            })
            .collect();
        let p = demodulate(&y, m, 10.0, 0.25, step).unwrap();
        let inner = &p.error[40..p.error.len() - 40];
        let worst = inner.iter().fold(0.0f64, |w, e| w.max(e.abs()));
        // The alias keeps 10 (0.1/(r − 0.1))² ≈ 4e-4 of the tracked line's amplitude: a
        // phase of that many rad, 4e-5 rad of the shaft over the order (a plain block
        // average would keep 10 · 0.1/(r − 0.1), 150 times more).
        assert!(worst < 1e-4, "{worst}");
    }
}
