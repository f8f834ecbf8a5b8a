//! Monotone interpolation of a shaft angle through encoder points.
//!
//! A natural cubic spline (C², fourth-order accurate for smooth speed) is used when it is
//! monotone between every pair of points, which it is for any physically plausible encoder
//! record; otherwise (dropped or doubled pulses, jittery angle knots) the curve falls back to
//! the shape-preserving piecewise cubic Hermite interpolant of Fritsch and Carlson (PCHIP), so
//! the angle never runs backwards and can always be inverted.

/// A piecewise cubic Hermite curve y(x) through increasing points.
#[derive(Debug, Clone)]
pub struct MonotoneCurve {
    x: Vec<f64>,
    y: Vec<f64>,
    d: Vec<f64>,
    fallback: bool,
}

impl MonotoneCurve {
    /// Builds the curve. `x` must be strictly increasing and `y` non-decreasing, with at least
    /// two points (callers check; shorter input gives a constant curve).
    pub fn new(x: &[f64], y: &[f64]) -> Self {
        let n = x.len().min(y.len());
        let x = x[..n].to_vec();
        let y = y[..n].to_vec();
        if n < 2 {
            return Self {
                d: vec![0.0; n],
                x,
                y,
                fallback: false,
            };
        }
        let d = natural_spline_slopes(&x, &y);
        if hermite_is_monotone(&x, &y, &d) {
            return Self {
                x,
                y,
                d,
                fallback: false,
            };
        }
        let d = pchip_slopes(&x, &y);
        Self {
            x,
            y,
            d,
            fallback: true,
        }
    }

    /// Whether the spline was not monotone and PCHIP was used.
    pub fn used_fallback(&self) -> bool {
        self.fallback
    }

    /// Evaluates the curve at the integers `first..end` (which must lie within the points'
    /// span; values outside are clamped to the end points' interval).
    pub fn sample_integers(&self, first: usize, end: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(end.saturating_sub(first));
        if self.x.len() < 2 {
            out.resize(
                end.saturating_sub(first),
                self.y.first().copied().unwrap_or(0.0),
            );
            return out;
        }
        let last_interval = self.x.len() - 2;
        let mut i = 0usize;
        for n in first..end {
            let t = n as f64;
            while i < last_interval && self.x[i + 1] < t {
                i += 1;
            }
            out.push(self.eval_in(i, t));
        }
        out
    }

    fn eval_in(&self, i: usize, t: f64) -> f64 {
        let h = self.x[i + 1] - self.x[i];
        let s = (t - self.x[i]) / h;
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        h00 * self.y[i] + h10 * h * self.d[i] + h01 * self.y[i + 1] + h11 * h * self.d[i + 1]
    }
}

/// Slopes at the points of the natural cubic spline (second derivative zero at both ends),
/// from the tridiagonal system for the second derivatives (Thomas algorithm).
fn natural_spline_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Second derivatives m[0] = m[n-1] = 0; interior rows i = 1..n-2.
    let mut m = vec![0.0; n];
    if n > 2 {
        let k = n - 2;
        let mut diag = vec![0.0; k];
        let mut rhs = vec![0.0; k];
        let mut upper = vec![0.0; k];
        for r in 0..k {
            let i = r + 1;
            diag[r] = 2.0 * (h[i - 1] + h[i]);
            upper[r] = h[i];
            rhs[r] = 6.0 * (delta[i] - delta[i - 1]);
        }
        for r in 1..k {
            let lower = h[r]; // h[i-1] for row i = r + 1
            let w = lower / diag[r - 1];
            diag[r] -= w * upper[r - 1];
            rhs[r] -= w * rhs[r - 1];
        }
        m[k] = rhs[k - 1] / diag[k - 1];
        for r in (0..k - 1).rev() {
            m[r + 1] = (rhs[r] - upper[r] * m[r + 2]) / diag[r];
        }
    }
    let mut d = Vec::with_capacity(n);
    for i in 0..n - 1 {
        d.push(delta[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0);
    }
    d.push(delta[n - 2] + h[n - 2] * (m[n - 2] + 2.0 * m[n - 1]) / 6.0);
    d
}

/// Whether the Hermite cubic with these slopes is non-decreasing on every interval: its
/// derivative a s² + b s + c on s ∈ [0, 1] has a non-negative minimum.
fn hermite_is_monotone(x: &[f64], y: &[f64], d: &[f64]) -> bool {
    for i in 0..x.len() - 1 {
        let delta = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
        let (d0, d1) = (d[i], d[i + 1]);
        if d0 < 0.0 || d1 < 0.0 {
            return false;
        }
        let a = -6.0 * delta + 3.0 * d0 + 3.0 * d1;
        let b = 6.0 * delta - 4.0 * d0 - 2.0 * d1;
        if a > 0.0 {
            let s = -b / (2.0 * a);
            if s > 0.0 && s < 1.0 && d0 - b * b / (4.0 * a) < 0.0 {
                return false;
            }
        }
    }
    true
}

/// Fritsch-Carlson slopes: weighted harmonic mean of neighbouring secants inside, a
/// shape-preserving three-point formula at the ends.
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut d = vec![0.0; n];
    if n == 2 {
        d[0] = delta[0];
        d[1] = delta[0];
        return d;
    }
    for k in 1..n - 1 {
        if delta[k - 1] * delta[k] > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
        }
    }
    let end = |h0: f64, h1: f64, m0: f64, m1: f64| {
        let s = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if s.signum() != m0.signum() {
            0.0
        } else if m0.signum() != m1.signum() && s.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            s
        }
    };
    d[0] = end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_a_line_and_interpolates_a_smooth_curve() {
        let x: Vec<f64> = (0..20).map(|i| 10.0 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v + 1.0).collect();
        let c = MonotoneCurve::new(&x, &y);
        assert!(!c.used_fallback());
        for (i, v) in c.sample_integers(0, 191).iter().enumerate() {
            assert!((v - (3.0 * i as f64 + 1.0)).abs() < 1e-9);
        }
        // Angle of a shaft with 10 % speed ripple, knots every 10 samples.
        let f = |t: f64| 0.05 * t + 0.5 * (t / 80.0).sin();
        let y: Vec<f64> = x.iter().map(|&t| f(t)).collect();
        let c = MonotoneCurve::new(&x, &y);
        let s = c.sample_integers(20, 171);
        for (k, v) in s.iter().enumerate() {
            let t = (20 + k) as f64;
            assert!((v - f(t)).abs() < 2e-5, "{t}: {v} vs {}", f(t));
        }
    }

    #[test]
    fn a_jump_falls_back_to_pchip_which_stays_monotone() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0];
        let c = MonotoneCurve::new(&x, &y);
        assert!(c.used_fallback());
        let s = c.sample_integers(0, 6);
        for w in s.windows(2) {
            assert!(w[1] >= w[0]);
        }
        // Fine evaluation between knots never decreases either.
        let mut prev = f64::NEG_INFINITY;
        for i in 0..5 {
            for k in 0..=100 {
                let v = c.eval_in(i, i as f64 + k as f64 / 100.0);
                assert!(v >= prev - 1e-12);
                prev = v;
            }
        }
    }
}
