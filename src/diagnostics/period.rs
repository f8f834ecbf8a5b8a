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
//!
//! That search is ambiguous when the mesh dominates the signal and is not an integer order of
//! the shaft, as on a planetary stage's sun (10.7467 mesh events per sun revolution for the
//! paper's 13/62 stage): near one revolution the autocorrelation then peaks at the nearest
//! *whole number of mesh periods* (11, i.e. 2.4 % off), not at the revolution.
//! [`super::mesh_period::estimate_period_from_mesh`] removes the ambiguity with the
//! kinematics: it runs this search around one nominal mesh period (where no other multiple is
//! near), refines the result on the mesh's spectral lines, and multiplies it by the mesh
//! order.
//!
//! The last (longest) lag is located on the windowed-sinc interpolation of the correlation
//! rather than by the parabola, which is biased on a sharp peak by up to a tenth of a sample.

use super::golden_section;
use super::interpolation::SincInterpolator;

/// The result of a period estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodEstimate {
    /// Estimated period (samples per revolution of the shaft the nominal refers to).
    pub period_samples: f64,
    /// The nominal value searched around (samples).
    pub nominal_samples: f64,
    /// Normalised autocorrelation at the first period (1 = identical revolutions).
    pub correlation: f64,
    /// Largest multiple of the searched period used in the refinement.
    pub multiple_used: usize,
    /// The mesh period (samples) the estimate was derived from, for
    /// [`super::mesh_period::estimate_period_from_mesh`]; `correlation` and `multiple_used`
    /// then refer to it.
    pub mesh_period_samples: Option<f64>,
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
    /// The mesh is not periodic enough in the signal to define the period.
    #[error("the mesh does not dominate the signal: the autocorrelation at one mesh period ({mesh_period:.2} samples, mesh order {mesh_order:.4} per revolution) is {correlation:.3}, below {threshold}")]
    WeakMesh {
        /// Nominal mesh period (samples).
        mesh_period: f64,
        /// Mesh events per revolution of the shaft the nominal refers to.
        mesh_order: f64,
        /// Autocorrelation found there.
        correlation: f64,
        /// [`super::mesh_period::MIN_MESH_CORRELATION`].
        threshold: f64,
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
            mesh_period_samples: None,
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
    let mut final_lag = best;
    // Doubling multiples while they fit in half the record, then the largest multiple that
    // fits (up to twice the last doubling's precision).
    let k_max = ((len as f64 / 2.0) / period).floor() as usize;
    let mut k = 2usize;
    while k <= k_max {
        let centre = (k as f64 * period).round() as usize;
        let (lag, r) = best_lag(&centred, centre.saturating_sub(3), centre + 3);
        if lag == centre.saturating_sub(3) || lag == centre + 3 || r < 0.5 * r1 {
            break;
        }
        period = (lag as f64 + parabolic_offset(&centred, lag)) / k as f64;
        multiple_used = k;
        final_lag = lag;
        k = if k == k_max {
            k + 1
        } else {
            (2 * k).min(k_max)
        };
    }
    // The parabola is biased on a sharp correlation peak by up to a tenth of a sample; the
    // final lag is located on the band-limited (windowed-sinc) interpolation of the
    // correlation instead.
    if let Some(offset) = sinc_peak_offset(&centred, final_lag) {
        period = (final_lag as f64 + offset) / multiple_used as f64;
    }
    Ok(PeriodEstimate {
        period_samples: period,
        nominal_samples: nominal,
        correlation: r1,
        multiple_used,
        mesh_period_samples: None,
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

/// The offset (−0.75..0.75 samples) of the correlation maximum near the integer `lag`, on the
/// windowed-sinc interpolation of the correlation at the 18 integer lags around it, found by
/// golden-section search. `None` near the ends of the record.
fn sinc_peak_offset(channels: &[Vec<f64>], lag: usize) -> Option<f64> {
    const BELOW: usize = 8;
    let len = channels.iter().map(Vec::len).min()?;
    if lag < BELOW + 1 || lag + BELOW + 2 >= len {
        return None;
    }
    let r: Vec<f64> = (lag - BELOW..=lag + BELOW + 1)
        .map(|l| correlation(channels, l))
        .collect();
    let interp = SincInterpolator::shared();
    let at = |t: f64| {
        let p = BELOW as f64 + t;
        let i = p.floor();
        interp.at(&r, i as usize, p - i)
    };
    Some(golden_section::maximise(at, -0.75, 0.75, 1e-5))
}

fn parabolic_offset(channels: &[Vec<f64>], lag: usize) -> f64 {
    let (a, b, c) = (
        correlation(channels, lag - 1),
        correlation(channels, lag),
        correlation(channels, lag + 1),
    );
    super::parabola::vertex_offset(a, b, c)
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
