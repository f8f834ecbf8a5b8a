//! The anti-alias filter between the integrator's internal rate and the output rate.
//!
//! The mesh stiffness jumps excite every natural mode of the stage, up to the highest one
//! (13 kHz for the paper's stage), while the output is sampled at 20 kHz. Sampling the state
//! directly would fold those modes into the band (measured: the healthy g0 record's
//! difference signal was dominated by the 74th mesh harmonic at 11.86 kHz folded to
//! 8.14 kHz), where the synchronous average does not remove them. A real acquisition
//! system low-passes before it samples; so does this one: an 8th-order Butterworth low-pass
//! at 0.35 f_s (bilinear transform, four second-order sections), run at the internal rate
//! on every recorded signal, then sampled at f_s. At 0.35 f_s it is 3 dB down; at the
//! output's Nyquist frequency 25 dB; at 0.6 f_s 37 dB. Below 0.25 f_s (5 kHz, beyond the
//! mesh harmonics of interest) the gain is within 0.05 dB of 1. The filter delays every
//! filtered column by the same group delay (about 0.1 ms at 20 kHz), so they stay aligned.

use std::f64::consts::PI;

/// Cut-off as a fraction of the output sample rate.
pub const CUTOFF_FRACTION: f64 = 0.35;
/// Number of second-order sections (filter order 2 × this).
const SECTIONS: usize = 4;

/// One second-order section (transposed direct form II).
#[derive(Debug, Clone, Copy)]
struct Section {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
}

/// A bank of identical low-pass filters, one per channel.
#[derive(Debug, Clone)]
pub struct AntiAlias {
    sections: [Section; SECTIONS],
    /// Per channel and section: the two state variables.
    state: Vec<[f64; 2 * SECTIONS]>,
    primed: bool,
}

impl AntiAlias {
    /// A Butterworth low-pass at `cutoff_hz` for input sampled at `rate_hz`, for `channels`
    /// channels. The cut-off must be below rate/2.
    pub fn new(cutoff_hz: f64, rate_hz: f64, channels: usize) -> AntiAlias {
        let k = (PI * (cutoff_hz / rate_hz).min(0.49)).tan();
        let order = 2 * SECTIONS;
        let sections = std::array::from_fn(|i| {
            // Damping of the i-th pole pair of an order-N Butterworth filter.
            let zeta = (PI * (2 * i + 1) as f64 / (2 * order) as f64).sin();
            let norm = 1.0 / (1.0 + 2.0 * zeta * k + k * k);
            let b0 = k * k * norm;
            Section {
                b0,
                b1: 2.0 * b0,
                b2: b0,
                a1: 2.0 * (k * k - 1.0) * norm,
                a2: (1.0 - 2.0 * zeta * k + k * k) * norm,
            }
        });
        AntiAlias {
            sections,
            state: vec![[0.0; 2 * SECTIONS]; channels],
            primed: false,
        }
    }

    /// Filters one sample of every channel in place. The first call starts every filter in
    /// its steady state for that value, so a constant input passes without a transient.
    pub fn push(&mut self, x: &mut [f64]) {
        if !self.primed {
            for (c, &x0) in self.state.iter_mut().zip(x.iter()) {
                for (s, sec) in self.sections.iter().enumerate() {
                    let z2 = (sec.b2 - sec.a2) * x0;
                    c[2 * s] = (sec.b1 - sec.a1) * x0 + z2;
                    c[2 * s + 1] = z2;
                }
            }
            self.primed = true;
        }
        for (c, v) in self.state.iter_mut().zip(x.iter_mut()) {
            let mut u = *v;
            for (s, sec) in self.sections.iter().enumerate() {
                let y = sec.b0 * u + c[2 * s];
                c[2 * s] = sec.b1 * u - sec.a1 * y + c[2 * s + 1];
                c[2 * s + 1] = sec.b2 * u - sec.a2 * y;
                u = y;
            }
            *v = u;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain(f_hz: f64) -> f64 {
        let rate = 180_000.0;
        let mut filt = AntiAlias::new(7000.0, rate, 1);
        let n = 40_000;
        let mut peak = 0.0f64;
        for i in 0..n {
            let mut x = [(2.0 * PI * f_hz * i as f64 / rate).sin()];
            filt.push(&mut x);
            if i > n / 2 {
                peak = peak.max(x[0].abs());
            }
        }
        peak
    }

    #[test]
    fn butterworth_response_at_the_design_points() {
        // 3 dB at the cut-off; flat below a quarter of the output rate; strong above Nyquist.
        assert!((gain(7000.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01);
        assert!((gain(5000.0) - 1.0).abs() < 0.01);
        assert!(gain(1000.0) > 0.999);
        assert!(gain(10_000.0) < 0.06);
        assert!(gain(12_000.0) < 0.015);
    }

    #[test]
    fn constants_and_ramps_pass_unchanged_apart_from_the_delay() {
        let mut f = AntiAlias::new(7000.0, 180_000.0, 2);
        let mut last = [0.0, 0.0];
        for i in 0..5000 {
            let mut x = [3.5, i as f64];
            f.push(&mut x);
            last = x;
        }
        assert!((last[0] - 3.5).abs() < 1e-12);
        // A ramp comes out delayed by the DC group delay, a fraction of a millisecond.
        let delay = 4999.0 - last[1];
        assert!(delay > 0.0 && delay < 0.0005 * 180_000.0, "{delay}");
    }
}
