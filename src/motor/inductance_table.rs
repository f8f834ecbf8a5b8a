//! The machine's inductance matrix as a function of rotor position, from the permeance
//! network, tabulated once over one rotor slot pitch.
//!
//! # From tooth fluxes to circuits (eq 3)
//! Currents are ordered i = (i_a, i_b, i_c, i_r,0 … i_r,R−1). The tooth MMF sources are
//! F = M i: stator tooth k gets Σ_x W_x(k) i_x (turns per tooth, [`Winding`]), rotor tooth j
//! its loop current. The flux linkages are λ = Mᵀ Φ_t + L_σ i = (Mᵀ G(θ) M + L_σ) i, with
//! L_σ the leakage outside the network: the end windings (stator diagonal) and the two
//! end-ring segments of each rotor loop (2 L_e on the rotor diagonal; the bars' slot leakage
//! is inside the network).
//!
//! # Why one slot pitch suffices
//! The magnetic network does not change when bars break (only the resistances and the
//! constraints of the loop equations do), and turning the rotor by one slot pitch τ_r maps
//! rotor tooth j onto j+1: L(θ + τ_r) is L(θ) with the rotor indices shifted by one. So the
//! table holds Γ = L⁻¹ and ∂Γ/∂θ = −Γ (∂L/∂θ) Γ at n + 1 nodes over [0, τ_r], and cubic
//! Hermite interpolation (C¹, error O(Δ⁴) in Γ) serves any angle after the index shift.
//! The state equations need i = Γ λ and the torque needs ∂Γ/∂θ: no linear solve per step.

use nalgebra::DMatrix;

use super::design::MotorDesign;
use super::permeance_network::PermeanceNetwork;
use super::winding::Winding;
use std::f64::consts::PI;

/// Default table nodes per rotor slot pitch.
pub const DEFAULT_NODES_PER_PITCH: usize = 48;

/// Γ(θ) = L(θ)⁻¹ and its slope at nodes over one rotor slot pitch.
pub struct InductanceTable {
    /// Circuit count n = 3 + R.
    pub circuits: usize,
    /// Rotor loops R.
    pub rotor_loops: usize,
    /// Intervals over one pitch.
    pub intervals: usize,
    /// Rotor slot pitch τ_r (rad).
    pub pitch_rad: f64,
    /// Node spacing Δ (rad).
    pub delta_rad: f64,
    /// Γ at the nodes, row-major n × n each.
    gamma: Vec<f64>,
    /// ∂Γ/∂θ at the nodes.
    dgamma: Vec<f64>,
    /// L at the nodes, kept for the tests that check the table against it.
    #[cfg(test)]
    inductance: Vec<DMatrix<f64>>,
}

/// Where an angle falls in the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TablePoint {
    /// Whole rotor pitches m: rotor index j is table index (j + m) mod R.
    pub shift: usize,
    /// Interval index.
    pub interval: usize,
    /// Position in the interval, 0..1.
    pub t: f64,
}

impl InductanceTable {
    /// Tabulates a validated design with `intervals` intervals per rotor pitch.
    pub fn new(design: &MotorDesign, intervals: usize) -> InductanceTable {
        let net = PermeanceNetwork::new(design);
        let winding = Winding::new(design);
        let ns = design.stator_slots;
        let nr = design.rotor_bars;
        let n = 3 + nr;
        // M: sources × circuits.
        let mut m = DMatrix::<f64>::zeros(ns + nr, n);
        for k in 0..ns {
            for x in 0..3 {
                m[(k, x)] = winding.turns_per_tooth[x][k];
            }
        }
        for j in 0..nr {
            m[(ns + j, 3 + j)] = 1.0;
        }
        let mut leak = DMatrix::<f64>::zeros(n, n);
        let lew = design.end_winding_inductance_h();
        for x in 0..3 {
            leak[(x, x)] = lew;
        }
        for j in 0..nr {
            leak[(3 + j, 3 + j)] = 2.0 * design.end_ring_segment_inductance_h;
        }
        let pitch = 2.0 * PI / nr as f64;
        let delta = pitch / intervals as f64;
        let mut gamma = Vec::with_capacity((intervals + 1) * n * n);
        let mut dgamma = Vec::with_capacity((intervals + 1) * n * n);
        #[cfg(test)]
        let mut inductance = Vec::with_capacity(intervals + 1);
        let mt = m.transpose();
        for i in 0..=intervals {
            let resp = net.solve(i as f64 * delta);
            let l = &mt * &resp.g * &m + &leak;
            let dl = &mt * &resp.dg * &m;
            let g = l
                .clone()
                .cholesky()
                .expect("the inductance matrix is positive definite (leakage on every circuit)")
                .inverse();
            let dg = -(&g * dl * &g);
            for r in 0..n {
                for c in 0..n {
                    gamma.push(g[(r, c)]);
                    dgamma.push(dg[(r, c)]);
                }
            }
            #[cfg(test)]
            inductance.push(l);
        }
        InductanceTable {
            circuits: n,
            rotor_loops: nr,
            intervals,
            pitch_rad: pitch,
            delta_rad: delta,
            gamma,
            dgamma,
            #[cfg(test)]
            inductance,
        }
    }

