//! The shaft period of a record without an encoder, from the gear mesh and the kinematics.
//!
//! Searching successive revolutions for likeness ([`estimate_period`]) is ambiguous when the
//! mesh dominates the signal and is not an integer order of the shaft, as on a planetary
//! stage's sun: the paper's 13/62 stage has Z_s·Z_r/(Z_s+Z_r) = 10.7467 mesh events per sun
//! revolution (eqs 8-9), so near one revolution the autocorrelation peaks at 11 whole mesh
//! periods, 2.4 % off, and an average over that lag keeps the mesh and smears everything that
//! repeats with the sun, the carrier or a planet.
//!
//! Here the mesh period T_m is measured instead, where no neighbouring multiple competes, and
//! the period follows from the kinematics, T = mesh_order · T_m:
//! 1. the autocorrelation is searched within ±tolerance of the nominal mesh period and
//!    sharpened at 2, 4, 8 … mesh periods ([`estimate_period`] applied to T_m);
//! 2. the estimate is then refined on the spectral lines of the mesh: T_m maximises the
//!    energy Σ |Σ_n w[n] x[n] e^{−2πi q n / T_m}|² over the lines q = h + k·s (in mesh
//!    orders) of the first harmonics h and their sidebands k = −4…4 (Hann window w). The
//!    sideband spacing s is the modulating shaft's frequency over the mesh frequency: 1/Z_r
//!    on a planetary stage with a fixed ring, because a sensor on the ring or housing sees the
//!    mesh forces turn with the carrier. There the mesh harmonics themselves can vanish and
//!    the energy sits at h·Z_r ± 1, ± 2 … carrier orders (McFadden & Smith); in the carrier
//!    frame (a planet's mesh force) the sidebands are empty and harmless. Components that are
//!    not lines of the mesh (shaft lines, a planet's fault, noise) bias a correlation peak by
//!    a fraction of a sample; here they only leak through the window's sidelobes. The search
//!    is a golden section in a bracket of a quarter of the narrowest line's main lobe around
//!    step 1's value; a maximum on the bracket's edge means step 1 was too far off for the
//!    lobe, and step 1's value is kept.
//!
//! [`mesh_period_drift`] repeats step 2 on each half of the record. A speed that drifts makes
//! the halves differ, and an average over one constant period then slips against the record
//! by |T₂ − T₁|/T · len/(4T) mesh cycles at its ends; the analysis reports it.
//!
//! The precision matters: kurtosis-type indicators of a cracked planet live in the sharp
//! impulse content, hundreds of orders up, and a relative period error e shifts order q by
//! e·q·R cycles over R averaged revolutions.

use super::golden_section;
use super::period::{estimate_period, PeriodError, PeriodEstimate};
use super::spectrum::hann_periodic;

/// The least normalised autocorrelation at one mesh period for the mesh to define the period.
/// For a mesh line in uncorrelated noise the value is the mesh's share of the variance, so the
/// mesh must carry about a third of the signal's power or more.
pub const MIN_MESH_CORRELATION: f64 = 0.3;

/// Mesh harmonics used by the refinement (fewer when they would pass 0.45 of the sample rate).
pub const REFINE_HARMONICS: usize = 8;

/// Sidebands on each side of each harmonic used by the refinement.
const REFINE_SIDEBANDS: i32 = 4;

/// Samples used by the refinement: the centre of longer records (about 13 s at 20 kHz).
const REFINE_SAMPLES: usize = 1 << 18;

/// Samples used by the correlation search before the refinement (the centre of longer
/// records). Its error, about a tenth of a sample over half this span, stays far inside the
/// refinement's bracket (a quarter of a main lobe over [`REFINE_SAMPLES`]).
const COARSE_SAMPLES: usize = 1 << 21;

