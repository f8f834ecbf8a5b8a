//! Free vibration of the linear planetary model of [`super::lin_parker`] (paper section 2.2,
//! eqs 4-5 at mean mesh stiffness; Lin & Parker 1999, "LP99").
//!
//! - [`natural_modes`]: `Ω_c = 0`, generalized symmetric eigenproblem `K φ = ω² M φ`, solved
//!   as `M^-1/2 K M^-1/2` (M is diagonal positive) with a symmetric eigensolver. Modes are
//!   mass-normalised and classified per LP99 into rotational, translational and planet modes.
//! - [`gyroscopic_frequencies`]: `Ω_c ≠ 0`, quadratic eigenproblem
//!   `(λ² M + λ Ω_c G + K_b + K_m − Ω_c² K_Ω) q = 0` solved in first-order state-space form.
//! - [`summarize`] / [`modal_summary`]: `{frequency_hz, kind, multiplicity}` for a JSON API.
//!
//! Deterministic (fixed algorithms, no randomness); no I/O.

use std::f64::consts::PI;

#[cfg(test)]
use nalgebra::Schur;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::lin_parker::{LinearModel, SystemMatrices};
use crate::field_error::FieldError;

/// Energy tolerance of the mode classification: a group of members "does not move" in a mode
/// when it carries at most this fraction of the mode's kinetic energy (`φᵀ M φ` split by DOF).
pub const KIND_ENERGY_TOL: f64 = 1e-6;

/// Relative tolerance within which natural frequencies are grouped as one multiple frequency.
pub const MULTIPLICITY_RTOL: f64 = 1e-6;

/// Eigenvalues `ω²` with `|ω²| ≤ ZERO_EIG_RTOL · max ω²` are rigid-body zeros (roundoff of the
/// symmetric solver is ~1e-15 relative). More negative values mean an unstable model.
/// This corresponds to frequencies below 1e-6 of the highest one.
pub const ZERO_EIG_RTOL: f64 = 1e-12;

/// Relative tolerance of the state-space eigenvalues (relative to the largest `|λ|`): an
/// eigenvalue with `|Im λ|` below it is non-oscillatory, one with `Re λ` above it is growing.
#[cfg(test)]
pub const STATE_EIG_RTOL: f64 = 1e-7;

const MAX_ITER: usize = 10_000;

/// Why a modal analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// The model is invalid (the error names the field).
    #[error(transparent)]
    Model(#[from] FieldError),
    /// The model has a negative stiffness direction or growing solutions.
    #[error("unstable configuration: {0}")]
    Unstable(String),
    /// The eigenvalue iteration did not converge.
    #[error("eigenvalue solver did not converge ({0})")]
    NoConvergence(&'static str),
}

/// LP99 mode type, from which members move (see [`KIND_ENERGY_TOL`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// Zero frequency (free rotation of the gear train when `k_su = k_cu = 0`, say).
    Rigid,
    /// Central members (carrier, ring, sun) only rotate; their translations carry no energy.
    Rotational,
    /// Central members only translate; their rotations carry no energy.
    Translational,
    /// Central members do not move; only the planets do.
    Planet,
    /// None of the above (e.g. unequally spaced planets, or an accidental coincidence of two
    /// frequencies of different kinds within [`MULTIPLICITY_RTOL`]).
    Mixed,
}

/// Fractions of a mode's kinetic energy (`Σ M_ii φ_i²`, normalised to 1) per body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyFractions {
    /// Carrier (translation + rotation).
    pub carrier: f64,
    /// Ring.
    pub ring: f64,
    /// Sun.
    pub sun: f64,
    /// Each planet, in order.
    pub planets: Vec<f64>,
    /// Translations (x, y) of carrier, ring and sun together.
    pub central_translation: f64,
    /// Rotations (u) of carrier, ring and sun together.
    pub central_rotation: f64,
}

impl EnergyFractions {
    /// From per-DOF energies (any positive scale; normalised here).
    fn from_dof_energy(e: &[f64]) -> Self {
        let total: f64 = e.iter().sum();
        let s = if total > 0.0 { 1.0 / total } else { 0.0 };
        let body = |b: usize| (e[3 * b] + e[3 * b + 1] + e[3 * b + 2]) * s;
        let n_planets = e.len() / 3 - 3;
        EnergyFractions {
            carrier: body(0),
            ring: body(1),
            sun: body(2),
            planets: (0..n_planets).map(|n| body(3 + n)).collect(),
            central_translation: (0..3).map(|b| e[3 * b] + e[3 * b + 1]).sum::<f64>() * s,
            central_rotation: (0..3).map(|b| e[3 * b + 2]).sum::<f64>() * s,
        }
    }

