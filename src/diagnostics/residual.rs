//! Regular, residual and difference signals of a synchronous average (paper section 2.2 end
//! and eq 13), built in the order domain of one target revolution: bin k of the average's FFT
//! is shaft order k.
//!
//! - **regular** = mesh order and its harmonics (all up to N/2 unless limited), their ±1..K
//!   shaft-order sidebands when K > 0, and shaft orders 1..S when asked;
//! - **difference** = average − mean − regular (the paper's default: mean and all mesh
//!   harmonics removed, no sidebands, no shaft orders);
//! - **residual** = average − mean − shaft orders 1..max(S, 1) − mesh harmonics (sidebands
//!   kept), as MATLAB's `tsaresidual`, which always includes shaft order 1.
//!
//! Without a mesh order (an unknown gearbox), [`decompose_lines`] splits around the
//! dominant orders found in the data instead, each treated as a mesh harmonic.
//!
//! A mesh order that is not an integer for the chosen target (e.g. 10.75 per sun revolution
//! of the paper's stage) is not synchronous with that shaft; its leakage is removed from both
//! neighbouring bins and the decomposition says so.

use realfft::num_complex::Complex;

use super::fft;

/// What to remove.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrderFilter {
    /// Mesh events per target revolution (mesh order), > 0.
    pub mesh_order: f64,
    /// Number of mesh harmonics (1 = fundamental only); `None` = all up to N/2.
    pub harmonics: Option<usize>,
    /// Shaft-order sidebands on each side of each mesh harmonic in the regular signal.
    pub sidebands: usize,
    /// Shaft orders 1..=S also counted as regular.
    pub shaft_orders: usize,
}

impl OrderFilter {
    /// The paper's difference signal: mesh order and all its harmonics, nothing else.
    #[cfg(test)]
    pub fn paper(mesh_order: f64) -> Self {
        Self {
            mesh_order,
            harmonics: None,
            sidebands: 0,
            shaft_orders: 0,
        }
    }
}

/// The three derived signals and the mesh-harmonic content.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// Regular signal (no mean).
    pub regular: Vec<f64>,
    /// Residual signal.
    pub residual: Vec<f64>,
    /// Difference signal.
    pub difference: Vec<f64>,
    /// Peak amplitude of each mesh harmonic h = 1, 2, …, (root-sum-square over its bins when
    /// the mesh order is not an integer).
    pub mesh_harmonic_amplitudes: Vec<f64>,
    /// Whether the mesh order is an integer order of the target shaft.
    pub mesh_order_is_integer: bool,
    /// Order bins counted as regular.
    pub regular_orders: Vec<usize>,
}

/// Invalid filter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResidualError {
    /// Bad input.
    #[error("{0}")]
    BadParameter(String),
}

const INTEGER_TOLERANCE: f64 = 1e-6;

/// Whether an order (events per revolution) is an integer, so that it is synchronous with
/// the shaft, to the tolerance the order filters use.
pub fn is_integer_order(m: f64) -> bool {
    (m - m.round()).abs() < INTEGER_TOLERANCE
}

/// The length of an average, at least 8 points.
fn checked_len(average: &[f64]) -> Result<usize, ResidualError> {
    match average.len() {
        n if n < 8 => Err(ResidualError::BadParameter(format!(
            "the average has {n} points; at least 8 are needed"
        ))),
        n => Ok(n),
    }
}

/// Splits a one-revolution average into regular, residual and difference signals.
pub fn decompose(average: &[f64], filter: &OrderFilter) -> Result<Decomposition, ResidualError> {
    let n = checked_len(average)?;
    let m = filter.mesh_order;
    let nyquist = n / 2;
    if !(m.is_finite() && m > 0.0) {
        return Err(ResidualError::BadParameter(format!(
            "mesh order must be positive, got {m}"
        )));
    }
    if m >= nyquist as f64 {
        return Err(ResidualError::BadParameter(format!(
            "mesh order {m} is at or above the average's Nyquist order {nyquist}; use more samples per revolution"
        )));
    }
    let is_integer = is_integer_order(m);
    let max_h = ((nyquist as f64) / m).floor() as usize;
    let harmonics = filter.harmonics.map_or(max_h, |h| h.min(max_h));
    let mut mesh_bins: Vec<Vec<usize>> = Vec::with_capacity(harmonics);
    for h in 1..=harmonics {
        let o = m * h as f64;
        let bins = if (o - o.round()).abs() < INTEGER_TOLERANCE * h as f64 {
            vec![o.round() as usize]
        } else {
            vec![o.floor() as usize, o.ceil() as usize]
        };
        mesh_bins.push(
            bins.into_iter()
                .filter(|&b| b >= 1 && b <= nyquist)
                .collect(),
        );
    }
    Ok(split(
        average,
        &mesh_bins,
        filter.sidebands,
        filter.shaft_orders,
        is_integer,
    ))
}