    /// Locates a rotor angle (rad, any value).
    #[inline]
    pub fn locate(&self, theta: f64) -> TablePoint {
        let pitches = (theta / self.pitch_rad).floor();
        let phi = theta - pitches * self.pitch_rad;
        let shift = (pitches as i64).rem_euclid(self.rotor_loops as i64) as usize;
        let x = (phi / self.delta_rad).clamp(0.0, self.intervals as f64);
        let interval = (x.floor() as usize).min(self.intervals - 1);
        TablePoint {
            shift,
            interval,
            t: x - interval as f64,
        }
    }

    /// Γ at a table point into `out` (n × n row-major, table frame).
    #[inline]
    pub fn gamma_at(&self, p: TablePoint, out: &mut [f64]) {
        let t = p.t;
        let (t2, t3) = (t * t, t * t * t);
        let d = self.delta_rad;
        let weights = [
            2.0 * t3 - 3.0 * t2 + 1.0,
            (t3 - 2.0 * t2 + t) * d,
            -2.0 * t3 + 3.0 * t2,
            (t3 - t2) * d,
        ];
        self.combine(p.interval, weights, out);
    }

    /// w₀ Γᵢ + w₁ Γ'ᵢ + w₂ Γᵢ₊₁ + w₃ Γ'ᵢ₊₁ into `out` (the Hermite basis and its derivative).
    #[inline]
    fn combine(&self, interval: usize, [w0, w1, w2, w3]: [f64; 4], out: &mut [f64]) {
        let nn = self.circuits * self.circuits;
        let g0 = &self.gamma[interval * nn..(interval + 1) * nn];
        let g1 = &self.gamma[(interval + 1) * nn..(interval + 2) * nn];
        let d0 = &self.dgamma[interval * nn..(interval + 1) * nn];
        let d1 = &self.dgamma[(interval + 1) * nn..(interval + 2) * nn];
        for k in 0..nn {
            out[k] = w0 * g0[k] + w1 * d0[k] + w2 * g1[k] + w3 * d1[k];
        }
    }

    /// ∂Γ/∂θ at a table point (derivative of the Hermite interpolant).
    #[inline]
    pub fn dgamma_at(&self, p: TablePoint, out: &mut [f64]) {
        let t = p.t;
        let t2 = t * t;
        let inv = 1.0 / self.delta_rad;
        let weights = [
            (6.0 * t2 - 6.0 * t) * inv,
            3.0 * t2 - 4.0 * t + 1.0,
            (-6.0 * t2 + 6.0 * t) * inv,
            3.0 * t2 - 2.0 * t,
        ];
        self.combine(p.interval, weights, out);
    }

    /// The inductance matrix at table node i (0..=intervals), table frame.
    #[cfg(test)]
    pub fn inductance_at_node(&self, i: usize) -> &DMatrix<f64> {
        &self.inductance[i]
    }

    /// Table index of circuit `c` (original order) for a shift m: stator circuits stay, rotor
    /// loop j moves to (j + m) mod R.
    #[inline]
    pub fn table_index(&self, c: usize, shift: usize) -> usize {
        if c < 3 {
            c
        } else {
            3 + (c - 3 + shift) % self.rotor_loops
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifting_by_one_pitch_is_an_index_shift_and_interpolation_is_accurate() {
        let d = MotorDesign::default();
        let table = InductanceTable::new(&d, 24);
        let n = table.circuits;
        // Node `intervals` (θ = τ_r) equals node 0 with rotor indices shifted by one.
        let l0 = table.inductance_at_node(0);
        let l1 = table.inductance_at_node(table.intervals);
        let scale = l0.amax();
        for r in 0..n {
            for c in 0..n {
                let (rs, cs) = (table.table_index(r, 1), table.table_index(c, 1));
                assert!(
                    (l1[(r, c)] - l0[(rs, cs)]).abs() < 1e-9 * scale,
                    "({r},{c}) {} vs {}",
                    l1[(r, c)],
                    l0[(rs, cs)]
                );
            }
        }
        // Hermite interpolation between nodes against a direct solve at the midpoint.
        let net = PermeanceNetwork::new(&d);
        let winding = Winding::new(&d);
        let theta = 7.5 * table.delta_rad;
        let resp = net.solve(theta);
        let mut m = DMatrix::<f64>::zeros(d.stator_slots + d.rotor_bars, n);
        for k in 0..d.stator_slots {
            for x in 0..3 {
                m[(k, x)] = winding.turns_per_tooth[x][k];
            }
        }
        for j in 0..d.rotor_bars {
            m[(d.stator_slots + j, 3 + j)] = 1.0;
        }
        let mut l = m.transpose() * resp.g * &m;
        for x in 0..3 {
            l[(x, x)] += d.end_winding_inductance_h();
        }
        for j in 0..d.rotor_bars {
            l[(3 + j, 3 + j)] += 2.0 * d.end_ring_segment_inductance_h;
        }
        let exact = l.cholesky().unwrap().inverse();
        let mut g = vec![0.0; n * n];
        table.gamma_at(table.locate(theta), &mut g);
        let interp = DMatrix::from_row_slice(n, n, &g);
        let err = (&interp - &exact).amax() / exact.amax();
        assert!(err < 1e-4, "relative interpolation error {err}");
    }
}
