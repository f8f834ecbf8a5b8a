//! The cage induction motor as a dynamic system: stator voltage equations and the R rotor
//! loop equations (paper eq 1) on the permeance network's inductances (eqs 2-3), and the
//! electromagnetic torque from the co-energy.
//!
//! # States and equations
//! The states are flux linkages s (3 stator phases, R rotor loops), as in eq 1:
//!
//! ds/dt = v(t) − R i,  i = Γ(θ) λ,  λ = s − B z
//!
//! with Γ = L⁻¹ from [`InductanceTable`] and B the constraints: one column per broken bar
//! (its current i_j − i_{j−1} is zero) and, for a star winding with an isolated neutral, one
//! for i_a + i_b + i_c = 0. A constraint's Lagrange multiplier is the voltage across the
//! break (or the neutral shift); its time integral z moves λ along B only, and is fixed by
//! Bᵀ i = 0: z = (BᵀΓB)⁻¹ BᵀΓ s. So the currents always satisfy the constraints exactly and
//! no fast mode arises from them.
//!
//! # Torque
//! With linear iron the co-energy is W' = ½ iᵀ L(θ) i, so T_e = ∂W'/∂θ|_i = ½ iᵀ L' i =
//! −½ λᵀ Γ' λ. Only the air-gap permeances depend on θ, so this equals
//! Σ ½ F_ag² ∂P_ag/∂θ over the air-gap branches (a test checks it against the network).
//!
//! # Integration
//! Classical fourth-order Runge-Kutta over a step the caller chooses (the coupled
//! simulation uses its output interval), subdivided so that h ρ ≤ 2, ρ the spectral radius
//! of the resistive operator R Γ estimated at start-up (RK4 is stable on the negative real
//! axis to 2.79). Healthy cages need no subdivision at 20 kHz; partially broken bars with
//! large factors do (see `cage`). The rotor angle is an input: a function of time supplied
//! by the mechanical side.

use super::cage::{BarFault, Cage, MAX_SUBSTEPS};
use super::design::{Connection, MotorDesign};
use super::inductance_table::{InductanceTable, TablePoint, DEFAULT_NODES_PER_PITCH};
use super::supply::{line_currents, PhaseVoltages, Supply};
use crate::field_error::FieldError;

/// A motor ready to simulate.
pub struct InductionMotor {
    /// The design.
    pub design: MotorDesign,
    /// The supply.
    pub supply: Supply,
    table: InductanceTable,
    cage: Cage,
    voltages: PhaseVoltages,
    stator_resistance_ohm: f64,
    /// Constraints as sparse vectors over the circuits (original order).
    constraints: Vec<Vec<(usize, f64)>>,
    /// Largest stable Runge-Kutta step (s).
    max_step_s: f64,
}

/// Working memory of one motor evaluation (allocation-free stepping).
pub struct MotorScratch {
    gamma: Vec<f64>,
    dgamma: Vec<f64>,
    st: Vec<f64>,
    y: Vec<f64>,
    it: Vec<f64>,
    lt: Vec<f64>,
    u: Vec<f64>,
    gram: Vec<f64>,
    w: Vec<f64>,
    point: TablePoint,
    /// Currents in the original order (A): phases a, b, c then rotor loops.
    pub currents: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

/// What a motor model cannot be built from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct MotorError(pub String);

impl From<FieldError> for MotorError {
    fn from(e: FieldError) -> MotorError {
        MotorError(e.to_string())
    }
}

impl InductionMotor {
    /// Builds the network, the inductance table and the fault constraints.
    pub fn new(
        design: &MotorDesign,
        supply: &Supply,
        faults: &[BarFault],
    ) -> Result<InductionMotor, MotorError> {
        InductionMotor::with_table_intervals(design, supply, faults, DEFAULT_NODES_PER_PITCH)
    }