/// Estimates the period (samples per revolution of the shaft the nominal refers to) from the
/// mesh period: `mesh_order` mesh events per revolution (from the kinematics, need not be an
/// integer), `nominal` and `tolerance` as in [`estimate_period`], and `sideband_spacing` the
/// spacing of the mesh's sidebands in mesh orders (see the module's docs; 0 for none). The
/// tolerance stays below
/// one half, so the search around one mesh period cannot reach a neighbouring multiple. Fails
/// with [`PeriodError::WeakMesh`] when the autocorrelation at one mesh period is below
/// [`MIN_MESH_CORRELATION`].
pub fn estimate_period_from_mesh(
    channels: &[&[f64]],
    nominal: f64,
    tolerance: f64,
    mesh_order: f64,
    sideband_spacing: f64,
) -> Result<PeriodEstimate, PeriodError> {
    if !(mesh_order.is_finite() && mesh_order > 0.0) {
        return Err(PeriodError::BadParameter(format!(
            "the mesh order must be positive, got {mesh_order}"
        )));
    }
    let mesh_nominal = nominal / mesh_order;
    if !(mesh_nominal.is_finite() && mesh_nominal >= 4.0) {
        return Err(PeriodError::BadParameter(format!(
            "one mesh period would last {mesh_nominal:.2} samples (a revolution of {nominal:.1} samples over {mesh_order} mesh events), too few to measure it"
        )));
    }
    // Step 1 needs only to land inside step 2's bracket, which is set by step 2's own span:
    // the centre of a long record is enough.
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let span = len.min(COARSE_SAMPLES);
    let centre: Vec<&[f64]> = channels
        .iter()
        .map(|c| &c[(len - span) / 2..(len - span) / 2 + span])
        .collect();
    let mesh = estimate_period(&centre, mesh_nominal, tolerance)?;
    if mesh.correlation < MIN_MESH_CORRELATION {
        return Err(PeriodError::WeakMesh {
            mesh_period: mesh.period_samples,
            mesh_order,
            correlation: mesh.correlation,
            threshold: MIN_MESH_CORRELATION,
        });
    }
    let mesh_period = refine_on_lines(channels, mesh.period_samples, sideband_spacing)
        .unwrap_or(mesh.period_samples);
    Ok(PeriodEstimate {
        period_samples: mesh_period * mesh_order,
        nominal_samples: nominal,
        correlation: mesh.correlation,
        multiple_used: mesh.multiple_used,
        mesh_period_samples: Some(mesh_period),
    })
}

/// The mesh period of each half of a record, to tell whether its speed is steady enough for
/// an average over one constant period.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPeriodDrift {
    /// The whole record's mesh period (samples).
    pub whole: f64,
    /// Mesh period of the first and the second half, refined from `whole`; `None` for a half
    /// whose period lies beyond the refinement's bracket from `whole`.
    pub halves: [Option<f64>; 2],
    /// Samples in the record.
    pub len: usize,
}

impl MeshPeriodDrift {
    /// Mesh cycles by which a constant-period average slips against the record at its ends:
    /// |T₂ − T₁| / T · len / (4 T). `None` when a half could not be refined (the speed moved
    /// further still).
    pub fn slip_cycles(&self) -> Option<f64> {
        let [Some(a), Some(b)] = self.halves else {
            return None;
        };
        Some((b - a).abs() / self.whole * self.len as f64 / (4.0 * self.whole))
    }

    /// The share of its amplitude that a line of `order` mesh orders keeps in an average
    /// over one constant period: its phase slips linearly from −φ to +φ over the record
    /// (φ = order · slip), and the average of e^{iθ} over that range is sin(2πφ)/(2πφ).
    /// `None` as for [`Self::slip_cycles`].
    pub fn coherent_gain(&self, order: f64) -> Option<f64> {
        let phi = std::f64::consts::TAU * order * self.slip_cycles()?;
        Some(if phi == 0.0 { 1.0 } else { phi.sin() / phi })
    }
}

/// Refines the mesh period `whole` (samples) on each half of the record, as
/// [`estimate_period_from_mesh`] does on the whole.
pub fn mesh_period_drift(
    channels: &[&[f64]],
    whole: f64,
    sideband_spacing: f64,
) -> MeshPeriodDrift {
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let half = len / 2;
    let part = |range: std::ops::Range<usize>| -> Option<f64> {
        let parts: Vec<&[f64]> = channels.iter().map(|c| &c[range.clone()]).collect();
        refine_on_lines(&parts, whole, sideband_spacing)
    };
    MeshPeriodDrift {
        whole,
        halves: [part(0..half), part(half..2 * half)],
        len,
    }
}

