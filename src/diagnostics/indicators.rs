//! Condition indicators of one record (paper eq 13; the moments follow the conventions of
//! MATLAB's `gearConditionMetrics`).
//!
//! All moments are population central moments about the record's mean, so the N, N², N³
//! prefactors of eq 13 cancel: Kurtosis = m4/m2² of the average (Pearson: 3 for Gaussian
//! noise), FM4 = m4/m2², M6A = m6/m2³, M8A = m8/m2⁴ of the difference signal, NA4 = m4 of the
//! current residual over the squared mean residual variance of the history so far.
//! An indicator whose denominator vanishes (a signal with no variance, no mesh content) is
//! `None`, never 0 or infinity.

use serde::{Deserialize, Serialize};

use super::residual::Decomposition;

/// Population central moments of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Moments {
    /// Number of samples.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Second central moment (variance, 1/N).
    pub m2: f64,
    /// Fourth central moment.
    pub m4: f64,
    /// Sixth central moment.
    pub m6: f64,
    /// Eighth central moment.
    pub m8: f64,
}

/// Two-pass central moments (the mean first, then the powers of the deviations).
pub fn central_moments(x: &[f64]) -> Moments {
    let n = x.len();
    if n == 0 {
        return Moments {
            n,
            mean: 0.0,
            m2: 0.0,
            m4: 0.0,
            m6: 0.0,
            m8: 0.0,
        };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let (mut s2, mut s4, mut s6, mut s8) = (0.0, 0.0, 0.0, 0.0);
    for v in x {
        let d2 = (v - mean) * (v - mean);
        let d4 = d2 * d2;
        s2 += d2;
        s4 += d4;
        s6 += d4 * d2;
        s8 += d4 * d4;
    }
    let inv = 1.0 / n as f64;
    Moments {
        n,
        mean,
        m2: s2 * inv,
        m4: s4 * inv,
        m6: s6 * inv,
        m8: s8 * inv,
    }
}

impl Moments {
    /// Whether the variance is indistinguishable from rounding noise relative to a
    /// reference power (mean square of the signal it was derived from).
    fn degenerate(&self, reference_power: f64) -> bool {
        self.m2.is_nan() || self.m2 <= 1e-24 * reference_power.max(f64::MIN_POSITIVE) || self.n < 2
    }

    /// m4 / m2² (FM4 on a difference signal, kurtosis on an average).
    pub fn normalised_4th(&self, reference_power: f64) -> Option<f64> {
        (!self.degenerate(reference_power)).then(|| self.m4 / (self.m2 * self.m2))
    }

    /// m6 / m2³ (M6A).
    pub fn normalised_6th(&self, reference_power: f64) -> Option<f64> {
        (!self.degenerate(reference_power)).then(|| self.m6 / self.m2.powi(3))
    }

    /// m8 / m2⁴ (M8A).
    pub fn normalised_8th(&self, reference_power: f64) -> Option<f64> {
        (!self.degenerate(reference_power)).then(|| self.m8 / self.m2.powi(4))
    }
}

/// Root mean square (including any mean), `None` for an empty signal.
pub fn rms(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Crest factor max|x| / RMS (MATLAB `peak2rms`).
pub fn crest_factor(x: &[f64]) -> Option<f64> {
    let r = rms(x)?;
    let peak = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    (r > 0.0).then(|| peak / r)
}

/// The indicators of one record. Units: `rms_raw` and `rms` in the signal's units, the others
/// dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Indicators {
    /// RMS of the raw signal over the whole record.
    pub rms_raw: Option<f64>,
    /// RMS of the synchronous average.
    pub rms: Option<f64>,
    /// Crest factor of the average.
    pub crest_factor: Option<f64>,
    /// Kurtosis of the average (Pearson, 3 for Gaussian noise; eq 13).
    pub kurtosis: Option<f64>,
    /// FM4 of the difference signal (eq 13).
    pub fm4: Option<f64>,
    /// M6A of the difference signal (eq 13).
    pub m6a: Option<f64>,
    /// M8A of the difference signal.
    pub m8a: Option<f64>,
    /// FM0 = peak-to-peak of the average / sum of mesh-harmonic amplitudes.
    pub fm0: Option<f64>,
    /// Energy ratio = RMS(difference) / RMS(regular).
    pub energy_ratio: Option<f64>,
    /// NA4 of the residual against the history (filled in by [`na4_series`]).
    pub na4: Option<f64>,
}

/// The keys of [`Indicators`] in report order.
pub const INDICATOR_KEYS: [&str; 10] = [
    "rms_raw",
    "rms",
    "crest_factor",
    "kurtosis",
    "fm4",
    "m6a",
    "m8a",
    "fm0",
    "energy_ratio",
    "na4",
];

/// An indicator's name as the literature writes it (for plots and tables).
pub fn indicator_name(key: &str) -> &'static str {
    match key {
        "rms_raw" => "RMS of the raw signal",
        "rms" => "RMS of the average",
        "crest_factor" => "crest factor",
        "kurtosis" => "Kurtosis",
        "fm4" => "FM4",
        "m6a" => "M6A",
        "m8a" => "M8A",
        "fm0" => "FM0",
        "energy_ratio" => "energy ratio",
        "na4" => "NA4",
        _ => "indicator",
    }
}

