//! The band of one line in the order spectrum of an angle-domain signal: its full-rate FFT
//! bins (a span of a whole number of the line's cycles), the band-pass's weights and the band
//! SNR (see [`super::demodulation`]). Its own module because both ways to the analytic signal
//! use it, the full-rate one ([`super::demodulation`]) and the low-rate one
//! ([`super::baseband`]).

/// The full-rate bins of a line's band in the first `n` points of a signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bins {
    /// Points the FFT spans: a whole number of the line's cycles.
    pub n: usize,
    /// First and last bins of the band.
    pub k1: usize,
    /// Last bin of the band.
    pub k2: usize,
    /// The line's bin (fractional).
    pub centre: f64,
    /// The band's half-width in bins.
    pub half: f64,
}

impl Bins {
    /// The band `order ± half_width` in a signal of `len` points at `per_rev` points per
    /// revolution; `None` when it does not fit or the signal is too short to resolve it.
    pub fn of(len: usize, per_rev: usize, order: f64, half_width: f64) -> Option<Self> {
        let m = per_rev as f64;
        let cycles = (len as f64 * order / m).floor();
        let n = ((cycles * m / order).round() as usize).min(len);
        let bin = |o: f64| o * n as f64 / m;
        let (k1, k2) = (
            bin(order - half_width).ceil() as usize,
            bin(order + half_width).floor() as usize,
        );
        if n < 16 || k1 < 1 || k2 + 1 >= n / 2 || k2 < k1 + 2 {
            return None;
        }
        let centre = bin(order);
        Some(Self {
            n,
            k1,
            k2,
            centre,
            half: bin(order + half_width) - centre,
        })
    }

    /// The band-pass's gain at bin k: one over the band's middle half, a raised cosine over
    /// a quarter of the band on each side.
    pub fn weight(&self, k: usize) -> f64 {
        let r = ((k as f64 - self.centre).abs() / self.half).min(1.0);
        if r <= 0.5 {
            1.0
        } else {
            0.5 + 0.5 * (std::f64::consts::PI * (r - 0.5) / 0.5).cos()
        }
    }

    /// The band's SNR (see the module's docs) from the power of each full-rate bin.
    pub fn snr(&self, power: impl Fn(usize) -> f64) -> f64 {
        let (k1, k2, n) = (self.k1, self.k2, self.n);
        let reach = 4.0 * (k2 - k1) as f64 / 2.0;
        let lo = ((self.centre - reach).floor() as usize).max(1);
        let hi = ((self.centre + reach).ceil() as usize).min(n / 2 - 1);
        let mut around: Vec<f64> = (lo..=hi).map(&power).collect();
        around.sort_by(f64::total_cmp);
        let floor = around[around.len() / 2] / std::f64::consts::LN_2;
        let count = (k2 - k1 + 1) as f64;
        let power: f64 = (k1..=k2).map(power).sum();
        if floor <= 0.0 {
            return if power > 0.0 { f64::INFINITY } else { 0.0 };
        }
        ((power - count * floor) / (count * floor)).max(0.0)
    }
}
