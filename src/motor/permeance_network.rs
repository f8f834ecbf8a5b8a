//! The magnetic equivalent circuit (permeance network) of the slotted machine (paper eq 3)
//! and its solution for the tooth fluxes at a rotor position.
//!
//! # Network
//! Nodes (magnetic scalar potentials M of eq 3):
//!
//! | nodes | count | eq 3 name |
//! |---|---|---|
//! | stator yoke, at each tooth root | S | sb |
//! | stator tooth tips | S | st |
//! | rotor tooth tips | R | rt |
//! | rotor yoke, at each tooth root | R | rb |
//!
//! Branches: stator yoke segments between adjacent roots; stator tooth bodies (root to tip)
//! carrying the winding's MMF source of that tooth; slot leakage between adjacent stator tips
//! (μ₀L(h/3w + h₀/w₀): conductors spread over the slot depth, plus the opening); the air-gap
//! permeances between every stator tip and every rotor tip (eq 2, [`AirGapPermeance`]);
//! rotor slot leakage between adjacent rotor tips; rotor tooth bodies (tip to root) carrying
//! the MMF of the rotor loop around that tooth; rotor yoke segments. Iron is linear with
//! relative permeability μ_r (P = μ_r μ₀ A/ℓ).
//!
//! Every source drives flux radially inward, towards the shaft: a current in +z at the same
//! angle on the stator or the rotor then drives the same air-gap MMF, as Ampère's law says.
//!
//! # Solution
//! With branch flux Φ = P (M_from − M_to + F) and flux conservation at every node,
//! A M = −E F, and the tooth fluxes are Φ_t = Eᵀ M + P_t F. So Φ_t = G F with
//! G = P_t − Eᵀ A⁻¹ E, symmetric. Only the air-gap block of A depends on the rotor position:
//! the yoke nodes are eliminated once (Schur complement), leaving a system on the S + R tip
//! nodes per position. Its derivative follows from the same factorisation:
//! ∂G/∂θ = Xᵀ (∂A/∂θ) X with X = S(θ)⁻¹ Ẽ, a sum over the air-gap branches. The network
//! floats, so one stator tip is the reference potential.

use nalgebra::{Cholesky, DMatrix, Dyn};

use super::air_gap_permeance::{wrap_angle, AirGapPermeance};
use super::design::{MotorDesign, MU_0};
use std::f64::consts::PI;

/// An air-gap branch at one rotor angle: (stator tooth, rotor tooth, P (H), ∂P/∂θ (H/rad)).
pub type GapBranch = (usize, usize, f64, f64);

/// The network's constant part, reduced to the tooth tips.
pub struct PermeanceNetwork {
    stator_teeth: usize,
    rotor_teeth: usize,
    gap: AirGapPermeance,
    /// G₀ = P_t − E_Iᵀ A_II⁻¹ E_I (sources × sources).
    g0: DMatrix<f64>,
    /// S₀ = A_PP − A_PI A_II⁻¹ A_IP over the tips (without the air gap).
    s0: DMatrix<f64>,
    /// Ẽ = E_P − A_PI A_II⁻¹ E_I (tips × sources).
    e_tilde: DMatrix<f64>,
    /// The branch permeances, for reports (H).
    pub permeances: BranchPermeances,
}

/// The constant permeances of the network (H).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPermeances {
    /// One stator tooth body.
    pub stator_tooth_h: f64,
    /// One stator yoke segment.
    pub stator_yoke_h: f64,
    /// Slot leakage between adjacent stator tips.
    pub stator_slot_leakage_h: f64,
    /// One rotor tooth body.
    pub rotor_tooth_h: f64,
    /// One rotor yoke segment.
    pub rotor_yoke_h: f64,
    /// Slot leakage between adjacent rotor tips.
    pub rotor_slot_leakage_h: f64,
}