    /// LP99 kind of a non-zero-frequency mode (or degenerate subspace) with these fractions.
    fn kind(&self) -> ModeKind {
        let (t, r) = (self.central_translation, self.central_rotation);
        if t + r <= KIND_ENERGY_TOL {
            ModeKind::Planet
        } else if t <= KIND_ENERGY_TOL {
            ModeKind::Rotational
        } else if r <= KIND_ENERGY_TOL {
            ModeKind::Translational
        } else {
            ModeKind::Mixed
        }
    }
}

/// One natural mode at `Ω_c = 0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Natural frequency (Hz); exactly 0 for rigid-body modes.
    pub frequency_hz: f64,
    /// LP99 type, shared by all modes of a multiplicity group.
    pub kind: ModeKind,
    /// Index of the group of equal frequencies (0 = lowest) this mode belongs to.
    pub group: usize,
    /// Number of modes in the group.
    pub multiplicity: usize,
    /// Mode shape in the DOF order of [`LinearModel`], mass-normalised (`φᵀ M φ = 1`), sign
    /// fixed so that the largest component is positive. Within a multiple group the basis is
    /// one (deterministic) choice among all rotations.
    pub shape: Vec<f64>,
    /// Kinetic energy fractions of this mode per body.
    pub energy: EnergyFractions,
}

/// A distinct natural frequency with its kind and multiplicity (for a JSON API).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeGroup {
    /// Mean frequency of the group (Hz).
    pub frequency_hz: f64,
    /// LP99 type of the group's subspace.
    pub kind: ModeKind,
    /// Number of modes with this frequency.
    pub multiplicity: usize,
}

/// `M^-1/2` as a vector (M diagonal) and `K̃ = M^-1/2 K M^-1/2`.
fn scaled(mass: &DMatrix<f64>, k: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let mi = mass.diagonal().map(|m| 1.0 / m.sqrt());
    let kt = DMatrix::from_fn(k.nrows(), k.ncols(), |i, j| mi[i] * k[(i, j)] * mi[j]);
    (mi, kt)
}

/// Symmetrised copy (the assembly is symmetric to roundoff; the solver reads one triangle).
fn symmetrise(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Eigen-decomposition of `K̃` at `Ω_c = 0`.
#[derive(Debug)]
struct StaticEigen {
    /// `ω²` ascending, rigid-body zeros clamped to exactly 0.
    omega2: Vec<f64>,
    /// Orthonormal eigenvectors of `K̃` (columns, same order).
    vectors: DMatrix<f64>,
    /// Diagonal of `M^-1/2`.
    m_inv_sqrt: DVector<f64>,
}

/// Eigenvalues `ω²` (ascending, zeros clamped) and eigenvectors of `K̃` at `Ω_c = 0`.
fn static_eigen(s: &SystemMatrices) -> Result<StaticEigen, ModalError> {
    let (mi, kt) = scaled(&s.mass, &s.static_stiffness());
    let eig = SymmetricEigen::try_new(symmetrise(&kt), f64::EPSILON, MAX_ITER)
        .ok_or(ModalError::NoConvergence("symmetric eigenproblem"))?;
    let n = kt.nrows();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let max = eig.eigenvalues.iter().fold(0.0_f64, |m, &v| m.max(v.abs()));
    let tol = ZERO_EIG_RTOL * max;
    let mut lam = Vec::with_capacity(n);
    for &i in &order {
        let l = eig.eigenvalues[i];
        if l < -tol {
            let v = eig.eigenvectors.column(i);
            let body = (0..n / 3)
                .map(|b| (b, (0..3).map(|k| v[3 * b + k].powi(2)).sum::<f64>()))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0, |(b, _)| b);
            let name = match body {
                0 => "carrier".to_string(),
                1 => "ring".to_string(),
                2 => "sun".to_string(),
                p => format!("planet {}", p - 2),
            };
            return Err(ModalError::Unstable(format!(
                "stiffness matrix K_b + K_m is indefinite at Ω_c = 0 (eigenvalue ω² = {l:.6e} \
                 rad²/s², mode dominated by the {name}); check for negative stiffnesses"
            )));
        }
        lam.push(if l.abs() <= tol { 0.0 } else { l });
    }
    let vectors = DMatrix::from_fn(n, n, |i, j| eig.eigenvectors[(i, order[j])]);
    Ok(StaticEigen {
        omega2: lam,
        vectors,
        m_inv_sqrt: mi,
    })
}