    /// As [`InductionMotor::new`] with a chosen table resolution (intervals per rotor pitch).
    pub fn with_table_intervals(
        design: &MotorDesign,
        supply: &Supply,
        faults: &[BarFault],
        intervals: usize,
    ) -> Result<InductionMotor, MotorError> {
        design
            .validate()
            .map_err(|e| MotorError(format!("motor.{e}")))?;
        supply
            .validate(design)
            .map_err(|e| MotorError(format!("supply.{e}")))?;
        if !(4..=1024).contains(&intervals) {
            return Err(MotorError(format!(
                "table intervals per rotor pitch must be 4 to 1024, got {intervals}"
            )));
        }
        let cage = Cage::new(design, faults).map_err(|e| MotorError(e.to_string()))?;
        let table = InductanceTable::new(design, intervals);
        let nr = design.rotor_bars;
        let mut constraints: Vec<Vec<(usize, f64)>> = cage
            .broken
            .iter()
            .map(|&j| {
                let prev = if j == 0 { nr - 1 } else { j - 1 };
                vec![(3 + j, 1.0), (3 + prev, -1.0)]
            })
            .collect();
        if design.connection == Connection::Star {
            constraints.push(vec![(0, 1.0), (1, 1.0), (2, 1.0)]);
        }
        let mut motor = InductionMotor {
            design: design.clone(),
            supply: supply.clone(),
            voltages: PhaseVoltages::new(supply, design),
            stator_resistance_ohm: design.stator_resistance_ohm(),
            table,
            cage,
            constraints,
            max_step_s: f64::INFINITY,
        };
        let rho = motor.resistive_spectral_radius();
        motor.max_step_s = 2.0 / rho;
        Ok(motor)
    }

    /// Number of circuits 3 + R.
    pub fn circuits(&self) -> usize {
        self.table.circuits
    }

    /// The inductance table.
    #[cfg(test)]
    pub fn table(&self) -> &InductanceTable {
        &self.table
    }

    /// The cage.
    pub fn cage(&self) -> &Cage {
        &self.cage
    }

    /// Electrical substeps needed for a step of `h` seconds, or an error when a partially
    /// broken bar makes the equations too stiff for [`MAX_SUBSTEPS`].
    /// The error names `bar_faults`, the faults the motor was built with.
    pub fn substeps_for(&self, h: f64) -> Result<usize, FieldError> {
        let n = (h / self.max_step_s).ceil().max(1.0) as usize;
        if n > MAX_SUBSTEPS {
            return Err(FieldError::new(
                "bar_faults",
                format!(
                    "a resistance factor this large makes the rotor equations stiff ({n} substeps per {:.1} µs step, limit {MAX_SUBSTEPS}); such a bar carries almost no current — declare it broken (omit resistance_factor)",
                    h * 1e6
                ),
            ));
        }
        Ok(n)
    }

