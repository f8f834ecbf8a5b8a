//! Tooth-to-tooth air-gap permeance as a function of rotor position (paper eq 2).
//!
//! Eq 2 takes the permeance of a stator tooth i and a rotor tooth j as μ₀ a_ij/g, a_ij their
//! overlap area. The overlap of two tooth tips of arcs θ_st and θ_rt (rad at the gap radius
//! r) is a trapezoid in their relative angle φ: flat at the narrower tip while one covers the
//! other (|φ| ≤ φ₁ = |θ_st − θ_rt|/2), falling to zero at (θ_st + θ_rt)/2. Two changes make it
//! usable for torque, which is ∂W'/∂θ:
//!
//! - the corners are replaced by a raised cosine, so P is C¹ in φ and the torque has no
//!   spikes; it falls from P_max at φ₁ to zero at φ₂ = (θ_st + θ_rt)/2 + φ_f;
//! - φ_f carries the fringing flux through the slot openings. It is set so that the mean
//!   permeance a stator tooth sees, P_max (φ₁ + φ₂)/τ_r, equals that of the smooth gap
//!   stretched by Carter's coefficient, μ₀ L r τ_s/(k_C g), k_C = k_Cs k_Cr with
//!   k_C = τ/(τ − γ g), γ = (4/π)[(b/2g) atan(b/2g) − ln √(1 + (b/2g)²)].
//!   The slot harmonics then come from the shape, the mean from the classical result.

use super::design::{MotorDesign, MU_0};
use std::f64::consts::PI;

/// The permeance function of one stator-rotor tooth pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirGapPermeance {
    /// Permeance at full overlap (H): μ₀ L r min(θ_st, θ_rt)/g.
    pub max_h: f64,
    /// Half-width of the flat top (rad).
    pub flat_rad: f64,
    /// Relative angle where the permeance reaches zero (rad).
    pub reach_rad: f64,
    /// Fringing extension φ_f (rad).
    pub fringing_rad: f64,
    /// Carter coefficient k_Cs k_Cr the mean matches.
    pub carter: f64,
}

/// Carter's coefficient for slot opening `b` at pitch `tau` across gap `g` (lengths in m).
pub fn carter_coefficient(b: f64, tau: f64, g: f64) -> f64 {
    let x = b / (2.0 * g);
    let gamma = 4.0 / PI * (x * x.atan() - (1.0 + x * x).sqrt().ln());
    tau / (tau - gamma * g)
}

impl AirGapPermeance {
    /// The permeance function of a (validated) design.
    pub fn new(d: &MotorDesign) -> AirGapPermeance {
        let r = d.gap_radius_m();
        let g = d.air_gap_m;
        let tau_s = 2.0 * PI / d.stator_slots as f64;
        let tau_r = 2.0 * PI / d.rotor_bars as f64;
        let theta_st = tau_s - d.stator_slot_opening_m / r;
        let theta_rt = tau_r - d.rotor_slot_opening_m / r;
        let carter = carter_coefficient(d.stator_slot_opening_m, d.stator_slot_pitch_m(), g)
            * carter_coefficient(d.rotor_slot_opening_m, d.rotor_slot_pitch_m(), g);
        let narrow = theta_st.min(theta_rt);
        let max_h = MU_0 * d.stack_length_m * r * narrow / g;
        let flat = 0.5 * (theta_st - theta_rt).abs();
        // P_max (φ₁ + φ₂) / τ_r = μ₀ L r τ_s / (k_C g), with φ₂ = (θ_st + θ_rt)/2 + φ_f.
        let target_sum = tau_s * tau_r / (carter * narrow);
        let fringing = (target_sum - flat - 0.5 * (theta_st + theta_rt)).max(0.0);
        let reach = 0.5 * (theta_st + theta_rt) + fringing;
        AirGapPermeance {
            max_h,
            flat_rad: flat,
            reach_rad: reach,
            fringing_rad: fringing,
            carter,
        }
    }

    /// Permeance (H) and its derivative (H/rad) at relative angle `phi` (rad, any sign,
    /// already wrapped to (−π, π]).
    #[inline]
    pub fn value_and_slope(&self, phi: f64) -> (f64, f64) {
        let a = phi.abs();
        if a <= self.flat_rad {
            (self.max_h, 0.0)
        } else if a >= self.reach_rad {
            (0.0, 0.0)
        } else {
            let w = self.reach_rad - self.flat_rad;
            let x = PI * (a - self.flat_rad) / w;
            let value = 0.5 * self.max_h * (1.0 + x.cos());
            let slope = -0.5 * self.max_h * x.sin() * PI / w;
            (value, slope * phi.signum())
        }
    }
}

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn carter_coefficient_limits() {
        assert!((carter_coefficient(1e-9, 0.01, 5e-4) - 1.0).abs() < 1e-9);
        let k = carter_coefficient(3e-3, 10.8e-3, 5e-4);
        assert!((1.1..1.3).contains(&k), "{k}");
    }

    #[test]
    fn permeance_is_c1_and_its_mean_matches_carter() {
        let d = MotorDesign::default();
        let p = AirGapPermeance::new(&d);
        assert!(p.fringing_rad > 0.0 && p.reach_rad < PI / 4.0);
        // C¹: the slope matches a central difference everywhere, including the joins.
        for k in -2000..=2000 {
            let phi = k as f64 * 0.5 * p.reach_rad / 1000.0 * 1.1;
            let h = 1e-7;
            let fd = (p.value_and_slope(phi + h).0 - p.value_and_slope(phi - h).0) / (2.0 * h);
            let (_, s) = p.value_and_slope(phi);
            assert!((fd - s).abs() <= 1e-4 * p.max_h / p.reach_rad, "φ {phi}");
        }
        // Mean over all rotor positions of the total permeance one stator tooth sees.
        let tau_r = 2.0 * PI / d.rotor_bars as f64;
        let n = 4000;
        let mut mean = 0.0;
        for i in 0..n {
            let theta = tau_r * i as f64 / n as f64;
            for j in 0..d.rotor_bars {
                mean += p.value_and_slope(wrap_angle(theta + j as f64 * tau_r)).0;
            }
        }
        mean /= n as f64;
        let smooth = MU_0 * d.stack_length_m * d.gap_radius_m() * 2.0 * PI
            / d.stator_slots as f64
            / (p.carter * d.air_gap_m);
        assert!((mean / smooth - 1.0).abs() < 1e-3, "{mean} vs {smooth}");
    }
}