fn frequency_hz(omega2: f64) -> f64 {
    omega2.max(0.0).sqrt() / (2.0 * PI)
}

/// Groups of indices of a sorted frequency list whose members lie within
/// [`MULTIPLICITY_RTOL`] of the group's first member.
fn groups(freqs: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for j in 1..=freqs.len() {
        if j == freqs.len() || freqs[j] - freqs[start] > MULTIPLICITY_RTOL * freqs[j].abs() {
            out.push(start..j);
            start = j;
        }
    }
    out
}

/// Natural modes at `Ω_c = 0` (the model's `carrier_speed_rad_per_s` is ignored), sorted by
/// ascending frequency: `3(N+3)` modes.
///
/// Rigid-body zeros are exactly 0 Hz (see [`ZERO_EIG_RTOL`]). Frequencies within
/// [`MULTIPLICITY_RTOL`] form one group; the group's kind is decided from the kinetic energy
/// of its whole subspace (the sum over its mass-orthonormal basis, which is the diagonal of the
/// subspace projector and so independent of the basis chosen within it). Because every unit
/// vector of the subspace has per-DOF energy at most that diagonal, the kind holds for every
/// combination of the group's modes.
pub fn natural_modes(model: &LinearModel) -> Result<Vec<Mode>, ModalError> {
    let s = model.matrices()?;
    let StaticEigen {
        omega2: lam,
        vectors: vecs,
        m_inv_sqrt: mi,
    } = static_eigen(&s)?;
    let n = lam.len();
    let freqs: Vec<f64> = lam.iter().map(|&l| frequency_hz(l)).collect();
    let mut modes = Vec::with_capacity(n);
    for (j, &f) in freqs.iter().enumerate() {
        let mut phi = vecs.column(j).into_owned();
        // Sign: largest component positive (first one on ties).
        let mut imax = 0;
        for i in 1..n {
            if phi[i].abs() > phi[imax].abs() {
                imax = i;
            }
        }
        if phi[imax] < 0.0 {
            phi.neg_mut();
        }
        let energy: Vec<f64> = phi.iter().map(|v| v * v).collect();
        modes.push(Mode {
            frequency_hz: f,
            kind: ModeKind::Mixed,
            group: 0,
            multiplicity: 1,
            shape: phi.iter().zip(mi.iter()).map(|(p, m)| p * m).collect(),
            energy: EnergyFractions::from_dof_energy(&energy),
        });
    }
    for (g, range) in groups(&freqs).into_iter().enumerate() {
        let mult = range.len();
        let kind = if freqs[range.start] == 0.0 {
            ModeKind::Rigid
        } else {
            let mut e = vec![0.0; n];
            for j in range.clone() {
                for (i, ei) in e.iter_mut().enumerate() {
                    *ei += vecs[(i, j)] * vecs[(i, j)];
                }
            }
            EnergyFractions::from_dof_energy(&e).kind()
        };
        for m in &mut modes[range] {
            m.kind = kind;
            m.group = g;
            m.multiplicity = mult;
        }
    }
    Ok(modes)
}

/// One entry per distinct frequency (group) of `modes` as returned by [`natural_modes`].
pub fn summarize(modes: &[Mode]) -> Vec<ModeGroup> {
    let mut out: Vec<ModeGroup> = Vec::new();
    let mut last_group = None;
    for m in modes {
        if last_group == Some(m.group) {
            if let Some(g) = out.last_mut() {
                g.frequency_hz += m.frequency_hz;
            }
        } else {
            out.push(ModeGroup {
                frequency_hz: m.frequency_hz,
                kind: m.kind,
                multiplicity: m.multiplicity,
            });
            last_group = Some(m.group);
        }
    }
    for g in &mut out {
        g.frequency_hz /= g.multiplicity as f64;
    }
    out
}

/// [`natural_modes`] followed by [`summarize`].
pub fn modal_summary(model: &LinearModel) -> Result<Vec<ModeGroup>, ModalError> {
    Ok(summarize(&natural_modes(model)?))
}

