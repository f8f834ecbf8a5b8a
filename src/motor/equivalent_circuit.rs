//! The per-phase T equivalent circuit derived from the same geometry as the permeance
//! network, by the classical design formulas. It validates the network
//! (the torque-speed curves must agree where slotting and space harmonics matter little)
//! and gives the start-up slip of coupled runs.
//!
//! - R_s and the end-winding leakage from the design; slot leakage from the network's slot
//!   leakage permeance and the winding's slot conductors (positive sequence: L_aa − L_ab);
//! - L_m = m μ₀ D L (N k_w1)² / (π p² g_e), g_e = k_C g (Carter, as the air-gap permeance
//!   mean); iron reluctance neglected;
//! - cage referred to the stator with 4m(N k_w1)²/R: bar plus end ring,
//!   r_b + r_e/(2 sin²(πp/R)), and likewise for the leakage (bar slot leakage permeance and
//!   end-ring inductance).
//!
//! Left out on purpose, because the network has them and the circuit cannot: differential
//! (harmonic) leakage, slot harmonics, and the rotor asymmetry of broken bars.

use std::f64::consts::PI;

use super::air_gap_permeance::AirGapPermeance;
use super::design::{MotorDesign, MU_0};
use super::permeance_network::BranchPermeances;
use super::winding::Winding;

/// Per-phase parameters (Ω and H) of the T circuit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EquivalentCircuit {
    /// Stator resistance R_s (Ω).
    pub stator_resistance_ohm: f64,
    /// Stator leakage L_σs (H).
    pub stator_leakage_h: f64,
    /// Magnetising inductance L_m (H).
    pub magnetising_h: f64,
    /// Referred rotor resistance R_r' (Ω).
    pub rotor_resistance_ohm: f64,
    /// Referred rotor leakage L_σr' (H).
    pub rotor_leakage_h: f64,
    /// Pole pairs.
    pub pole_pairs: usize,
}

/// The circuit's operating point at one slip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircuitPoint {
    /// Electromagnetic torque (N m).
    pub torque_n_m: f64,
    /// Stator phase current (A rms).
    pub stator_current_a: f64,
}

impl EquivalentCircuit {
    /// From a validated design.
    pub fn new(d: &MotorDesign) -> EquivalentCircuit {
        let w = Winding::new(d);
        let perm = BranchPermeances::new(d);
        let n = d.series_turns_per_phase();
        let kw = w.winding_factor(d, 1);
        let p = d.pole_pairs() as f64;
        let m = 3.0;
        // Slot leakage, positive sequence: Σ_s c_a (c_a − c_b) P_slot (L_ab = L_ac).
        let slot: f64 = (0..d.stator_slots)
            .map(|s| w.conductors[0][s] * (w.conductors[0][s] - w.conductors[1][s]))
            .sum::<f64>()
            * perm.stator_slot_leakage_h;
        let carter = AirGapPermeance::new(d).carter;
        let ge = carter * d.air_gap_m;
        let lm =
            m * MU_0 * d.bore_diameter_m * d.stack_length_m * (n * kw).powi(2) / (PI * p * p * ge);
        let alpha = PI * p / d.rotor_bars as f64;
        let ring = 1.0 / (2.0 * alpha.sin().powi(2));
        let refer = 4.0 * m * (n * kw).powi(2) / d.rotor_bars as f64;
        EquivalentCircuit {
            stator_resistance_ohm: d.stator_resistance_ohm(),
            stator_leakage_h: slot + d.end_winding_inductance_h(),
            magnetising_h: lm,
            rotor_resistance_ohm: refer
                * (d.bar_resistance_ohm() + ring * d.end_ring_segment_resistance_ohm()),
            rotor_leakage_h: refer
                * (perm.rotor_slot_leakage_h + ring * d.end_ring_segment_inductance_h),
            pole_pairs: d.pole_pairs(),
        }
    }

    /// Torque and current at slip `s` (≠ 0 allowed to be tiny) for phase voltage V (rms)
    /// at supply frequency f (Hz).
    pub fn at_slip(&self, slip: f64, phase_voltage_v: f64, frequency_hz: f64) -> CircuitPoint {
        let w = 2.0 * PI * frequency_hz;
        let s = if slip.abs() < 1e-12 { 1e-12 } else { slip };
        // Complex arithmetic by hand: (re, im).
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let div = |a: (f64, f64), b: (f64, f64)| {
            let d = b.0 * b.0 + b.1 * b.1;
            ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
        };
        let zm = (0.0, w * self.magnetising_h);
        let zr = (self.rotor_resistance_ohm / s, w * self.rotor_leakage_h);
        let zpar = div(mul(zm, zr), (zm.0 + zr.0, zm.1 + zr.1));
        let z = (
            self.stator_resistance_ohm + zpar.0,
            w * self.stator_leakage_h + zpar.1,
        );
        let is = div((phase_voltage_v, 0.0), z);
        let ir = div(mul(is, zm), (zm.0 + zr.0, zm.1 + zr.1));
        let ir2 = ir.0 * ir.0 + ir.1 * ir.1;
        let omega_sync = w / self.pole_pairs as f64;
        CircuitPoint {
            torque_n_m: 3.0 * ir2 * self.rotor_resistance_ohm / s / omega_sync,
            stator_current_a: (is.0 * is.0 + is.1 * is.1).sqrt(),
        }
    }

    /// The motoring slip in (0, breakdown slip) at which the torque is `torque_n_m`, by
    /// bisection; `None` if the torque exceeds the breakdown torque.
    pub fn slip_for_torque(
        &self,
        torque_n_m: f64,
        phase_voltage_v: f64,
        frequency_hz: f64,
    ) -> Option<f64> {
        if torque_n_m <= 0.0 {
            return Some(0.0);
        }
        // Breakdown slip by a scan (the curve rises then falls).
        let mut best = (0.0, 0.0);
        for k in 1..=2000 {
            let s = k as f64 * 0.0005;
            let t = self.at_slip(s, phase_voltage_v, frequency_hz).torque_n_m;
            if t > best.1 {
                best = (s, t);
            }
        }
        if torque_n_m > best.1 {
            return None;
        }
        let (mut lo, mut hi) = (0.0, best.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.at_slip(mid, phase_voltage_v, frequency_hz).torque_n_m < torque_n_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rated_point_is_near_table_2() {
        // 11 kW at 1465 rpm is 71.7 N m; the circuit's slip for it must be near 2.3 %.
        let d = MotorDesign::default();
        let ec = EquivalentCircuit::new(&d);
        let s = ec
            .slip_for_torque(71.7, d.connection.phase_voltage(d.rated_voltage_v), 50.0)
            .unwrap();
        let rpm = 1500.0 * (1.0 - s);
        assert!((1450.0..1480.0).contains(&rpm), "rated speed {rpm} rpm");
        // Magnetising reactance of an 11 kW 4-pole machine: tens of ohms to ~150 Ω (delta).
        let xm = 2.0 * PI * 50.0 * ec.magnetising_h;
        assert!((60.0..200.0).contains(&xm), "X_m {xm}");
    }
}