/// The mesh period near `start` (samples) that maximises the energy of the mesh's lines
/// (harmonics and sidebands `sideband_spacing` apart, in mesh orders), or `None` when the
/// maximum lies on the bracket's edge.
fn refine_on_lines(channels: &[&[f64]], start: f64, sideband_spacing: f64) -> Option<f64> {
    let len = channels.iter().map(|c| c.len()).min()?;
    let used = len.min(REFINE_SAMPLES);
    let offset = (len - used) / 2;
    if !(sideband_spacing.is_finite() && (0.0..0.5).contains(&sideband_spacing))
        || (used as f64) < 4.0 * start
    {
        return None;
    }
    let sidebands = if sideband_spacing > 0.0 {
        REFINE_SIDEBANDS
    } else {
        0
    };
    // Lines in mesh orders, below 0.45 of the sample rate.
    let nyquist_orders = 0.45 * start;
    let lines: Vec<f64> = (1..=REFINE_HARMONICS)
        .flat_map(|h| (-sidebands..=sidebands).map(move |k| h as f64 + k as f64 * sideband_spacing))
        .filter(|&q| q > 0.0 && q < nyquist_orders)
        .collect();
    let highest = lines.iter().copied().fold(0.0, f64::max);
    if highest == 0.0 {
        return None;
    }
    // Hann-windowed, centred channels.
    let window = hann_periodic(used);
    let windowed: Vec<Vec<f64>> = channels
        .iter()
        .map(|c| {
            let c = &c[offset..offset + used];
            let mean = c.iter().sum::<f64>() / used as f64;
            c.iter().zip(&window).map(|(v, w)| w * (v - mean)).collect()
        })
        .collect();
    let energy = |period: f64| -> f64 { lines_energy(&windowed, &lines, period) };
    // A quarter of the narrowest main lobe (Hann: ±2 bins of the highest line).
    let half_width = 0.5 * start * start / (highest * used as f64);
    let (lo, hi) = (start - half_width, start + half_width);
    let best = golden_section::maximise(energy, lo, hi, half_width * 1e-5);
    let edge = 0.02 * (hi - lo);
    (best > lo + edge && best < hi - edge).then_some(best)
}

/// Multiply-adds (samples × lines) below which [`lines_energy`] stays on the calling thread:
/// about a millisecond of work, where starting a second thread (tens of microseconds, some
/// 25 evaluations per golden section) stops paying; the service's small records, analysed on
/// as many workers as there are cores, never gain from it.
const SPLIT_WORK: usize = 1 << 20;

/// Σ over channels and lines of the line's power at mesh period `period`, the lines split
/// between two threads when there is enough work ([`SPLIT_WORK`]).
fn lines_energy(windowed: &[Vec<f64>], lines: &[f64], period: f64) -> f64 {
    let omegas: Vec<f64> = lines
        .iter()
        .map(|q| std::f64::consts::TAU * q / period)
        .collect();
    let part = |omegas: &[f64]| -> f64 {
        let mut total = 0.0;
        for x in windowed {
            for group in omegas.chunks(LANES) {
                total += group_power(x, group);
            }
        }
        total
    };
    let samples: usize = windowed.iter().map(Vec::len).sum();
    if samples.saturating_mul(lines.len()) < SPLIT_WORK {
        return part(&omegas);
    }
    let (a, b) = omegas.split_at(omegas.len() / 2);
    std::thread::scope(|scope| {
        // A thread that cannot be started leaves its share to this one.
        let other = std::thread::Builder::new()
            .spawn_scoped(scope, || part(b))
            .ok();
        let mine = part(a);
        mine + match other {
            Some(h) => h.join().unwrap_or(f64::NAN),
            None => part(b),
        }
    })
}

/// Lines evaluated together in one pass over the signal.
const LANES: usize = 8;

