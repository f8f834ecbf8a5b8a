//! The stator's three-phase double-layer distributed winding and its turns per tooth (the
//! MMF-source coefficients N_x of eq 3: F_st = N_aᵀ i_a + N_bᵀ i_b + N_cᵀ i_c).
//!
//! # Layout
//! Integral-slot winding, q = S/(3P) slots per pole and phase, 60° phase belts in the order
//! A+, C−, B+, A−, C+, B− per pole pair (so B lags A by 120 electrical degrees and C by 240:
//! positive-sequence currents make a field turning in +θ). Slot s (centre at angle s·τ_s)
//! holds the top layer of its belt's coil and the bottom layer of the coil started
//! `coil_pitch` slots earlier, each with z/2 conductors.
//!
//! # Turns per tooth
//! Tooth k lies between slots k and k+1. By Ampère's law the MMF the winding drives across
//! the gap at tooth k is the current enclosed up to there: the winding function
//! W_x(k) = Σ_{s ≤ k} c_x,s (c = signed conductors of phase x in slot s), made mean-free.
//! Placed as an MMF source in each tooth branch, it gives flux linkage λ_x = Σ_k W_x(k) Φ_k
//! with Φ_k the tooth flux (reciprocity), which is eq 3's λ_qd0 = A_sλ M + L₁ i.

use super::design::MotorDesign;
use std::f64::consts::PI;

/// Signed conductor counts and the turns per tooth of each phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Winding {
    /// `conductors[x][s]`: signed conductors of phase x (0 = a, 1 = b, 2 = c) in slot s.
    pub conductors: [Vec<f64>; 3],
    /// `turns_per_tooth[x][k]`: mean-free winding function of phase x at tooth k.
    pub turns_per_tooth: [Vec<f64>; 3],
}

impl Winding {
    /// Lays out the winding of a (validated) design.
    pub fn new(design: &MotorDesign) -> Winding {
        let s_count = design.stator_slots;
        let q = s_count / (3 * design.poles);
        let half = design.conductors_per_slot as f64 / 2.0;
        // Belt order per pole pair: (phase, sign).
        const BELTS: [(usize, f64); 6] = [
            (0, 1.0),
            (2, -1.0),
            (1, 1.0),
            (0, -1.0),
            (2, 1.0),
            (1, -1.0),
        ];
        let mut conductors = [vec![0.0; s_count], vec![0.0; s_count], vec![0.0; s_count]];
        for s in 0..s_count {
            let (phase, sign) = BELTS[(s / q) % 6];
            // Top layer of the coil starting here, bottom layer (return) `pitch` slots on.
            conductors[phase][s] += sign * half;
            let back = (s + design.coil_pitch_slots) % s_count;
            conductors[phase][back] -= sign * half;
        }
        let turns_per_tooth = conductors.clone().map(|c| {
            let mut w = Vec::with_capacity(s_count);
            let mut acc = 0.0;
            for &x in &c {
                acc += x;
                w.push(acc);
            }
            let mean = w.iter().sum::<f64>() / s_count as f64;
            w.iter_mut().for_each(|x| *x -= mean);
            w
        });
        Winding {
            conductors,
            turns_per_tooth,
        }
    }

    /// Winding factor of space harmonic ν (pole pairs ν·p counted in electrical order ν),
    /// from the conductor layout: |Σ_s c_s e^{-jνpθ_s}| / (2 N) for N series turns, so a
    /// concentrated full-pitch winding has factor 1.
    pub fn winding_factor(&self, design: &MotorDesign, order: usize) -> f64 {
        let p = design.pole_pairs() as f64;
        let tau = 2.0 * PI / design.stator_slots as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (s, &c) in self.conductors[0].iter().enumerate() {
            let a = order as f64 * p * s as f64 * tau;
            re += c * a.cos();
            im -= c * a.sin();
        }
        // Each turn contributes two conductors; p pole pairs repeat the pattern.
        (re * re + im * im).sqrt() / (2.0 * design.series_turns_per_phase())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_slot_holds_two_coil_sides_and_phases_are_balanced() {
        let d = MotorDesign::default();
        let w = Winding::new(&d);
        for s in 0..d.stator_slots {
            let total: f64 = (0..3).map(|x| w.conductors[x][s].abs()).sum();
            assert_eq!(total, d.conductors_per_slot as f64, "slot {s}");
        }
        for x in 0..3 {
            // No net current per phase, and 2 N conductors in all.
            assert_eq!(w.conductors[x].iter().sum::<f64>(), 0.0);
            let n: f64 = w.conductors[x].iter().map(|c| c.abs()).sum();
            assert_eq!(n, 2.0 * d.series_turns_per_phase());
        }
    }

    #[test]
    fn winding_factors_match_distribution_times_pitch() {
        // q = 4, 5/6 pitch: k_d1 = sin(30°)/(4 sin 7.5°), k_p1 = sin 75°.
        let d = MotorDesign::default();
        let w = Winding::new(&d);
        let kd = 0.5 / (4.0 * (7.5f64).to_radians().sin());
        let kp = (75f64).to_radians().sin();
        assert!((w.winding_factor(&d, 1) - kd * kp).abs() < 1e-12);
        // The 5th harmonic, suppressed by the 5/6 pitch, by the same closed forms.
        let kd5 = (5.0 * 30f64.to_radians()).sin() / (4.0 * (5.0 * 7.5f64.to_radians()).sin());
        let kp5 = (5.0 * 75f64.to_radians()).sin();
        assert!((w.winding_factor(&d, 5) - (kd5 * kp5).abs()).abs() < 1e-12);
    }

    #[test]
    fn turns_per_tooth_step_by_the_slot_conductors() {
        let d = MotorDesign::default();
        let w = Winding::new(&d);
        for x in 0..3 {
            let t = &w.turns_per_tooth[x];
            assert!(t.iter().sum::<f64>().abs() < 1e-9);
            for k in 1..d.stator_slots {
                assert!((t[k] - t[k - 1] - w.conductors[x][k]).abs() < 1e-12);
            }
        }
        // Phase b is phase a shifted by 120 electrical degrees = S/(3p) slots.
        let shift = d.stator_slots / (3 * d.pole_pairs());
        for k in 0..d.stator_slots {
            let kb = (k + shift) % d.stator_slots;
            assert!((w.turns_per_tooth[1][kb] - w.turns_per_tooth[0][k]).abs() < 1e-12);
        }
    }
}