impl Indicators {
    /// The value under one of [`INDICATOR_KEYS`].
    pub fn get(&self, key: &str) -> Option<f64> {
        match key {
            "rms_raw" => self.rms_raw,
            "rms" => self.rms,
            "crest_factor" => self.crest_factor,
            "kurtosis" => self.kurtosis,
            "fm4" => self.fm4,
            "m6a" => self.m6a,
            "m8a" => self.m8a,
            "fm0" => self.fm0,
            "energy_ratio" => self.energy_ratio,
            "na4" => self.na4,
            _ => None,
        }
    }
}

/// Indicators of one record except NA4, plus the residual's moments NA4 needs.
pub fn record_indicators(
    raw: &[f64],
    average: &[f64],
    dec: &Decomposition,
) -> (Indicators, Moments) {
    let power = rms(average).map_or(0.0, |r| r * r);
    let asa = central_moments(average);
    let diff = central_moments(&dec.difference);
    let residual = central_moments(&dec.residual);
    let peak_to_peak = average.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - average.iter().copied().fold(f64::INFINITY, f64::min);
    let mesh_sum: f64 = dec.mesh_harmonic_amplitudes.iter().sum();
    let regular_rms = rms(&dec.regular).unwrap_or(0.0);
    let difference_rms = rms(&dec.difference).unwrap_or(0.0);
    let indicators = Indicators {
        rms_raw: rms(raw),
        rms: rms(average),
        crest_factor: crest_factor(average),
        kurtosis: asa.normalised_4th(power),
        fm4: diff.normalised_4th(power),
        m6a: diff.normalised_6th(power),
        m8a: diff.normalised_8th(power),
        fm0: (mesh_sum > 1e-12 * power.sqrt() && peak_to_peak.is_finite())
            .then(|| peak_to_peak / mesh_sum),
        energy_ratio: (regular_rms > 1e-12 * power.sqrt()).then(|| difference_rms / regular_rms),
        na4: None,
    };
    (indicators, residual)
}

/// NA4 of every record of a chronological history: m4 of record M's residual over the square
/// of the mean residual variance of records 1..=M (Zakrajsek; MATLAB `gearConditionMetrics`).
pub fn na4_series(residuals: &[Moments]) -> Vec<Option<f64>> {
    let mut sum_m2 = 0.0;
    residuals
        .iter()
        .enumerate()
        .map(|(i, r)| {
            sum_m2 += r.m2;
            na4_at(r, i + 1, sum_m2)
        })
        .collect()
}