/// Natural frequencies (Hz, ascending, `3(N+3)` values) in the carrier frame at the model's
/// carrier speed `Ω_c`, with the Coriolis term `Ω_c G` and the centripetal softening
/// `−Ω_c² K_Ω`.
///
/// Method: with `q̃ = M^1/2 q`, the state `x = [q̃, q̃'/s]` obeys `x' = A x`,
/// `A = [[0, s I], [−K̃/s, −Ω_c G̃]]` (`s` = square root of the largest diagonal entry of
/// `K̃`, which balances the blocks); the eigenvalues of the real matrix `A` come from a real
/// Schur decomposition. Each oscillatory conjugate pair `σ ± iω` gives one frequency `ω/2π`.
///
/// Non-oscillatory eigenvalues (`|Im λ|` below [`STATE_EIG_RTOL`]) are reported as 0 Hz. Such
/// real pairs arise from the rigid-body modes of the static model: at `Ω_c ≠ 0` the centripetal
/// term `−Ω_c² K_Ω` acts on the planets' tangential motion of a free carrier rotation and turns
/// its zero into a slow real pair `±σ`, an artefact of the LP99 linearisation (it omits the
/// geometric stiffness of the centrifugal preload). More non-oscillatory modes than rigid-body
/// modes at `Ω_c = 0`, or any oscillatory eigenvalue with a growing real part, is reported as
/// [`ModalError::Unstable`].
#[cfg(test)]
pub fn gyroscopic_frequencies(model: &LinearModel) -> Result<Vec<f64>, ModalError> {
    let s = model.matrices()?;
    let n_rigid = static_eigen(&s)?
        .omega2
        .iter()
        .filter(|&&l| l == 0.0)
        .count();

    let (mi, kt) = scaled(&s.mass, &s.stiffness());
    let gs = s.gyroscopic_scaled();
    let gt = DMatrix::from_fn(gs.nrows(), gs.ncols(), |i, j| mi[i] * gs[(i, j)] * mi[j]);
    let n = kt.nrows();
    let dmax = kt.diagonal().iter().fold(0.0_f64, |m, &v| m.max(v.abs()));
    let sc = if dmax > 0.0 { dmax.sqrt() } else { 1.0 };
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = sc;
        for j in 0..n {
            a[(n + i, j)] = -kt[(i, j)] / sc;
            a[(n + i, n + j)] = -gt[(i, j)];
        }
    }
    let schur = Schur::try_new(a, f64::EPSILON, MAX_ITER)
        .ok_or(ModalError::NoConvergence("state-space Schur decomposition"))?;
    let ev = schur.complex_eigenvalues();
    let scale = ev.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
    let tol = STATE_EIG_RTOL * scale;
    let mut freqs = Vec::with_capacity(n);
    let mut n_real = 0usize;
    for z in ev.iter() {
        if z.im.abs() <= tol {
            n_real += 1;
            continue;
        }
        if z.re > tol {
            return Err(ModalError::Unstable(format!(
                "growing oscillation at Ω_c = {} rad/s: eigenvalue {:.6e} {:+.6e}i (1/s)",
                model.carrier_speed_rad_per_s, z.re, z.im
            )));
        }
        if z.im > 0.0 {
            freqs.push(z.im / (2.0 * PI));
        }
    }
    let n_zero = n.saturating_sub(freqs.len());
    if n_zero > n_rigid || 2 * freqs.len() + n_real != 2 * n {
        return Err(ModalError::Unstable(format!(
            "divergence at Ω_c = {} rad/s: {} non-oscillatory modes, {} rigid-body modes at \
             Ω_c = 0 (centripetal softening Ω_c² m exceeds a stiffness)",
            model.carrier_speed_rad_per_s, n_zero, n_rigid
        )));
    }
    freqs.extend(std::iter::repeat_n(0.0, n_zero));
    freqs.sort_by(f64::total_cmp);
    Ok(freqs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gear::lin_parker::{planet_dof, CARRIER_DOF};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Finds the group closest to `f` and checks kind, multiplicity and frequency (rtol).
    /// Returns the relative error.
    fn check(groups: &[ModeGroup], f: f64, kind: ModeKind, mult: usize, rtol: f64) -> f64 {
        let g = groups
            .iter()
            .filter(|g| g.kind == kind)
            .min_by(|a, b| {
                (a.frequency_hz - f)
                    .abs()
                    .total_cmp(&(b.frequency_hz - f).abs())
            })
            .unwrap_or_else(|| panic!("no {kind:?} mode near {f}"));
        let e = rel(g.frequency_hz, f);
        assert!(
            e <= rtol,
            "{f} Hz {kind:?}: got {} (rel {e:.2e})",
            g.frequency_hz
        );
        assert_eq!(g.multiplicity, mult, "{f} Hz {kind:?}");
        e
    }

    struct Published {
        rotational: [f64; 5],
        translational: [f64; 6],
        planet: [f64; 3],
    }

    fn lp99(n: usize) -> Published {
        match n {
            3 => Published {
                rotational: [1475.7, 1930.3, 2658.3, 7462.8, 11775.3],
                translational: [743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9],
                planet: [0.0; 3],
            },
            4 => Published {
                rotational: [1536.6, 1970.6, 2625.7, 7773.6, 13071.1],
                translational: [727.0, 1091.0, 1892.8, 2342.5, 7189.9, 10437.6],
                planet: [1808.2, 5963.8, 6981.7],
            },
            _ => Published {
                rotational: [1567.4, 2006.1, 2614.8, 8065.4, 14253.1],
                translational: [710.0, 1072.0, 1888.1, 2425.3, 7382.4, 11172.3],
                planet: [1808.2, 5963.8, 6981.7],
            },
        }
    }

    /// LP99 N = 3, 4, 5: every published frequency within 0.1 %, right kind and multiplicity.
    #[test]
    fn lin_parker_1999_published_frequencies() {
        for n in [3, 4, 5] {
            let model = LinearModel::lin_parker_1999(n);
            let modes = natural_modes(&model).unwrap();
            assert_eq!(modes.len(), 3 * n + 9);
            let groups = summarize(&modes);
            let p = lp99(n);
            assert_eq!(groups[0].kind, ModeKind::Rigid);
            assert_eq!(groups[0].multiplicity, 1);
            assert_eq!(groups[0].frequency_hz, 0.0);
            let mut worst: f64 = 0.0;
            for &f in &p.rotational {
                worst = worst.max(check(&groups, f, ModeKind::Rotational, 1, 1e-3));
            }
            for &f in &p.translational {
                worst = worst.max(check(&groups, f, ModeKind::Translational, 2, 1e-3));
            }
            if n > 3 {
                for &f in &p.planet {
                    worst = worst.max(check(&groups, f, ModeKind::Planet, n - 3, 1e-3));
                }
            }
            let count = |k| groups.iter().filter(|g| g.kind == k).count();
            assert_eq!(count(ModeKind::Rotational), 5);
            assert_eq!(count(ModeKind::Translational), 6);
            assert_eq!(count(ModeKind::Planet), if n > 3 { 3 } else { 0 });
            assert_eq!(count(ModeKind::Mixed), 0);
            eprintln!("LP99 N = {n}: max relative error {worst:.2e}");
        }
    }

    fn cp2012(n: usize) -> Vec<(f64, usize)> {
        if n == 3 {
            vec![
                (0.7432, 2),
                (0.9296, 1),
                (1.018, 2),
                (1.090, 1),
                (1.265, 2),
                (1.358, 1),
                (1.487, 2),
                (1.931, 1),
                (4.976, 2),
                (5.566, 1),
                (6.282, 2),
                (7.741, 1),
            ]
        } else {
            vec![
                (0.7199, 2),
                (0.9077, 1),
                (0.9617, 1),
                (1.001, 2),
                (1.046, 1),
                (1.317, 2),
                (1.317, 1),
                (1.481, 2),
                (2.013, 1),
                (4.320, 1),
                (5.153, 2),
                (5.672, 1),
                (5.809, 1),
                (6.488, 2),
                (8.383, 1),
            ]
        }
    }

    /// One unit of the 4th significant figure of `x`.
    fn unit4(x: f64) -> f64 {
        10f64.powf(x.abs().log10().floor() - 3.0)
    }

    /// Cooley & Parker 2012, non-dimensional frequencies ω/√(k_p/m_p) to 4 significant figures,
    /// with the published multiplicities and kinds.
    ///
    /// Two published N = 4 values are not the 4-figure rounding of what this assembly gives:
    /// 1.0454966 (published 1.046) and 2.0124944 (published 2.013). Both lie 0.003 % below a
    /// rounding midpoint, as if the table had been rounded from 5 figures (1.0455, 2.0125), so
    /// the test accepts half a unit of the 4th figure plus 2 % of a unit, and pins those two.
    #[test]
    fn cooley_parker_2012_frequencies() {
        for n in [3, 4] {
            let model = LinearModel::cooley_parker_2012(n);
            let w0 = (model.planet.bearing_n_per_m / model.planet.mass_kg).sqrt();
            let modes = natural_modes(&model).unwrap();
            assert_eq!(modes.len(), 3 * n + 9);
            let mut want = Vec::new();
            for (f, mult) in cp2012(n) {
                want.extend(std::iter::repeat_n((f, mult), mult));
            }
            assert_eq!(modes.len(), want.len());
            let mut off_rounding = Vec::new();
            for (m, &(w, mult)) in modes.iter().zip(&want) {
                let g = 2.0 * PI * m.frequency_hz / w0;
                let u = unit4(w);
                assert!(
                    (g - w).abs() <= 0.52 * u,
                    "CP2012 N = {n}: {g} vs published {w}"
                );
                if (g - w).abs() > 0.5 * u {
                    off_rounding.push(w);
                }
                assert_eq!(m.multiplicity, mult, "CP2012 N = {n}: {w}");
                let planet = n == 4 && [0.9617, 4.320, 5.672].contains(&w);
                let kind = match (mult, planet) {
                    (2, _) => ModeKind::Translational,
                    (_, true) => ModeKind::Planet,
                    _ => ModeKind::Rotational,
                };
                assert_eq!(m.kind, kind, "CP2012 N = {n}: {w}");
            }
            let expected_off: &[f64] = if n == 4 { &[1.046, 2.013] } else { &[] };
            assert_eq!(off_rounding, expected_off, "CP2012 N = {n}");
            // No rigid mode: every support is present.
            assert!(modes.iter().all(|m| m.frequency_hz > 0.0));
        }
    }

    fn planet_freqs(model: &LinearModel) -> Vec<f64> {
        summarize(&natural_modes(model).unwrap())
            .into_iter()
            .filter(|g| g.kind == ModeKind::Planet)
            .map(|g| g.frequency_hz)
            .collect()
    }

    /// LP99: planet-mode frequencies do not depend on central-member parameters or on N.
    #[test]
    fn planet_modes_independent_of_central_members() {
        let base = LinearModel::lin_parker_1999(4);
        let f0 = planet_freqs(&base);
        assert_eq!(f0.len(), 3);
        let mut m = base.clone();
        m.sun.mass_kg *= 3.0;
        m.ring.mass_kg *= 0.5;
        m.carrier.mass_kg *= 1.7;
        m.carrier.inertia_over_r2_kg *= 2.5;
        let f1 = planet_freqs(&m);
        for (a, b) in f0.iter().zip(&f1) {
            assert!(rel(*a, *b) < 1e-9, "{f0:?} vs {f1:?}");
        }
        let f5 = planet_freqs(&LinearModel::lin_parker_1999(5));
        let f6 = planet_freqs(&LinearModel::lin_parker_1999(6));
        for (a, b) in f0.iter().zip(&f5).chain(f0.iter().zip(&f6)) {
            assert!(rel(*a, *b) < 1e-9);
        }
        let g6 = modal_summary(&LinearModel::lin_parker_1999(6)).unwrap();
        assert!(g6
            .iter()
            .filter(|g| g.kind == ModeKind::Planet)
            .all(|g| g.multiplicity == 3));
    }

    /// Mode counts 6 + 12 + 3(N−3) with exactly one zero when k_su = k_cu = 0.
    #[test]
    fn mode_counts_and_rigid_mode() {
        for n in 3..=7 {
            let modes = natural_modes(&LinearModel::lin_parker_1999(n)).unwrap();
            let count = |k| modes.iter().filter(|m| m.kind == k).count();
            assert_eq!(modes.len(), 6 + 12 + 3 * (n - 3));
            assert_eq!(count(ModeKind::Rigid), 1);
            assert_eq!(count(ModeKind::Rotational), 5);
            assert_eq!(count(ModeKind::Translational), 12);
            assert_eq!(count(ModeKind::Planet), 3 * (n - 3));
            assert_eq!(modes[0].frequency_hz, 0.0);
            // The rigid mode: central members do not translate, energies sum to 1.
            let e = &modes[0].energy;
            assert!(e.central_translation < 1e-12);
            let total = e.carrier + e.ring + e.sun + e.planets.iter().sum::<f64>();
            assert!((total - 1.0).abs() < 1e-12);
        }
        // With a carrier torsional support the zero disappears.
        let mut m = LinearModel::lin_parker_1999(4);
        m.carrier.torsional_n_per_m = 1e8;
        assert!(natural_modes(&m).unwrap()[0].frequency_hz > 1.0);
        // With the ring also free there are two zeros: ring and the sun-carrier train.
        m.carrier.torsional_n_per_m = 0.0;
        m.ring.torsional_n_per_m = 0.0;
        let modes = natural_modes(&m).unwrap();
        assert_eq!(
            modes.iter().filter(|x| x.kind == ModeKind::Rigid).count(),
            2
        );
        assert_eq!(modes[0].multiplicity, 2);
    }

    /// Shapes are mass-normalised and M-orthogonal, and satisfy K φ = ω² M φ.
    #[test]
    fn shapes_mass_normalised() {
        let model = LinearModel::lin_parker_1999(4);
        let s = model.matrices().unwrap();
        let k = s.static_stiffness();
        let modes = natural_modes(&model).unwrap();
        let knorm = k.norm();
        let phi = DMatrix::from_fn(21, 21, |i, j| modes[j].shape[i]);
        let g = phi.transpose() * &s.mass * &phi;
        assert!((g - DMatrix::identity(21, 21)).abs().max() < 1e-10);
        for m in &modes {
            let q = DVector::from_vec(m.shape.clone());
            let w2 = (2.0 * PI * m.frequency_hz).powi(2);
            let r = &k * &q - (&s.mass * &q) * w2;
            assert!(r.norm() <= 1e-12 * knorm * q.norm(), "{}", r.norm());
        }
    }

    /// Rotating a degenerate pair's basis does not change its classification: the kind is
    /// computed from the subspace projector, and every rotated vector satisfies it.
    #[test]
    fn degenerate_pair_classification_is_rotation_invariant() {
        let model = LinearModel::lin_parker_1999(4);
        let modes = natural_modes(&model).unwrap();
        let md = model.mass_diagonal_kg().unwrap();
        for pair in modes.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if a.group != b.group || a.multiplicity != 2 {
                continue;
            }
            for k in 0..12 {
                let t = k as f64 * PI / 12.0 + 0.1;
                let v: Vec<f64> = a
                    .shape
                    .iter()
                    .zip(&b.shape)
                    .map(|(x, y)| t.cos() * x + t.sin() * y)
                    .collect();
                let e: Vec<f64> = v.iter().zip(&md).map(|(x, m)| m * x * x).collect();
                let kind = EnergyFractions::from_dof_energy(&e).kind();
                assert_eq!(kind, a.kind, "{} Hz rotated by {t}", a.frequency_hz);
            }
        }
    }

    /// 13/24/62 stage with the assemblable angles 0, 91.2, 182.4, 268.8°: planet and
    /// translational degeneracies split and some modes become mixed.
    #[test]
    fn unequal_spacing_gives_mixed_modes() {
        let mut m = LinearModel::lin_parker_1999(4);
        m.planet_angles_rad = [0.0_f64, 91.2, 182.4, 268.8]
            .iter()
            .map(|a| a.to_radians())
            .collect();
        let groups = modal_summary(&m).unwrap();
        assert!(groups.iter().any(|g| g.kind == ModeKind::Mixed));
        let total: usize = groups.iter().map(|g| g.multiplicity).sum();
        assert_eq!(total, 21);
        // Near the equally spaced values: the lowest non-zero frequency moves only a little.
        assert!(rel(groups[1].frequency_hz, 727.3) < 0.02);
    }

    /// Gyroscopic regression (own computation): N = 4 at 1000 and 5000 rpm.
    #[test]
    fn gyroscopic_regression() {
        let cases = [
            (1000.0, [711.9, 742.6, 1079.7, 1102.5]),
            (5000.0, [649.7, 803.0, 1033.0, 1147.2]),
        ];
        for (rpm, want) in cases {
            let mut m = LinearModel::lin_parker_1999(4);
            m.carrier_speed_rad_per_s = rpm * 2.0 * PI / 60.0;
            let f = gyroscopic_frequencies(&m).unwrap();
            assert_eq!(f.len(), 21);
            assert_eq!(f[0], 0.0, "rigid mode reported as 0 Hz: {f:?}");
            for w in want {
                let e = f.iter().map(|g| rel(*g, w)).fold(f64::INFINITY, f64::min);
                assert!(e < 5e-3, "{rpm} rpm: {w} Hz not found in {f:?}");
            }
            // Planet modes essentially unchanged.
            for w in [1808.2, 5963.8, 6981.7] {
                let e = f.iter().map(|g| rel(*g, w)).fold(f64::INFINITY, f64::min);
                assert!(e < 1e-2, "{rpm} rpm: planet {w} Hz moved: {f:?}");
            }
        }
    }

    /// At Ω_c → 0 the state-space solver agrees with the symmetric one.
    #[test]
    fn gyroscopic_limit_equals_static() {
        for model in [
            LinearModel::lin_parker_1999(4),
            LinearModel::lin_parker_1999(5),
            LinearModel::cooley_parker_2012(3),
        ] {
            let f0: Vec<f64> = natural_modes(&model)
                .unwrap()
                .iter()
                .map(|m| m.frequency_hz)
                .collect();
            for w in [0.0, 1e-4] {
                let mut m = model.clone();
                m.carrier_speed_rad_per_s = w;
                let f = gyroscopic_frequencies(&m).unwrap();
                assert_eq!(f.len(), f0.len());
                for (a, b) in f.iter().zip(&f0) {
                    assert!((a - b).abs() <= 1e-6 * b.max(1.0), "Ω = {w}: {a} vs {b}");
                }
            }
        }
    }

    /// At unrealistic speeds (here ~95 000 rpm, where Ω_c² m_p approaches k_p) the LP99 model
    /// flutters; this is reported as an error, while 3000 rad/s is still stable.
    #[test]
    fn gyroscopic_instability_is_an_error() {
        let mut m = LinearModel::lin_parker_1999(4);
        m.carrier_speed_rad_per_s = 3.0e3;
        assert_eq!(gyroscopic_frequencies(&m).unwrap().len(), 21);
        m.carrier_speed_rad_per_s = 1.0e4;
        let e = gyroscopic_frequencies(&m).unwrap_err();
        assert!(matches!(e, ModalError::Unstable(_)), "{e}");
        assert!(e.to_string().contains("10000 rad/s"), "{e}");
    }

    /// A negative stiffness direction (not reachable through a validated model, whose
    /// stiffnesses are >= 0, but guarded) is an error naming the dominant body.
    #[test]
    fn indefinite_stiffness_is_an_error() {
        let mut s = LinearModel::lin_parker_1999(4).matrices().unwrap();
        let i = crate::gear::lin_parker::SUN_DOF;
        s.mesh_stiffness[(i, i)] -= 1e10;
        let e = static_eigen(&s).unwrap_err();
        assert!(matches!(e, ModalError::Unstable(_)), "{e}");
        assert!(e.to_string().contains("sun"), "{e}");
    }

    #[test]
    fn errors_name_the_field() {
        let mut m = LinearModel::lin_parker_1999(4);
        m.sun.mass_kg = 0.0;
        let e = natural_modes(&m).unwrap_err();
        assert!(e.to_string().contains("sun.mass_kg"), "{e}");
        let mut m = LinearModel::lin_parker_1999(4);
        m.planet.inertia_over_r2_kg = f64::NAN;
        let e = gyroscopic_frequencies(&m).unwrap_err();
        assert!(e.to_string().contains("planet.inertia_over_r2_kg"), "{e}");
        let mut m = LinearModel::lin_parker_1999(4);
        m.sun_mesh_n_per_m.pop();
        let e = modal_summary(&m).unwrap_err();
        assert!(e.to_string().contains("sun_mesh_n_per_m"), "{e}");
        let mut m = LinearModel::lin_parker_1999(4);
        m.carrier.mass_kg = -3.0;
        assert!(natural_modes(&m)
            .unwrap_err()
            .to_string()
            .contains("carrier.mass_kg"));
    }

    #[test]
    fn deterministic_and_serialisable() {
        let m = LinearModel::lin_parker_1999(4);
        let a = natural_modes(&m).unwrap();
        let b = natural_modes(&m).unwrap();
        assert_eq!(a, b);
        let j = serde_json::to_value(summarize(&a)).unwrap();
        assert_eq!(j[0]["kind"], "rigid");
        assert!(j[1]["frequency_hz"].as_f64().unwrap() > 700.0);
        // The shape of the rigid mode turns the carrier.
        assert!(a[0].shape[CARRIER_DOF + 2].abs() > 0.0);
        assert!(a[0].shape[planet_dof(0) + 1].abs() > 0.0);
    }
}