/// Σ over `omegas` (at most [`LANES`] are used) of |Σ_n x[n] e^{−iωn}|², in one pass with
/// independent phasors (so that their recurrences overlap), each re-anchored every 1024
/// samples to stay exact.
fn group_power(x: &[f64], omegas: &[f64]) -> f64 {
    const ANCHOR: usize = 1024;
    let lanes = omegas.len().min(LANES);
    let mut step_c = [1.0; LANES];
    let mut step_s = [0.0; LANES];
    for (j, &w) in omegas.iter().take(lanes).enumerate() {
        (step_s[j], step_c[j]) = w.sin_cos();
    }
    let mut re = [0.0; LANES];
    let mut im = [0.0; LANES];
    for (block, chunk) in x.chunks(ANCHOR).enumerate() {
        let mut c = [0.0; LANES];
        let mut s = [0.0; LANES];
        for (j, &w) in omegas.iter().take(lanes).enumerate() {
            let (s0, c0) = (w * (block * ANCHOR) as f64).sin_cos();
            c[j] = c0;
            s[j] = -s0;
        }
        for &v in chunk {
            for j in 0..LANES {
                re[j] += v * c[j];
                im[j] += v * s[j];
                // (c + i s) · (cos ω − i sin ω)
                let nc = c[j] * step_c[j] + s[j] * step_s[j];
                s[j] = s[j] * step_c[j] - c[j] * step_s[j];
                c[j] = nc;
            }
        }
    }
    (0..lanes).map(|j| re[j] * re[j] + im[j] * im[j]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::TAU;

    const MESH_ORDER: f64 = 13.0 * 62.0 / 75.0;

    /// A planetary sun-shaft record without an encoder: mesh harmonics at 10.7467 events per
    /// sun revolution dominate, with a weak sun-synchronous line, a cracked-planet impulse every
    /// 24 mesh periods and noise.
    fn planetary_record(period: f64, n: usize, noise: f64) -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        (0..n)
            .map(|i| {
                let sun = TAU * i as f64 / period;
                let mesh = MESH_ORDER * sun;
                let planet = (mesh / 24.0).rem_euclid(TAU);
                mesh.sin()
                    + 0.4 * (2.0 * mesh + 0.3).cos()
                    + 0.2 * (sun + 1.0).sin()
                    + 0.8 * (-((planet - 2.0) / 0.03).powi(2)).exp()
                    + noise * (rng.gen::<f64>() - 0.5)
            })
            .collect()
    }

    #[test]
    fn mesh_period_resolves_the_planetary_ambiguity() {
        let period = 20_000.0 / 14.911;
        let x = planetary_record(period, 60_000, 0.3);
        // The revolution search locks onto 11 whole mesh periods, 2.4 % long.
        let by_revolution = estimate_period(&[&x], period, 0.05).unwrap();
        let eleven = 11.0 * period / MESH_ORDER;
        assert!(
            (by_revolution.period_samples - eleven).abs() < 0.05,
            "{by_revolution:?}"
        );
        // The kinematics remove the ambiguity. The precision is the noise's: for the mesh
        // fundamental alone the Cramér-Rao bound is about 4e-7 here.
        let e =
            estimate_period_from_mesh(&[&x], period * 1.03, 0.05, MESH_ORDER, 1.0 / 62.0).unwrap();
        assert!(
            ((e.period_samples - period) / period).abs() < 1e-6,
            "{e:?} against {period}"
        );
        let mesh = e.mesh_period_samples.unwrap();
        assert!((mesh * MESH_ORDER - e.period_samples).abs() < 1e-9);
        assert!(e.correlation > 0.5 && e.multiple_used >= 64, "{e:?}");
        assert_eq!(e.nominal_samples, period * 1.03);
    }

    #[test]
    fn harmonic_refinement_removes_the_correlation_bias() {
        // Nearly without noise, the sun line and the planet's impulse bias the correlation
        // peak; the energy of the mesh's lines does not see them.
        let period = 20_000.0 / 14.911;
        let x = planetary_record(period, 60_000, 1e-4);
        let mesh_true = period / MESH_ORDER;
        let coarse = estimate_period(&[&x], mesh_true * 0.98, 0.05).unwrap();
        let fine = refine_on_lines(&[&x], coarse.period_samples, 1.0 / 62.0).unwrap();
        let err = |p: f64| ((p - mesh_true) / mesh_true).abs();
        assert!(
            err(fine) < 1e-8 && err(fine) < 0.1 * err(coarse.period_samples),
            "coarse {} fine {}",
            err(coarse.period_samples),
            err(fine)
        );
        // A start outside the bracket's reach is left to the caller.
        assert!(refine_on_lines(&[&x], mesh_true * 1.001, 1.0 / 62.0).is_none());
    }

    #[test]
    fn drift_of_the_mesh_period_between_the_halves() {
        let period = 20_000.0 / 14.911;
        let mesh = period / MESH_ORDER;
        // Steady: both halves agree to far below a tenth of a mesh cycle over the record.
        let x = planetary_record(period, 60_000, 0.01);
        let d = mesh_period_drift(&[&x], mesh, 1.0 / 62.0);
        assert!(d.slip_cycles().unwrap() < 0.01, "{d:?}");
        // The speed steps by 0.02 % halfway: each half finds its own period, and the slip is
        // |ΔT|/T · len/(4T) = 2e-4 · 60000 / (4 · 124.8) = 0.024 mesh cycles.
        let mut y = planetary_record(period, 30_000, 0.01);
        let phase_end = 30_000.0 / period;
        let slower = period * 1.0002;
        y.extend((30_000..60_000).map(|i| {
            let sun = TAU * (phase_end + (i - 30_000) as f64 / slower);
            (MESH_ORDER * sun).sin() + 0.4 * (2.0 * MESH_ORDER * sun + 0.3).cos()
        }));
        let d = mesh_period_drift(&[&y], mesh * 1.0001, 1.0 / 62.0);
        let [a, b] = d.halves;
        assert!((a.unwrap() / mesh - 1.0).abs() < 2e-6, "{d:?}");
        assert!((b.unwrap() / mesh - 1.0002).abs() < 2e-6, "{d:?}");
        let slip = d.slip_cycles().unwrap();
        assert!((slip - 0.024).abs() < 0.002, "{slip}");
        // φ = 8 · 0.024 = 0.19 cycles at the 8th harmonic: sin(2πφ)/(2πφ) = 0.78.
        let gain = d.coherent_gain(8.0).unwrap();
        let phi = TAU * 8.0 * slip;
        assert!((gain - phi.sin() / phi).abs() < 1e-12 && (gain - 0.78).abs() < 0.04);
        // A step of 2 % leaves the bracket: no value, and no slip figure.
        let mut z = planetary_record(period, 30_000, 0.01);
        z.extend(planetary_record(period * 1.02, 30_000, 0.01));
        assert!(mesh_period_drift(&[&z], mesh, 1.0 / 62.0)
            .slip_cycles()
            .is_none());
    }

    #[test]
    fn harmonic_power_is_the_dtft() {
        let x: Vec<f64> = (0..5000).map(|n| (0.37 * n as f64 + 0.2).cos()).collect();
        let omega = 0.371;
        let (re, im) = x.iter().enumerate().fold((0.0, 0.0), |(re, im), (n, v)| {
            let (s, c) = (omega * n as f64).sin_cos();
            (re + v * c, im - v * s)
        });
        let direct = re * re + im * im;
        assert!((group_power(&x, &[omega]) - direct).abs() < 1e-9 * direct);
        // Lanes are independent: a group is the sum of its lines.
        let group = [0.2, 0.371, 1.1];
        let single: f64 = group.iter().map(|&w| group_power(&x, &[w])).sum();
        assert!((group_power(&x, &group) - single).abs() < 1e-9 * single);
    }

    #[test]
    fn a_weak_mesh_is_refused() {
        let period = 500.0;
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        // Shaft orders 1 and 3 in noise; no line at the assumed mesh order 10.7467.
        let x: Vec<f64> = (0..50_000)
            .map(|i| {
                let th = TAU * i as f64 / period;
                th.sin() + 0.5 * (3.0 * th).cos() + (rng.gen::<f64>() - 0.5)
            })
            .collect();
        let e = estimate_period_from_mesh(&[&x], period, 0.05, MESH_ORDER, 0.0).unwrap_err();
        assert!(
            matches!(e, PeriodError::WeakMesh { .. } | PeriodError::NoPeak { .. }),
            "{e:?}"
        );
        assert!(estimate_period_from_mesh(&[&x], period, 0.05, 0.0, 0.0).is_err());
        // 500 samples over 200 mesh events: 2.5 samples per mesh period.
        assert!(matches!(
            estimate_period_from_mesh(&[&x], period, 0.05, 200.0, 0.0),
            Err(PeriodError::BadParameter(_))
        ));
    }
}