impl BranchPermeances {
    /// From a validated design.
    pub fn new(d: &MotorDesign) -> BranchPermeances {
        let mu_fe = d.iron_relative_permeability * MU_0;
        let l = d.stack_length_m;
        let s = d.stator_slots as f64;
        let r = d.rotor_bars as f64;
        let stator_yoke_mid = 0.5 * d.stator_outer_diameter_m - 0.5 * d.stator_yoke_height_m();
        let rotor_yoke_mid = 0.5 * d.shaft_diameter_m + 0.5 * d.rotor_yoke_height_m();
        BranchPermeances {
            stator_tooth_h: mu_fe * d.stator_tooth_width_m() * l / d.stator_tooth_length_m(),
            stator_yoke_h: mu_fe * d.stator_yoke_height_m() * l / (2.0 * PI * stator_yoke_mid / s),
            stator_slot_leakage_h: MU_0
                * l
                * (d.stator_slot_depth_m / (3.0 * d.stator_slot_width_m)
                    + d.stator_slot_opening_depth_m / d.stator_slot_opening_m),
            rotor_tooth_h: mu_fe * d.rotor_tooth_width_m() * l / d.rotor_tooth_length_m(),
            rotor_yoke_h: mu_fe * d.rotor_yoke_height_m() * l / (2.0 * PI * rotor_yoke_mid / r),
            rotor_slot_leakage_h: MU_0
                * l
                * (d.rotor_bar_depth_m / (3.0 * d.rotor_bar_width_m)
                    + d.rotor_slot_opening_depth_m / d.rotor_slot_opening_m),
        }
    }
}

/// Tooth-source flux response at one rotor position: Φ_t = G F (sources ordered stator teeth
/// then rotor teeth), and ∂G/∂θ (per rad of rotor angle).
pub struct ToothResponse {
    /// G (H).
    pub g: DMatrix<f64>,
    /// ∂G/∂θ (H/rad).
    pub dg: DMatrix<f64>,
}

/// Adds a branch between nodes `a` and `b` (flux a → b) with permeance `p` and optional
/// source `f` to the nodal matrix A and source matrix E.
fn add_branch(
    a_mat: &mut DMatrix<f64>,
    e_mat: &mut DMatrix<f64>,
    pt: &mut [f64],
    (a, b): (usize, usize),
    p: f64,
    source: Option<usize>,
) {
    a_mat[(a, a)] += p;
    a_mat[(b, b)] += p;
    a_mat[(a, b)] -= p;
    a_mat[(b, a)] -= p;
    if let Some(f) = source {
        e_mat[(a, f)] += p;
        e_mat[(b, f)] -= p;
        pt[f] = p;
    }
}