/// NA4 of a record whose residual is `residual`, `count` records into its history with
/// `sum_m2` the total residual variance of those records (its own included).
pub fn na4_at(residual: &Moments, count: usize, sum_m2: f64) -> Option<f64> {
    let mean_var = sum_m2 / count.max(1) as f64;
    (mean_var > 0.0 && residual.n > 1).then(|| residual.m4 / (mean_var * mean_var))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::residual::{decompose, OrderFilter};
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use std::f64::consts::TAU;

    #[test]
    fn sine_closed_forms() {
        // A sine over whole periods: FM4 3/2, M6A 5/2, M8A 35/8, crest factor √2.
        let x: Vec<f64> = (0..4096)
            .map(|i| 2.0 * (5.0 * TAU * i as f64 / 4096.0 + 0.3).sin())
            .collect();
        let m = central_moments(&x);
        assert!((m.normalised_4th(1.0).unwrap() - 1.5).abs() < 1e-12);
        assert!((m.normalised_6th(1.0).unwrap() - 2.5).abs() < 1e-12);
        assert!((m.normalised_8th(1.0).unwrap() - 4.375).abs() < 1e-12);
        assert!((rms(&x).unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((crest_factor(&x).unwrap() - 2f64.sqrt()).abs() < 1e-3);
    }

    #[test]
    fn gaussian_closed_forms() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(42);
        let x: Vec<f64> = (0..2_000_000)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                3.0 + 0.5 * z
            })
            .collect();
        let m = central_moments(&x);
        // Standard errors at N = 2e6: about 0.0035, 0.06 and 0.8 for the 4th, 6th, 8th.
        assert!((m.normalised_4th(1.0).unwrap() - 3.0).abs() < 0.02);
        assert!((m.normalised_6th(1.0).unwrap() - 15.0).abs() < 0.4);
        assert!((m.normalised_8th(1.0).unwrap() - 105.0).abs() < 5.0);
        assert!((m.mean - 3.0).abs() < 2e-3);
    }

    #[test]
    fn eq13_prefactors_match_population_moments() {
        // Eq 13 as printed, with its N, N² prefactors, against the moment ratios.
        let d: Vec<f64> = (0..1000)
            .map(|i| ((i * 37) % 101) as f64 / 7.0 - 3.0)
            .collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let s = |p: i32| d.iter().map(|v| (v - mean).powi(p)).sum::<f64>();
        let fm4 = n * s(4) / s(2).powi(2);
        let m6a = n * n * s(6) / s(2).powi(3);
        let m8a = n.powi(3) * s(8) / s(2).powi(4);
        let m = central_moments(&d);
        assert!((m.normalised_4th(1.0).unwrap() - fm4).abs() < 1e-12 * fm4);
        assert!((m.normalised_6th(1.0).unwrap() - m6a).abs() < 1e-12 * m6a);
        assert!((m.normalised_8th(1.0).unwrap() - m8a).abs() < 1e-12 * m8a);
    }

    #[test]
    fn record_indicators_of_a_mesh_with_an_impulse() {
        let n = 1024;
        let mesh: Vec<f64> = (0..n)
            .map(|i| (24.0 * TAU * i as f64 / n as f64).sin())
            .collect();
        let mut x = mesh.clone();
        x[100] += 3.0;
        let dec = decompose(&x, &OrderFilter::paper(24.0)).unwrap();
        let (ind, _) = record_indicators(&x, &x, &dec);
        // The difference is (nearly) a lone impulse: FM4 far above 3.
        assert!(ind.fm4.unwrap() > 100.0);
        assert!(ind.m6a.unwrap() > ind.fm4.unwrap());
        // Mesh amplitude ≈ 1 (plus the impulse's share at order 24: 2·3/1024).
        let fm0 = ind.fm0.unwrap();
        let pp =
            x.iter().copied().fold(f64::MIN, f64::max) - x.iter().copied().fold(f64::MAX, f64::min);
        assert!((fm0 - pp / dec.mesh_harmonic_amplitudes.iter().sum::<f64>()).abs() < 1e-12);
        // A pure mesh has no difference signal: FM4 undefined, not 0 or infinite.
        let dec = decompose(&mesh, &OrderFilter::paper(24.0)).unwrap();
        let (ind, _) = record_indicators(&mesh, &mesh, &dec);
        assert_eq!(ind.fm4, None);
        assert_eq!(ind.m6a, None);
        assert!(ind.energy_ratio.unwrap() < 1e-9);
        assert!((ind.kurtosis.unwrap() - 1.5).abs() < 1e-9);
    }

    #[test]
    fn na4_uses_the_running_mean_variance() {
        let r = |m2: f64, m4: f64| Moments {
            n: 100,
            mean: 0.0,
            m2,
            m4,
            m6: 0.0,
            m8: 0.0,
        };
        let s = na4_series(&[r(1.0, 3.0), r(3.0, 27.0), r(2.0, 8.0)]);
        assert_eq!(s[0], Some(3.0));
        assert_eq!(s[1], Some(27.0 / 4.0));
        assert_eq!(s[2], Some(8.0 / 4.0));
        assert_eq!(na4_series(&[r(0.0, 0.0)]), vec![None]);
    }
}
