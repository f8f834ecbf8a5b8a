//! Real FFT of one-revolution signals and its inverse, normalised so that the round trip is
//! the identity (thin wrappers over `realfft`; plans are cheap at these sizes).

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

/// Forward real FFT (unnormalised): `x.len() / 2 + 1` bins. Empty input gives no bins.
pub fn forward(x: &[f64]) -> Vec<Complex<f64>> {
    if x.is_empty() {
        return Vec::new();
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let plan = planner.plan_fft_forward(x.len());
    let mut input = x.to_vec();
    let mut out = plan.make_output_vec();
    // Lengths match the plan by construction, so this cannot fail.
    if plan.process(&mut input, &mut out).is_err() {
        out.iter_mut().for_each(|c| *c = Complex::new(0.0, 0.0));
    }
    out
}

/// Inverse of [`forward`] for a signal of length `n` (`bins.len()` must be `n / 2 + 1`):
/// divides by `n`, forces the imaginary parts of the DC and (even `n`) Nyquist bins to zero.
pub fn inverse(bins: &[Complex<f64>], n: usize) -> Vec<f64> {
    if n == 0 || bins.len() != n / 2 + 1 {
        return vec![0.0; n];
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let plan = planner.plan_fft_inverse(n);
    let mut spec = bins.to_vec();
    spec[0].im = 0.0;
    if n % 2 == 0 {
        spec[n / 2].im = 0.0;
    }
    let mut out = plan.make_output_vec();
    if plan.process(&mut spec, &mut out).is_err() {
        return vec![0.0; n];
    }
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_identity() {
        let x: Vec<f64> = (0..64).map(|i| ((i * 7) % 13) as f64 - 6.0).collect();
        let y = inverse(&forward(&x), 64);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!(forward(&[]).is_empty());
        assert_eq!(inverse(&[], 4), vec![0.0; 4]);
    }
}
