//! A line brought to baseband and decimated without aliasing, for the fast phase
//! demodulation of [`super::baseband`].
//!
//! The signal y (real, treated as periodic over its first `n` points) is multiplied by
//! e^{−iωj}, ω = 2π·c/n with c a whole number of cycles over the n points, which moves
//! full-rate bin c to bin 0 and keeps the product periodic over n; the product is low-passed
//! and read at `n_low` points u_i = i·n/n_low, evenly spread over the period. Because the
//! low-rate points span the same period, bin q of their DFT is full-rate bin c + q (for
//! |q| < n_low/2), so the band-pass and the band SNR at the low rate use the very bins the
//! full-rate demodulation uses.
//!
//! The low-pass: a Kaiser-windowed sinc (Kaiser 1974; the window's β and length for a given
//! stopband attenuation A and transition Δ: β = 0.1102 (A − 8.7), taps ≈ (A − 8)/(2.285·2πΔ)),
//! symmetric about the point it is read at, so it has no group delay: each output is the
//! filtered signal exactly at u_i, with no delay to compensate. The fractional part of u_i is
//! rounded to 1/[`PHASES`] of a sample (polyphase table), a timing error of at most
//! 1/(2·PHASES) sample: at the baseband frequencies kept (|f| ≤ the passband edge, a few 10⁻⁴
//! cycles per sample) a phase error below 10⁻⁵ rad. Each phase is normalised to unit DC gain;
//! the passband ripple is of the order of the stopband's 10^(−A/20) and the response is real
//! (zero phase), so it changes no phase.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex;

/// Stopband attenuation (dB) of the low-pass. What it leaves of a line outside the band
/// that folds into it moves the band's phase by at most that ratio (10⁻⁵ rad for a fold as
/// strong as the line).
pub const ATTENUATION_DB: f64 = 100.0;

/// Fractional phases of the polyphase table.
pub const PHASES: usize = 128;

/// A tabulated symmetric low-pass (see the module's docs).
#[derive(Debug, Clone)]
pub struct LowPass {
    /// Taps on each side of the output point: tap l ∈ [0, 2·half) multiplies the sample
    /// r + l + 1 − half, for an output at r + p/PHASES.
    half: usize,
    /// `PHASES + 1` rows of `2·half` taps.
    table: Vec<f64>,
}

/// I₀, the modified Bessel function of the first kind (power series; the arguments here are
/// at most β ≈ 10).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut sum, mut term) = (1.0, 1.0);
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

impl LowPass {
    /// A low-pass flat (within the ripple) up to `pass` and attenuated by
    /// [`ATTENUATION_DB`] from `stop` on (cycles per sample, 0 < pass < stop < 0.5).
    pub fn new(pass: f64, stop: f64) -> Self {
        let width = (stop - pass).max(1e-9);
        let cutoff = 0.5 * (pass + stop);
        let taps = ((ATTENUATION_DB - 8.0) / (2.285 * TAU * width)).ceil() + 1.0;
        let half = ((taps / 2.0).ceil() as usize).max(2);
        let beta = 0.1102 * (ATTENUATION_DB - 8.7);
        let norm = bessel_i0(beta);
        let reach = half as f64;
        let kernel = |t: f64| -> f64 {
            let r = t / reach;
            if r.abs() >= 1.0 {
                return 0.0;
            }
            let x = TAU * cutoff * t;
            let sinc = if x.abs() < 1e-12 { 1.0 } else { x.sin() / x };
            sinc * bessel_i0(beta * (1.0 - r * r).sqrt()) / norm
        };
        let mut table = vec![0.0; (PHASES + 1) * 2 * half];
        for (p, row) in table.chunks_exact_mut(2 * half).enumerate() {
            let frac = p as f64 / PHASES as f64;
            for (l, t) in row.iter_mut().enumerate() {
                // Output at r + frac, sample at r + l + 1 − half.
                *t = kernel(frac + half as f64 - 1.0 - l as f64);
            }
            let sum: f64 = row.iter().sum();
            row.iter_mut().for_each(|t| *t /= sum);
        }
        Self { half, table }
    }

    /// Taps on each side of an output point.
    pub fn half(&self) -> usize {
        self.half
    }

    fn row(&self, phase: usize) -> &[f64] {
        &self.table[phase * 2 * self.half..(phase + 1) * 2 * self.half]
    }
}