/// Splits a one-revolution average around given orders instead of a mesh's harmonics: the
/// dominant lines of a gearbox whose kinematics are unknown
/// ([`super::regular_lines::find_regular_lines`]). Each order plays the part of a mesh
/// harmonic: removed with its ±1..`sidebands` orders from the difference signal, without
/// them from the residual; `mesh_harmonic_amplitudes` holds their amplitudes. Orders outside
/// 1..=N/2 are ignored.
pub fn decompose_lines(
    average: &[f64],
    orders: &[usize],
    sidebands: usize,
    shaft_orders: usize,
) -> Result<Decomposition, ResidualError> {
    let n = checked_len(average)?;
    let bins: Vec<Vec<usize>> = orders
        .iter()
        .filter(|&&k| (1..=n / 2).contains(&k))
        .map(|&k| vec![k])
        .collect();
    Ok(split(average, &bins, sidebands, shaft_orders, true))
}

/// The decomposition once the bins of each regular line (mesh harmonic) are known.
fn split(
    average: &[f64],
    mesh_bins: &[Vec<usize>],
    sidebands: usize,
    shaft_orders: usize,
    is_integer: bool,
) -> Decomposition {
    let n = average.len();
    let nyquist = n / 2;
    let mut is_mesh = vec![false; nyquist + 1];
    for b in mesh_bins.iter().flatten() {
        is_mesh[*b] = true;
    }
    let mut is_regular = is_mesh.clone();
    for bins in mesh_bins {
        if let (Some(&lo), Some(&hi)) = (bins.first(), bins.last()) {
            // Sidebands beyond the Nyquist order fall outside the spectrum.
            for s in 1..=sidebands.min(nyquist) {
                if lo > s {
                    is_regular[lo - s] = true;
                }
                if hi + s <= nyquist {
                    is_regular[hi + s] = true;
                }
            }
        }
    }
    let shaft = shaft_orders.min(nyquist);
    is_regular[1..=shaft].iter_mut().for_each(|b| *b = true);
    let mut is_residual_removed = is_mesh.clone();
    let residual_shaft = shaft_orders.max(1).min(nyquist);
    is_residual_removed[1..=residual_shaft]
        .iter_mut()
        .for_each(|b| *b = true);

    let spectrum = fft::forward(average);
    let zero = Complex::new(0.0, 0.0);
    let select = |keep: &dyn Fn(usize) -> bool| -> Vec<Complex<f64>> {
        spectrum
            .iter()
            .enumerate()
            .map(|(k, c)| if keep(k) { *c } else { zero })
            .collect()
    };
    let regular = fft::inverse(&select(&|k| k > 0 && is_regular[k]), n);
    let difference = fft::inverse(&select(&|k| k > 0 && !is_regular[k]), n);
    let residual = fft::inverse(&select(&|k| k > 0 && !is_residual_removed[k]), n);
    let amplitude = |k: usize| {
        let scale = if k == nyquist && n % 2 == 0 { 1.0 } else { 2.0 };
        scale * spectrum[k].norm() / n as f64
    };
    let mesh_harmonic_amplitudes = mesh_bins
        .iter()
        .map(|bins| {
            bins.iter()
                .map(|&b| amplitude(b).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    Decomposition {
        regular,
        residual,
        difference,
        mesh_harmonic_amplitudes,
        mesh_order_is_integer: is_integer,
        regular_orders: (1..=nyquist).filter(|&k| is_regular[k]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn order_amplitude(x: &[f64], k: usize) -> f64 {
        2.0 * fft::forward(x)[k].norm() / x.len() as f64
    }

    /// The MATLAB `tsaresidual` documentation example in the order domain: orders
    /// 1, 2, 17, 34, 51, 102 and 10; removing mesh orders 17 and 51 and their harmonics plus
    /// the shaft orders leaves only order 10 at its true amplitude.
    #[test]
    fn matlab_documentation_example() {
        let n = 1024;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = TAU * i as f64 / n as f64;
                t.sin()
                    + (2.0 * t).sin()
                    + 3.0 * (17.0 * t).sin()
                    + 3.0 * (34.0 * t).sin()
                    + 4.0 * (51.0 * t).sin()
                    + 4.0 * (102.0 * t).sin()
                    + 2.0 * (10.0 * t).sin()
            })
            .collect();
        let f = OrderFilter {
            mesh_order: 17.0,
            harmonics: None,
            sidebands: 0,
            shaft_orders: 2,
        };
        let d = decompose(&x, &f).unwrap();
        // 51 and 102 are harmonics of 17.
        for (i, v) in d.residual.iter().enumerate() {
            let expect = 2.0 * (10.0 * TAU * i as f64 / n as f64).sin();
            assert!((v - expect).abs() < 1e-9);
        }
        assert!((order_amplitude(&d.residual, 10) - 2.0).abs() < 1e-9);
        assert!((d.mesh_harmonic_amplitudes[0] - 3.0).abs() < 1e-9);
        assert!((d.mesh_harmonic_amplitudes[5] - 4.0).abs() < 1e-9);
        assert!((d.mesh_harmonic_amplitudes[2] - 4.0).abs() < 1e-9);
    }

    #[test]
    fn difference_suppresses_mesh_harmonics_by_more_than_60_db() {
        let n = 4096;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = TAU * i as f64 / n as f64;
                0.5 + (24.0 * t).cos()
                    + 0.5 * (48.0 * t + 1.0).cos()
                    + 0.25 * (72.0 * t).sin()
                    + 0.05 * (25.0 * t).sin()
                    + 0.02 * t.cos()
            })
            .collect();
        let d = decompose(&x, &OrderFilter::paper(24.0)).unwrap();
        for k in [24, 48, 72] {
            let before = order_amplitude(&x, k);
            let after = order_amplitude(&d.difference, k).max(1e-300);
            assert!(20.0 * (before / after).log10() > 60.0, "order {k}");
        }
        // Sidebands and shaft orders stay in the difference; the mean is gone.
        assert!((order_amplitude(&d.difference, 25) - 0.05).abs() < 1e-9);
        assert!((order_amplitude(&d.difference, 1) - 0.02).abs() < 1e-9);
        assert!(d.difference.iter().sum::<f64>().abs() < 1e-9);
        // difference + regular + mean = average.
        for (i, xi) in x.iter().enumerate() {
            assert!((d.difference[i] + d.regular[i] + 0.5 - xi).abs() < 1e-9);
        }
        assert_eq!(d.regular_orders.len(), 2048 / 24);
        // Sidebands option removes orders 23 and 25 too.
        let f = OrderFilter {
            sidebands: 1,
            ..OrderFilter::paper(24.0)
        };
        let d = decompose(&x, &f).unwrap();
        assert!(order_amplitude(&d.difference, 25) < 1e-12);
        // The residual keeps sidebands but removes shaft order 1.
        assert!((order_amplitude(&d.residual, 25) - 0.05).abs() < 1e-9);
        assert!(order_amplitude(&d.residual, 1) < 1e-12);
    }

    #[test]
    fn non_integer_mesh_order_removes_both_neighbours() {
        let n = 256;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                (10.0 * TAU * i as f64 / n as f64).cos() + (11.0 * TAU * i as f64 / n as f64).sin()
            })
            .collect();
        let d = decompose(&x, &OrderFilter::paper(10.7467)).unwrap();
        assert!(!d.mesh_order_is_integer);
        assert!(d.regular_orders.starts_with(&[10, 11, 21, 22]));
        assert!(d.difference.iter().all(|v| v.abs() < 1e-12));
        assert!((d.mesh_harmonic_amplitudes[0] - 2f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn bad_filters() {
        let x = vec![0.0; 64];
        assert!(decompose(&x, &OrderFilter::paper(32.0)).is_err());
        assert!(decompose(&x, &OrderFilter::paper(0.0)).is_err());
        assert!(decompose(&x[..4], &OrderFilter::paper(1.0)).is_err());
    }
}