    /// Fresh working memory.
    pub fn scratch(&self) -> MotorScratch {
        let n = self.circuits();
        let k = self.constraints.len();
        MotorScratch {
            gamma: vec![0.0; n * n],
            dgamma: vec![0.0; n * n],
            st: vec![0.0; n],
            y: vec![0.0; n],
            it: vec![0.0; n],
            lt: vec![0.0; n],
            u: vec![0.0; k * n],
            gram: vec![0.0; k * k],
            w: vec![0.0; k],
            point: self.table.locate(0.0),
            currents: vec![0.0; n],
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// Currents (into `sc.currents`, original order) at rotor angle θ (rad) and states s.
    pub fn currents(&self, theta: f64, s: &[f64], sc: &mut MotorScratch) {
        let n = self.circuits();
        let p = self.table.locate(theta);
        sc.point = p;
        self.table.gamma_at(p, &mut sc.gamma);
        for (c, &x) in s.iter().enumerate() {
            sc.st[self.table.table_index(c, p.shift)] = x;
        }
        for r in 0..n {
            let row = &sc.gamma[r * n..(r + 1) * n];
            sc.y[r] = row.iter().zip(&sc.st).map(|(a, b)| a * b).sum();
        }
        sc.it.copy_from_slice(&sc.y);
        sc.lt.copy_from_slice(&sc.st);
        let k = self.constraints.len();
        if k > 0 {
            // u_a = Γ b_a (Γ is symmetric: rows serve as columns), w_a = b_aᵀ y,
            // G_ab = b_aᵀ Γ b_b; solve G z = w.
            for (a, con) in self.constraints.iter().enumerate() {
                let u = &mut sc.u[a * n..(a + 1) * n];
                u.iter_mut().for_each(|x| *x = 0.0);
                let mut w = 0.0;
                for &(c, wt) in con {
                    let t = self.table.table_index(c, p.shift);
                    let row = &sc.gamma[t * n..(t + 1) * n];
                    for (x, g) in u.iter_mut().zip(row) {
                        *x += wt * g;
                    }
                    w += wt * sc.y[t];
                }
                sc.w[a] = w;
            }
            for a in 0..k {
                for (b, con) in self.constraints.iter().enumerate() {
                    let mut g = 0.0;
                    for &(c, wt) in con {
                        g += wt * sc.u[a * n + self.table.table_index(c, p.shift)];
                    }
                    sc.gram[a * k + b] = g;
                }
            }
            solve_spd_in_place(&mut sc.gram, &mut sc.w, k);
            for (a, con) in self.constraints.iter().enumerate() {
                let z = sc.w[a];
                let u = &sc.u[a * n..(a + 1) * n];
                for (x, g) in sc.it.iter_mut().zip(u) {
                    *x -= z * g;
                }
                for &(c, wt) in con {
                    sc.lt[self.table.table_index(c, p.shift)] -= z * wt;
                }
            }
        }
        for c in 0..n {
            sc.currents[c] = sc.it[self.table.table_index(c, p.shift)];
        }
    }

    /// Electromagnetic torque (N m) at the angle and states of the last
    /// [`InductionMotor::currents`] call: T_e = −½ λᵀ Γ'(θ) λ.
    pub fn torque_of_last(&self, sc: &mut MotorScratch) -> f64 {
        let n = self.circuits();
        self.table.dgamma_at(sc.point, &mut sc.dgamma);
        let mut acc = 0.0;
        for r in 0..n {
            let row = &sc.dgamma[r * n..(r + 1) * n];
            let v: f64 = row.iter().zip(&sc.lt).map(|(a, b)| a * b).sum();
            acc += sc.lt[r] * v;
        }
        -0.5 * acc
    }

    /// ds/dt at time t (s), rotor angle θ, states s, into `ds`; leaves the currents in
    /// `sc.currents`.
    pub fn derivative(&self, t: f64, theta: f64, s: &[f64], ds: &mut [f64], sc: &mut MotorScratch) {
        self.currents(theta, s, sc);
        let mut v = [0.0; 3];
        self.voltages.at(t, &mut v);
        for x in 0..3 {
            ds[x] = v[x] - self.stator_resistance_ohm * sc.currents[x];
        }
        self.cage.loop_drops(&sc.currents[3..], &mut ds[3..]);
        for d in ds[3..].iter_mut() {
            *d = -*d;
        }
    }

    /// Advances s from t to t + h with the rotor angle `theta(t)` given, in `substeps`
    /// Runge-Kutta steps.
    pub fn advance(
        &self,
        s: &mut [f64],
        t: f64,
        h: f64,
        substeps: usize,
        theta: &dyn Fn(f64) -> f64,
        sc: &mut MotorScratch,
    ) {
        let dt = h / substeps as f64;
        let n = s.len();
        let mut k1 = std::mem::take(&mut sc.k1);
        let mut k2 = std::mem::take(&mut sc.k2);
        let mut k3 = std::mem::take(&mut sc.k3);
        let mut k4 = std::mem::take(&mut sc.k4);
        let mut tmp = std::mem::take(&mut sc.tmp);
        for step in 0..substeps {
            let t0 = t + step as f64 * dt;
            self.derivative(t0, theta(t0), s, &mut k1, sc);
            for i in 0..n {
                tmp[i] = s[i] + 0.5 * dt * k1[i];
            }
            let tm = t0 + 0.5 * dt;
            let th = theta(tm);
            self.derivative(tm, th, &tmp, &mut k2, sc);
            for i in 0..n {
                tmp[i] = s[i] + 0.5 * dt * k2[i];
            }
            self.derivative(tm, th, &tmp, &mut k3, sc);
            for i in 0..n {
                tmp[i] = s[i] + dt * k3[i];
            }
            self.derivative(t0 + dt, theta(t0 + dt), &tmp, &mut k4, sc);
            for i in 0..n {
                s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        sc.k1 = k1;
        sc.k2 = k2;
        sc.k3 = k3;
        sc.k4 = k4;
        sc.tmp = tmp;
    }

    /// Line currents (A) from the last evaluation's phase currents.
    pub fn line_currents(&self, sc: &MotorScratch) -> [f64; 3] {
        line_currents(
            self.design.connection,
            [sc.currents[0], sc.currents[1], sc.currents[2]],
        )
    }

    /// Spectral radius of s ↦ R i(s) (1/s) by power iteration at θ = 0: the fastest decay
    /// rate of the electrical equations.
    fn resistive_spectral_radius(&self) -> f64 {
        let n = self.circuits();
        let mut sc = self.scratch();
        let mut x: Vec<f64> = (0..n)
            .map(|k| 1.0 + 0.37 * (k as f64 * 1.3).sin())
            .collect();
        let mut rho = 0.0;
        let mut ds = vec![0.0; n];
        for _ in 0..200 {
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
            self.currents(0.0, &x, &mut sc);
            for (d, i) in ds.iter_mut().zip(&sc.currents).take(3) {
                *d = self.stator_resistance_ohm * i;
            }
            self.cage.loop_drops(&sc.currents[3..], &mut ds[3..]);
            let next = ds.iter().map(|v| v * v).sum::<f64>().sqrt();
            rho = next;
            x.copy_from_slice(&ds);
        }
        rho
    }
}

/// Solves G z = w in place (G k × k symmetric positive definite, row-major; w becomes z).
fn solve_spd_in_place(g: &mut [f64], w: &mut [f64], k: usize) {
    // Cholesky G = L Lᵀ, L stored in the lower triangle.
    for j in 0..k {
        let mut d = g[j * k + j];
        for m in 0..j {
            d -= g[j * k + m] * g[j * k + m];
        }
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        g[j * k + j] = d;
        for i in j + 1..k {
            let mut v = g[i * k + j];
            for m in 0..j {
                v -= g[i * k + m] * g[j * k + m];
            }
            g[i * k + j] = v / d;
        }
    }
    for i in 0..k {
        let mut v = w[i];
        for m in 0..i {
            v -= g[i * k + m] * w[m];
        }
        w[i] = v / g[i * k + i];
    }
    for i in (0..k).rev() {
        let mut v = w[i];
        for m in i + 1..k {
            v -= g[m * k + i] * w[m];
        }
        w[i] = v / g[i * k + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motor::permeance_network::PermeanceNetwork;
    use crate::motor::winding::Winding;

    #[test]
    fn tabulated_torque_equals_the_air_gap_branch_co_energy_torque() {
        let d = MotorDesign::default();
        let m = InductionMotor::with_table_intervals(&d, &Supply::default(), &[], 32).unwrap();
        let n = m.circuits();
        let mut sc = m.scratch();
        // Arbitrary currents: choose them, make λ = L i at a node angle, and compare.
        let node = 5;
        let theta = node as f64 * m.table().delta_rad;
        let l = m.table().inductance_at_node(node);
        let i: Vec<f64> = (0..n)
            .map(|k| {
                if k < 3 {
                    [10.0, -4.0, -6.0][k]
                } else {
                    300.0 * (0.3 * k as f64).cos()
                }
            })
            .collect();
        let lam = l * nalgebra::DVector::from_column_slice(&i);
        m.currents(theta, lam.as_slice(), &mut sc);
        for (k, (got, want)) in sc.currents.iter().zip(&i).enumerate() {
            assert!((got - want).abs() < 1e-6 * 300.0, "circuit {k}");
        }
        let te = m.torque_of_last(&mut sc);
        let net = PermeanceNetwork::new(&d);
        let w = Winding::new(&d);
        let mut f = vec![0.0; d.stator_slots + d.rotor_bars];
        for (k, fk) in f.iter_mut().enumerate().take(d.stator_slots) {
            *fk = (0..3).map(|x| w.turns_per_tooth[x][k] * i[x]).sum();
        }
        for j in 0..d.rotor_bars {
            f[d.stator_slots + j] = i[3 + j];
        }
        let direct = net.air_gap_torque(theta, &f);
        assert!(
            (te - direct).abs() < 1e-4 * direct.abs().max(1.0),
            "{te} vs {direct}"
        );
    }

    #[test]
    fn broken_bars_and_the_star_neutral_carry_exactly_no_current() {
        let d = MotorDesign {
            connection: Connection::Star,
            ..MotorDesign::default()
        };
        let faults = [BarFault {
            bar: 7,
            resistance_factor: None,
        }];
        let m = InductionMotor::new(&d, &Supply::default(), &faults).unwrap();
        let mut sc = m.scratch();
        let s: Vec<f64> = (0..m.circuits()).map(|k| (k as f64 * 0.7).sin()).collect();
        for theta in [0.0, 0.4, 2.0, -1.3] {
            m.currents(theta, &s, &mut sc);
            let c = &sc.currents;
            let scale = c.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!((c[0] + c[1] + c[2]).abs() < 1e-9 * scale);
            assert!((c[3 + 7] - c[3 + 6]).abs() < 1e-9 * scale);
        }
    }
}