/// e^{−2πi·(a·b mod n)/n}, exact in the integers before the one rounding.
fn cis_mod(a: u64, b: u64, n: u64) -> Complex<f64> {
    let k = ((u128::from(a) * u128::from(b)) % u128::from(n)) as f64;
    let phi = -TAU * k / n as f64;
    Complex::new(phi.cos(), phi.sin())
}

/// The first `n` points of `y`, brought down by `cycles` bins (see the module's docs),
/// low-passed by `lp` and read at `n_low` evenly spread points, circularly over the n
/// points. `n ≤ y.len()`, `n_low ≥ 1`, `2·lp.half() < n`.
pub fn to_baseband(
    y: &[f64],
    n: usize,
    cycles: u64,
    n_low: usize,
    lp: &LowPass,
) -> Vec<Complex<f64>> {
    let half = lp.half;
    let taps = 2 * half;
    // The heterodyne over the taps relative to the output's integer sample r:
    // e^{−iω(l + 1 − half)}; the factor e^{−iωr} is applied per output.
    let nn = n as u64;
    let c = cycles % nn;
    let steer: Vec<Complex<f64>> = (0..taps)
        .map(|l| {
            let offset = (l as i64 + 1 - half as i64).rem_euclid(n as i64) as u64;
            cis_mod(c, offset, nn)
        })
        .collect();
    let (sr, si): (Vec<f64>, Vec<f64>) = steer.iter().map(|z| (z.re, z.im)).unzip();
    let one = |i: usize, window: &mut Vec<f64>| -> Complex<f64> {
        // u_i = i·n/n_low, split exactly into integer sample and rounded phase.
        let num = i as u128 * n as u128;
        let mut r = (num / n_low as u128) as usize;
        let rem = (num % n_low as u128) as f64 / n_low as f64;
        let mut phase = (rem * PHASES as f64).round() as usize;
        if phase == PHASES {
            phase = 0;
            r += 1;
        }
        let row = lp.row(phase);
        let first = r as i64 + 1 - half as i64;
        let samples: &[f64] = if first >= 0 && first as usize + taps <= n {
            &y[first as usize..first as usize + taps]
        } else {
            window.clear();
            window.extend((0..taps).map(|l| y[(first + l as i64).rem_euclid(n as i64) as usize]));
            &window[..]
        };
        let (mut re, mut im) = (0.0, 0.0);
        for l in 0..taps {
            let t = row[l] * samples[l];
            re += t * sr[l];
            im += t * si[l];
        }
        Complex::new(re, im) * cis_mod(c, (r % n) as u64, nn)
    };
    let mut out = vec![Complex::new(0.0, 0.0); n_low];
    let threads = if n_low * taps > 1 << 22 {
        std::thread::available_parallelism().map_or(1, |t| t.get().min(2))
    } else {
        1
    };
    let chunk = n_low.div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        for (k, part) in out.chunks_mut(chunk).enumerate() {
            let one = &one;
            scope.spawn(move || {
                let mut window = Vec::with_capacity(taps);
                for (j, slot) in part.iter_mut().enumerate() {
                    *slot = one(k * chunk + j, &mut window);
                }
            });
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_the_band_and_stops_the_rest() {
        // A line at bin c + 3 comes out as a baseband tone at bin 3 with its phase; a strong
        // line beyond the stopband (which would fold onto bin 3 without the low-pass) leaves
        // less than the attenuation allows.
        let n = 50_000usize;
        let n_low = 500usize;
        let c = 4000u64;
        let lp = LowPass::new(20.0 / n as f64, 400.0 / n as f64);
        let folds = c as usize + 3 + n_low;
        let y: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 / n as f64;
                (TAU * (c as f64 + 3.0) * t + 0.7).cos() + 10.0 * (TAU * folds as f64 * t).cos()
            })
            .collect();
        let z = to_baseband(&y, n, c, n_low, &lp);
        for (i, v) in z.iter().enumerate().step_by(7) {
            let u = i as f64 * n as f64 / n_low as f64;
            let expect = Complex::from_polar(0.5, TAU * 3.0 * u / n as f64 + 0.7);
            assert!((v - expect).norm() < 1e-4, "{i}: {v} vs {expect}");
        }
        assert!(lp.half() > 10 && 2 * lp.half() < n);
    }
}