impl PermeanceNetwork {
    /// Builds and reduces the constant part of a validated design's network.
    pub fn new(d: &MotorDesign) -> PermeanceNetwork {
        let ns = d.stator_slots;
        let nr = d.rotor_bars;
        let perm = BranchPermeances::new(d);
        // Node numbering: internal (stator yoke 0..ns, rotor yoke ns..ns+nr), then ports
        // (stator tips, rotor tips).
        let n_int = ns + nr;
        let n_port = ns + nr;
        let n = n_int + n_port;
        let sy = |k: usize| k % ns;
        let ry = |j: usize| ns + j % nr;
        let st = |k: usize| n_int + k % ns;
        let rt = |j: usize| n_int + ns + j % nr;
        let nf = ns + nr;
        let mut a = DMatrix::<f64>::zeros(n, n);
        let mut e = DMatrix::<f64>::zeros(n, nf);
        let mut pt = vec![0.0; nf];
        for k in 0..ns {
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (sy(k), sy(k + 1)),
                perm.stator_yoke_h,
                None,
            );
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (sy(k), st(k)),
                perm.stator_tooth_h,
                Some(k),
            );
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (st(k), st(k + 1)),
                perm.stator_slot_leakage_h,
                None,
            );
        }
        for j in 0..nr {
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (ry(j), ry(j + 1)),
                perm.rotor_yoke_h,
                None,
            );
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (rt(j), ry(j)),
                perm.rotor_tooth_h,
                Some(ns + j),
            );
            add_branch(
                &mut a,
                &mut e,
                &mut pt,
                (rt(j), rt(j + 1)),
                perm.rotor_slot_leakage_h,
                None,
            );
        }
        let a_ii = a.view((0, 0), (n_int, n_int)).into_owned();
        let a_ip = a.view((0, n_int), (n_int, n_port)).into_owned();
        let a_pp = a.view((n_int, n_int), (n_port, n_port)).into_owned();
        let e_i = e.rows(0, n_int).into_owned();
        let e_p = e.rows(n_int, n_port).into_owned();
        let chol = a_ii
            .cholesky()
            .expect("the yoke block is positive definite: every yoke node reaches a tooth");
        let inv_a_ip = chol.solve(&a_ip);
        let inv_e_i = chol.solve(&e_i);
        let s0 = &a_pp - a_ip.transpose() * &inv_a_ip;
        let e_tilde = &e_p - a_ip.transpose() * &inv_e_i;
        let g0 =
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(pt)) - e_i.transpose() * inv_e_i;
        PermeanceNetwork {
            stator_teeth: ns,
            rotor_teeth: nr,
            gap: AirGapPermeance::new(d),
            g0,
            s0,
            e_tilde,
            permeances: perm,
        }
    }

    /// Angle of stator tooth k's centre (rad).
    pub fn stator_tooth_angle(&self, k: usize) -> f64 {
        (k as f64 + 0.5) * 2.0 * PI / self.stator_teeth as f64
    }

    /// Angle of rotor tooth j's centre at rotor angle θ (rad).
    pub fn rotor_tooth_angle(&self, theta: f64, j: usize) -> f64 {
        theta + (j as f64 + 0.5) * 2.0 * PI / self.rotor_teeth as f64
    }

    /// Every air-gap branch with a non-zero permeance or slope at rotor angle θ:
    /// (stator tooth, rotor tooth, P, ∂P/∂θ).
    pub fn gap_branches(&self, theta: f64) -> Vec<GapBranch> {
        let mut out = Vec::new();
        for k in 0..self.stator_teeth {
            let ak = self.stator_tooth_angle(k);
            for j in 0..self.rotor_teeth {
                let phi = wrap_angle(self.rotor_tooth_angle(theta, j) - ak);
                if phi.abs() < self.gap.reach_rad {
                    let (p, dp) = self.gap.value_and_slope(phi);
                    // φ grows with θ one for one.
                    out.push((k, j, p, dp));
                }
            }
        }
        out
    }

    /// The tip network at rotor angle θ, factorised, with its air-gap branches. Stator tip 0
    /// is the reference potential: its row and column are dropped.
    fn tip_system(&self, theta: f64) -> (Cholesky<f64, Dyn>, Vec<GapBranch>) {
        let ns = self.stator_teeth;
        let n_port = ns + self.rotor_teeth;
        let mut s = self.s0.clone();
        let branches = self.gap_branches(theta);
        for &(k, j, p, _) in &branches {
            let (a, b) = (k, ns + j);
            s[(a, a)] += p;
            s[(b, b)] += p;
            s[(a, b)] -= p;
            s[(b, a)] -= p;
        }
        let reduced = s.view((1, 1), (n_port - 1, n_port - 1)).into_owned();
        let chol = reduced
            .cholesky()
            .expect("the tip network is connected through the gap, so positive definite");
        (chol, branches)
    }

    /// Solves the network at rotor angle θ (rad).
    pub fn solve(&self, theta: f64) -> ToothResponse {
        let ns = self.stator_teeth;
        let n_port = ns + self.rotor_teeth;
        let (chol, branches) = self.tip_system(theta);
        let e_red = self.e_tilde.rows(1, n_port - 1).into_owned();
        let x_red = chol.solve(&e_red);
        let g = &self.g0 - e_red.transpose() * &x_red;
        // ∂G/∂θ = Σ_branches ∂P/∂θ (x_a − x_b)ᵀ (x_a − x_b), rows of X (row 0 is zero).
        let nf = self.g0.ncols();
        let mut dg = DMatrix::<f64>::zeros(nf, nf);
        let mut w = vec![0.0; nf];
        for &(k, j, _, dp) in &branches {
            if dp == 0.0 {
                continue;
            }
            let (a, b) = (k, ns + j);
            for (f, wf) in w.iter_mut().enumerate() {
                let xa = if a == 0 { 0.0 } else { x_red[(a - 1, f)] };
                let xb = if b == 0 { 0.0 } else { x_red[(b - 1, f)] };
                *wf = xa - xb;
            }
            for c in 0..nf {
                let wc = dp * w[c];
                if wc == 0.0 {
                    continue;
                }
                for r in 0..nf {
                    dg[(r, c)] += wc * w[r];
                }
            }
        }
        ToothResponse { g, dg }
    }

    /// Co-energy torque at rotor angle θ for tooth sources F (A-turns): Σ ½ F_ag² ∂P/∂θ over
    /// the air-gap branches, F_ag the MMF drop across each.
    /// Used to check the tabulated inductance derivative.
    #[cfg(test)]
    pub fn air_gap_torque(&self, theta: f64, sources: &[f64]) -> f64 {
        let ns = self.stator_teeth;
        let n_port = ns + self.rotor_teeth;
        let (chol, branches) = self.tip_system(theta);
        let f = nalgebra::DVector::from_column_slice(sources);
        // A M = −E F on the tips after the yoke elimination: S M_P = −Ẽ F.
        let rhs = -(self.e_tilde.rows(1, n_port - 1) * f);
        let m_red = chol.solve(&rhs);
        let potential = |i: usize| if i == 0 { 0.0 } else { m_red[i - 1] };
        branches
            .iter()
            .map(|&(k, j, _, dp)| {
                let drop = potential(k) - potential(ns + j);
                0.5 * drop * drop * dp
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tooth_response_is_symmetric_conserves_flux_and_its_slope_matches_differences() {
        let d = MotorDesign::default();
        let net = PermeanceNetwork::new(&d);
        let theta = 0.0123;
        let r = net.solve(theta);
        let nf = r.g.ncols();
        let scale = r.g.amax();
        assert!((&r.g - r.g.transpose()).amax() < 1e-9 * scale);
        // Flux conservation: the yoke rings are closed, so the tooth fluxes of each side
        // sum to zero for any source.
        for f in 0..nf {
            let col = r.g.column(f);
            let stator: f64 = col.rows(0, d.stator_slots).sum();
            let rotor: f64 = col.rows(d.stator_slots, d.rotor_bars).sum();
            assert!(
                stator.abs() < 1e-9 * scale && rotor.abs() < 1e-9 * scale,
                "source {f}"
            );
        }
        let h = 1e-6;
        let fd = (net.solve(theta + h).g - net.solve(theta - h).g) / (2.0 * h);
        assert!(
            (&fd - &r.dg).amax() < 1e-5 * r.dg.amax(),
            "{} vs {}",
            (&fd - &r.dg).amax(),
            r.dg.amax()
        );
    }

    #[test]
    fn a_uniform_rotor_mmf_drives_no_flux() {
        // The common mode of the rotor loop currents links nothing (why the end-ring loops of
        // eq 1 decouple from the air gap with uniform rings).
        let d = MotorDesign::default();
        let net = PermeanceNetwork::new(&d);
        let r = net.solve(0.2);
        let mut f = nalgebra::DVector::zeros(d.stator_slots + d.rotor_bars);
        for j in 0..d.rotor_bars {
            f[d.stator_slots + j] = 1.0;
        }
        let phi = &r.g * f;
        assert!(phi.amax() < 1e-9 * r.g.amax());
    }
}
