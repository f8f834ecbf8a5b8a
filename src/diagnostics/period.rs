//! Estimating the shaft period of a record that has no encoder, from a nominal value.
//!
//! Successive revolutions of a gear signal are alike, so the normalised autocorrelation of the
//! signal peaks at the revolution period and its multiples. The period is searched for as the
//! largest autocorrelation within ±`tolerance` of the nominal lag, refined to a fraction of a
//! sample by a parabola through the three best lags, and then sharpened at lags 2, 4, 8 … times
//! the period (each multiple divides the interpolation error by its factor) for as long as the
//! correlation at the multiple stays at least half that of the first period (speed drift
//! smears distant peaks; then refining stops). Several channels are combined by summing their
//! normalised autocorrelations.

/// The result of a period estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodEstimate {
    /// Estimated period (samples per revolution of the shaft the nominal refers to).
    pub period_samples: f64,
    /// The nominal value searched around (samples).
    pub nominal_samples: f64,
    /// Normalised autocorrelation at the first period (1 = identical revolutions).
    pub correlation: f64,
    /// Largest multiple of the period used in the refinement.
    pub multiple_used: usize,
}

/// Why no period can be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeriodError {
    /// Bad nominal value or tolerance.
    #[error("{0}")]
    BadParameter(String),
    /// The record is shorter than two nominal periods.
    #[error(
        "the record has {len} samples, fewer than two nominal periods of {nominal:.1} samples"
    )]
    TooShort {
        /// Samples in the record.
        len: usize,
        /// Nominal period.
        nominal: f64,
    },
    /// The best lag lies on the edge of the search window: the nominal value is too far off.
    #[error("no autocorrelation peak within ±{tolerance_percent:.1} % of the nominal period {nominal:.1} samples (the best lag, {lag}, is on the window's edge); check the nominal speed or widen the tolerance")]
    NoPeak {
        /// Nominal period.
        nominal: f64,
        /// Search half-width (percent).
        tolerance_percent: f64,
        /// Best lag found.
        lag: usize,
    },
}

/// Estimates the period around `nominal` (samples) with a relative search `tolerance`
/// (e.g. 0.05). `tolerance = 0` returns the nominal unchanged.
pub fn estimate_period(
    channels: &[&[f64]],
    nominal: f64,
    tolerance: f64,
) -> Result<PeriodEstimate, PeriodError> {
    if !(nominal.is_finite() && nominal >= 4.0) {
        return Err(PeriodError::BadParameter(format!(
            "the nominal period must be at least 4 samples, got {nominal}"
        )));
    }
    if !(tolerance.is_finite() && (0.0..0.5).contains(&tolerance)) {
        return Err(PeriodError::BadParameter(format!(
            "the period search tolerance must be in [0, 0.5), got {tolerance}"
        )));
    }
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    if channels.is_empty() || (len as f64) < 2.0 * nominal {
        return Err(PeriodError::TooShort { len, nominal });
    }
    let centred: Vec<Vec<f64>> = channels
        .iter()
        .map(|c| {
            let c = &c[..len];
            let mean = c.iter().sum::<f64>() / len as f64;
            c.iter().map(|v| v - mean).collect()
        })
        .collect();
    if tolerance == 0.0 {
        let lag = nominal.round() as usize;
        return Ok(PeriodEstimate {
            period_samples: nominal,
            nominal_samples: nominal,
            correlation: correlation(&centred, lag),
            multiple_used: 0,
        });
    }
    let lo = ((nominal * (1.0 - tolerance)).floor() as usize).max(2);
    let hi = ((nominal * (1.0 + tolerance)).ceil() as usize).min(len - 2);
    // The coarse search needs only a few dozen periods: limit it to a prefix so that long
    // records stay cheap; the refinement below uses the whole record.
    let prefix = len.min((1usize << 20).max(8 * hi));
    let coarse: Vec<Vec<f64>> = centred.iter().map(|c| c[..prefix].to_vec()).collect();
    let (best, _) = best_lag(&coarse, lo, hi);
    if best <= lo || best >= hi {
        return Err(PeriodError::NoPeak {
            nominal,
            tolerance_percent: tolerance * 100.0,
            lag: best,
        });
    }
    let r1 = correlation(&centred, best);
    let mut period = best as f64 + parabolic_offset(&centred, best);
    let mut multiple_used = 1;
    let mut k = 2usize;
    while (k as f64) * period <= len as f64 / 2.0 {
        let centre = (k as f64 * period).round() as usize;
        let (lag, r) = best_lag(&centred, centre.saturating_sub(3), centre + 3);
        if lag == centre.saturating_sub(3) || lag == centre + 3 || r < 0.5 * r1 {
            break;
        }
        period = (lag as f64 + parabolic_offset(&centred, lag)) / k as f64;
        multiple_used = k;
        k *= 2;
    }
    Ok(PeriodEstimate {
        period_samples: period,
        nominal_samples: nominal,
        correlation: r1,
        multiple_used,
    })
}

/// Sum over channels of the normalised correlation of x[i] with x[i + lag].
fn correlation(channels: &[Vec<f64>], lag: usize) -> f64 {
    let mut total = 0.0;
    for x in channels {
        if lag >= x.len() {
            continue;
        }
        let (a, b) = (&x[..x.len() - lag], &x[lag..]);
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for (p, q) in a.iter().zip(b) {
            ab += p * q;
            aa += p * p;
            bb += q * q;
        }
        if aa > 0.0 && bb > 0.0 {
            total += ab / (aa * bb).sqrt();
        }
    }
    total / channels.len().max(1) as f64
}

fn best_lag(channels: &[Vec<f64>], lo: usize, hi: usize) -> (usize, f64) {
    let mut best = (lo, f64::NEG_INFINITY);
    for lag in lo..=hi {
        let r = correlation(channels, lag);
        if r > best.1 {
            best = (lag, r);
        }
    }
    best
}

fn parabolic_offset(channels: &[Vec<f64>], lag: usize) -> f64 {
    let (a, b, c) = (
        correlation(channels, lag - 1),
        correlation(channels, lag),
        correlation(channels, lag + 1),
    );
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn finds_a_fractional_period_from_a_rough_nominal() {
        let period = 213.37;
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let x: Vec<f64> = (0..40_000)
            .map(|n| {
                let th = std::f64::consts::TAU * n as f64 / period;
                (th).sin()
                    + 0.5 * (17.0 * th).cos()
                    + 0.3 * (3.0 * th + 1.0).sin()
                    + 0.5 * (rng.gen::<f64>() - 0.5)
            })
            .collect();
        let e = estimate_period(&[&x], 205.0, 0.08).unwrap();
        assert!((e.period_samples - period).abs() < 0.01, "{e:?}");
        assert!(e.multiple_used >= 32);
        assert!(e.correlation > 0.8);
    }

    #[test]
    fn rejects_bad_nominals() {
        let x = vec![0.0; 100];
        assert!(matches!(
            estimate_period(&[&x], 80.0, 0.05),
            Err(PeriodError::TooShort { .. })
        ));
        assert!(estimate_period(&[&x], f64::NAN, 0.05).is_err());
        assert!(estimate_period(&[&x], 10.0, 0.7).is_err());
        // A nominal far from the true period: the best lag sits on the window's edge.
        let y: Vec<f64> = (0..10_000)
            .map(|n| (std::f64::consts::TAU * n as f64 / 100.0).sin())
            .collect();
        assert!(matches!(
            estimate_period(&[&y], 130.0, 0.05),
            Err(PeriodError::NoPeak { .. })
        ));
    }
}
