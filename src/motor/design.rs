//! The induction motor's design: geometry, winding, materials and supply rating, from which
//! every circuit parameter of the permeance network is derived (paper section 2.1, table 2).
//!
//! # The default machine
//! The paper's motor parameters are not available (they are in its ref [3], whose tables are
//! not public), so the default is a consistent design of the rig's motor class (table 2):
//! 11 kW, 415 V, 50 Hz, 4 poles, 48 stator slots, 40 rotor bars, delta connected, IEC frame
//! 160M proportions. It is sized by the usual design rules:
//!
//! - bore 165 mm, stack 150 mm, air gap 0.5 mm; an air-gap flux density of about 0.8 T at
//!   415 V/50 Hz needs 192 series turns per phase: 24 conductors per slot in a double-layer
//!   winding, coil pitch 10 of 12 slots (5/6), winding factor 0.925;
//! - copper stator winding (2.0 mm² strands) giving about 1.1 Ω per phase at 75 °C;
//! - die-cast aluminium cage: bars 6 × 18 mm, end rings 18 × 16 mm; the conductivity is that
//!   of cast aluminium at operating temperature, which sets the full-load slip near table 2's
//!   1465 rpm (the tests check it).
//!
//! Every value is a field with a default and can be overridden in a scenario.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::field_error::{non_negative, positive, FieldError};

/// Vacuum permeability μ₀ (H/m).
pub const MU_0: f64 = 4.0e-7 * PI;

/// How the three phases are connected to the supply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Connection {
    /// Each phase winding across two lines (the rig's running connection, table 2).
    #[default]
    Delta,
    /// Star with an isolated neutral: the phase currents sum to zero.
    Star,
}

impl Connection {
    /// The voltage across one phase winding for a line voltage (delta: the line voltage;
    /// star: line/√3).
    pub fn phase_voltage(self, line_voltage_v: f64) -> f64 {
        match self {
            Connection::Delta => line_voltage_v,
            Connection::Star => line_voltage_v / 3f64.sqrt(),
        }
    }

    /// Line current over phase current in a balanced state (delta √3, star 1).
    pub fn line_per_phase_current(self) -> f64 {
        match self {
            Connection::Delta => 3f64.sqrt(),
            Connection::Star => 1.0,
        }
    }
}

/// Geometry, winding and materials of the motor. Lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorDesign {
    /// Rated output power (W), for the per-unit load and reports.
    pub rated_power_w: f64,
    /// Rated line voltage (V rms).
    pub rated_voltage_v: f64,
    /// Rated supply frequency (Hz).
    pub rated_frequency_hz: f64,
    /// Phase connection.
    pub connection: Connection,
    /// Number of poles P (2 p).
    pub poles: usize,
    /// Stator slots (= stator teeth) S.
    pub stator_slots: usize,
    /// Rotor bars (= rotor teeth = rotor loops) R.
    pub rotor_bars: usize,
    /// Conductors per stator slot (both layers together).
    pub conductors_per_slot: usize,
    /// Coil pitch in slots (full pitch = S/P).
    pub coil_pitch_slots: usize,
    /// Stator bore diameter (m).
    pub bore_diameter_m: f64,
    /// Stator outer diameter (m).
    pub stator_outer_diameter_m: f64,
    /// Axial stack length (m).
    pub stack_length_m: f64,
    /// Radial air gap (m).
    pub air_gap_m: f64,
    /// Stator slot depth below the opening (m).
    pub stator_slot_depth_m: f64,
    /// Stator slot width (m, mean).
    pub stator_slot_width_m: f64,
    /// Stator slot opening width at the bore (m).
    pub stator_slot_opening_m: f64,
    /// Depth of the stator slot opening (tooth tip height, m).
    pub stator_slot_opening_depth_m: f64,
    /// Rotor bar (slot) depth (m).
    pub rotor_bar_depth_m: f64,
    /// Rotor bar width (m).
    pub rotor_bar_width_m: f64,
    /// Rotor slot opening at the rotor surface (m).
    pub rotor_slot_opening_m: f64,
    /// Depth of the rotor slot opening (m).
    pub rotor_slot_opening_depth_m: f64,
    /// Shaft diameter (m).
    pub shaft_diameter_m: f64,
    /// Relative permeability of the laminations (linear iron).
    pub iron_relative_permeability: f64,
    /// Resistivity of the stator copper at operating temperature (Ω m).
    pub copper_resistivity_ohm_m: f64,
    /// Cross-section of one stator conductor (m²).
    pub conductor_area_m2: f64,
    /// Length of one end-winding overhang per coil side (m).
    pub end_winding_length_m: f64,
    /// Permeance factor of the end-winding leakage (dimensionless, about 0.3 for
    /// double-layer windings).
    pub end_winding_permeance_factor: f64,
    /// Conductivity of the cage (S/m; die-cast aluminium hot).
    pub cage_conductivity_s_per_m: f64,
    /// Bar overhang beyond the stack at each end (m).
    pub bar_overhang_m: f64,
    /// End-ring axial width (m).
    pub end_ring_width_m: f64,
    /// End-ring radial height (m).
    pub end_ring_height_m: f64,
    /// Leakage inductance of one end-ring segment between two bars (H).
    pub end_ring_segment_inductance_h: f64,
    /// Lamination and shaft density (kg/m³), for the rotor inertia.
    pub steel_density_kg_m3: f64,
    /// Extra rotor inertia (fan, shaft extension; kg m²) added to the computed one.
    pub extra_rotor_inertia_kg_m2: f64,
}

impl Default for MotorDesign {
    fn default() -> Self {
        MotorDesign {
            rated_power_w: 11_000.0,
            rated_voltage_v: 415.0,
            rated_frequency_hz: 50.0,
            connection: Connection::Delta,
            poles: 4,
            stator_slots: 48,
            rotor_bars: 40,
            conductors_per_slot: 24,
            coil_pitch_slots: 10,
            bore_diameter_m: 0.165,
            stator_outer_diameter_m: 0.260,
            stack_length_m: 0.150,
            air_gap_m: 0.5e-3,
            stator_slot_depth_m: 0.020,
            stator_slot_width_m: 0.0062,
            stator_slot_opening_m: 0.003,
            stator_slot_opening_depth_m: 0.001,
            rotor_bar_depth_m: 0.018,
            rotor_bar_width_m: 0.006,
            rotor_slot_opening_m: 0.0015,
            rotor_slot_opening_depth_m: 0.0008,
            shaft_diameter_m: 0.055,
            iron_relative_permeability: 3000.0,
            copper_resistivity_ohm_m: 2.1e-8,
            conductor_area_m2: 2.0e-6,
            end_winding_length_m: 0.13,
            end_winding_permeance_factor: 0.3,
            cage_conductivity_s_per_m: 2.2e7,
            bar_overhang_m: 0.005,
            end_ring_width_m: 0.018,
            end_ring_height_m: 0.016,
            end_ring_segment_inductance_h: 8.0e-9,
            steel_density_kg_m3: 7800.0,
            extra_rotor_inertia_kg_m2: 0.005,
        }
    }
}

fn bad(field: &'static str, reason: impl Into<String>) -> FieldError {
    FieldError::new(field, reason)
}

impl MotorDesign {
    /// Checks ranges and the geometric consistency of the slots, teeth and yokes; the error
    /// names the member of the design (`air_gap_m`).
    pub fn validate(&self) -> Result<(), FieldError> {
        self.check_ranges()?;
        self.check_counts()?;
        self.check_proportions()
    }

    fn check_ranges(&self) -> Result<(), FieldError> {
        for (field, v) in [
            ("rated_power_w", self.rated_power_w),
            ("rated_voltage_v", self.rated_voltage_v),
            ("rated_frequency_hz", self.rated_frequency_hz),
            ("bore_diameter_m", self.bore_diameter_m),
            ("stator_outer_diameter_m", self.stator_outer_diameter_m),
            ("stack_length_m", self.stack_length_m),
            ("air_gap_m", self.air_gap_m),
            ("stator_slot_depth_m", self.stator_slot_depth_m),
            ("stator_slot_width_m", self.stator_slot_width_m),
            ("stator_slot_opening_m", self.stator_slot_opening_m),
            (
                "stator_slot_opening_depth_m",
                self.stator_slot_opening_depth_m,
            ),
            ("rotor_bar_depth_m", self.rotor_bar_depth_m),
            ("rotor_bar_width_m", self.rotor_bar_width_m),
            ("rotor_slot_opening_m", self.rotor_slot_opening_m),
            (
                "rotor_slot_opening_depth_m",
                self.rotor_slot_opening_depth_m,
            ),
            ("shaft_diameter_m", self.shaft_diameter_m),
            (
                "iron_relative_permeability",
                self.iron_relative_permeability,
            ),
            ("copper_resistivity_ohm_m", self.copper_resistivity_ohm_m),
            ("conductor_area_m2", self.conductor_area_m2),
            ("end_winding_length_m", self.end_winding_length_m),
            ("cage_conductivity_s_per_m", self.cage_conductivity_s_per_m),
            ("end_ring_width_m", self.end_ring_width_m),
            ("end_ring_height_m", self.end_ring_height_m),
            (
                "end_ring_segment_inductance_h",
                self.end_ring_segment_inductance_h,
            ),
            ("steel_density_kg_m3", self.steel_density_kg_m3),
        ] {
            positive(field, v)?;
        }
        for (field, v) in [
            (
                "end_winding_permeance_factor",
                self.end_winding_permeance_factor,
            ),
            ("bar_overhang_m", self.bar_overhang_m),
            ("extra_rotor_inertia_kg_m2", self.extra_rotor_inertia_kg_m2),
        ] {
            non_negative(field, v)?;
        }
        Ok(())
    }

    fn check_counts(&self) -> Result<(), FieldError> {
        if self.poles < 2 || self.poles % 2 != 0 || self.poles > 64 {
            return Err(bad(
                "poles",
                format!("must be even, 2 to 64, got {}", self.poles),
            ));
        }
        if !(6..=480).contains(&self.stator_slots) || self.stator_slots % (3 * self.poles) != 0 {
            return Err(bad(
                "stator_slots",
                format!(
                    "must be a multiple of 3 × poles = {} (an integral-slot winding), 6 to 480; got {}",
                    3 * self.poles,
                    self.stator_slots
                ),
            ));
        }
        if !(8..=400).contains(&self.rotor_bars) {
            return Err(bad(
                "rotor_bars",
                format!("must be 8 to 400, got {}", self.rotor_bars),
            ));
        }
        if self.conductors_per_slot == 0
            || self.conductors_per_slot % 2 != 0
            || self.conductors_per_slot > 1000
        {
            return Err(bad(
                "conductors_per_slot",
                format!(
                    "must be even (two layers), 2 to 1000, got {}",
                    self.conductors_per_slot
                ),
            ));
        }
        let full_pitch = self.stator_slots / self.poles;
        if self.coil_pitch_slots == 0 || self.coil_pitch_slots > full_pitch {
            return Err(bad(
                "coil_pitch_slots",
                format!(
                    "must be 1 to the full pitch {full_pitch} slots, got {}",
                    self.coil_pitch_slots
                ),
            ));
        }
        Ok(())
    }

    fn check_proportions(&self) -> Result<(), FieldError> {
        if self.air_gap_m >= 0.05 * self.bore_diameter_m {
            return Err(bad(
                "air_gap_m",
                format!(
                    "{} m is not small against the bore {} m (the permeance model assumes g ≪ r)",
                    self.air_gap_m, self.bore_diameter_m
                ),
            ));
        }
        if self.stator_slot_opening_m >= self.stator_slot_pitch_m() {
            return Err(bad(
                "stator_slot_opening_m",
                "must be narrower than the stator slot pitch",
            ));
        }
        if self.stator_slot_width_m >= self.stator_slot_pitch_m() {
            return Err(bad(
                "stator_slot_width_m",
                "must be narrower than the stator slot pitch at the bore",
            ));
        }
        if self.stator_yoke_height_m() <= 0.0 {
            return Err(bad(
                "stator_outer_diameter_m",
                "leaves no stator yoke below the slots",
            ));
        }
        if self.rotor_slot_opening_m >= self.rotor_slot_pitch_m()
            || self.rotor_bar_width_m >= self.rotor_slot_pitch_m()
        {
            return Err(bad(
                "rotor_bar_width_m",
                "the bar and its opening must be narrower than the rotor slot pitch",
            ));
        }
        if self.rotor_yoke_height_m() <= 0.0 {
            return Err(bad(
                "shaft_diameter_m",
                "leaves no rotor yoke between the bars and the shaft",
            ));
        }
        if self.rotor_tooth_width_m() <= 0.0 {
            return Err(bad(
                "rotor_bar_width_m",
                "leaves no rotor tooth at the bars' inner end",
            ));
        }
        Ok(())
    }

    /// Pole pairs p.
    pub fn pole_pairs(&self) -> usize {
        self.poles / 2
    }

    /// Radius in the middle of the air gap (m).
    pub fn gap_radius_m(&self) -> f64 {
        0.5 * self.bore_diameter_m - 0.5 * self.air_gap_m
    }

    /// Rotor outer radius (m).
    pub fn rotor_radius_m(&self) -> f64 {
        0.5 * self.bore_diameter_m - self.air_gap_m
    }

    /// Stator slot pitch at the bore (m).
    pub fn stator_slot_pitch_m(&self) -> f64 {
        PI * self.bore_diameter_m / self.stator_slots as f64
    }

    /// Rotor slot pitch at the rotor surface (m).
    pub fn rotor_slot_pitch_m(&self) -> f64 {
        2.0 * PI * self.rotor_radius_m() / self.rotor_bars as f64
    }

    /// Stator tooth width (m): the slot pitch at mid-slot depth minus the slot width.
    pub fn stator_tooth_width_m(&self) -> f64 {
        let r = 0.5 * self.bore_diameter_m
            + self.stator_slot_opening_depth_m
            + 0.5 * self.stator_slot_depth_m;
        2.0 * PI * r / self.stator_slots as f64 - self.stator_slot_width_m
    }

    /// Stator tooth length from the bore to the yoke (m).
    pub fn stator_tooth_length_m(&self) -> f64 {
        self.stator_slot_opening_depth_m + self.stator_slot_depth_m
    }

    /// Stator yoke (back iron) height (m).
    pub fn stator_yoke_height_m(&self) -> f64 {
        0.5 * (self.stator_outer_diameter_m - self.bore_diameter_m) - self.stator_tooth_length_m()
    }

    /// Rotor tooth length from the surface to the yoke (m).
    pub fn rotor_tooth_length_m(&self) -> f64 {
        self.rotor_slot_opening_depth_m + self.rotor_bar_depth_m
    }

    /// Rotor tooth width at mid-bar depth (m).
    pub fn rotor_tooth_width_m(&self) -> f64 {
        let r =
            self.rotor_radius_m() - self.rotor_slot_opening_depth_m - 0.5 * self.rotor_bar_depth_m;
        2.0 * PI * r / self.rotor_bars as f64 - self.rotor_bar_width_m
    }

    /// Rotor yoke height between the bars' bottom and the shaft (m).
    pub fn rotor_yoke_height_m(&self) -> f64 {
        self.rotor_radius_m() - self.rotor_tooth_length_m() - 0.5 * self.shaft_diameter_m
    }

    /// Series turns per phase: S · z / (2 · 3) (one parallel path).
    pub fn series_turns_per_phase(&self) -> f64 {
        (self.stator_slots * self.conductors_per_slot) as f64 / 6.0
    }

    /// Stator phase resistance (Ω): series turns × mean turn length × ρ / strand area.
    pub fn stator_resistance_ohm(&self) -> f64 {
        let turn_length = 2.0 * (self.stack_length_m + self.end_winding_length_m);
        self.copper_resistivity_ohm_m * self.series_turns_per_phase() * turn_length
            / self.conductor_area_m2
    }

    /// End-winding leakage inductance per phase (H), Pyrhönen's form
    /// L_ew = (4m/S) μ₀ N² l_ew λ_ew with m = 3.
    pub fn end_winding_inductance_h(&self) -> f64 {
        let n = self.series_turns_per_phase();
        4.0 * 3.0 / self.stator_slots as f64
            * MU_0
            * n
            * n
            * self.end_winding_length_m
            * self.end_winding_permeance_factor
    }

    /// Resistance of one healthy bar (Ω): length (stack plus overhangs) / (σ · area).
    pub fn bar_resistance_ohm(&self) -> f64 {
        (self.stack_length_m + 2.0 * self.bar_overhang_m)
            / (self.cage_conductivity_s_per_m * self.rotor_bar_width_m * self.rotor_bar_depth_m)
    }

    /// Resistance of one end-ring segment between two adjacent bars (Ω), at the ring's mean
    /// radius.
    pub fn end_ring_segment_resistance_ohm(&self) -> f64 {
        let r_mean =
            self.rotor_radius_m() - self.rotor_slot_opening_depth_m - 0.5 * self.rotor_bar_depth_m;
        let length = 2.0 * PI * r_mean / self.rotor_bars as f64;
        length / (self.cage_conductivity_s_per_m * self.end_ring_width_m * self.end_ring_height_m)
    }

    /// Rotor moment of inertia (kg m²): the laminated cylinder from the shaft to the surface
    /// with the bar slots replaced by aluminium, the shaft over twice the stack length, plus
    /// the extra inertia.
    pub fn rotor_inertia_kg_m2(&self) -> f64 {
        let l = self.stack_length_m;
        let ro = self.rotor_radius_m();
        let rs = 0.5 * self.shaft_diameter_m;
        let rho = self.steel_density_kg_m3;
        let cylinder = |r_out: f64, r_in: f64, length: f64, density: f64| {
            0.5 * PI * density * length * (r_out.powi(4) - r_in.powi(4))
        };
        let core = cylinder(ro, rs, l, rho);
        // Each bar swaps steel (7800) for aluminium (2700) at its centre radius.
        let r_bar = ro - self.rotor_slot_opening_depth_m - 0.5 * self.rotor_bar_depth_m;
        let bar_mass_difference = (rho - 2700.0)
            * self.rotor_bar_width_m
            * self.rotor_bar_depth_m
            * l
            * self.rotor_bars as f64;
        let shaft = cylinder(rs, 0.0, 2.0 * l, rho);
        core - bar_mass_difference * r_bar * r_bar + shaft + self.extra_rotor_inertia_kg_m2
    }

    /// Synchronous speed at frequency f (Hz of shaft rotation): f / p.
    pub fn synchronous_speed_hz(&self, supply_hz: f64) -> f64 {
        supply_hz / self.pole_pairs() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_design_is_consistent_and_sized_like_an_11_kw_machine() {
        let d = MotorDesign::default();
        d.validate().unwrap();
        assert_eq!(d.series_turns_per_phase(), 192.0);
        let rs = d.stator_resistance_ohm();
        assert!((0.8..1.5).contains(&rs), "R_s {rs}");
        let rb = d.bar_resistance_ohm();
        assert!((50e-6..110e-6).contains(&rb), "r_b {rb}");
        let re = d.end_ring_segment_resistance_ohm();
        assert!((0.5e-6..3e-6).contains(&re), "r_e {re}");
        let j = d.rotor_inertia_kg_m2();
        assert!((0.03..0.12).contains(&j), "J {j}");
        assert!(d.stator_tooth_width_m() > 4e-3 && d.rotor_tooth_width_m() > 4e-3);
        assert!(d.stator_yoke_height_m() > 0.02 && d.rotor_yoke_height_m() > 0.02);
    }

    #[test]
    fn validation_names_the_field() {
        let d = MotorDesign {
            stator_slots: 50,
            ..MotorDesign::default()
        };
        assert_eq!(d.validate().unwrap_err().path.to_string(), "stator_slots");
        let d = MotorDesign {
            shaft_diameter_m: 0.2,
            ..MotorDesign::default()
        };
        assert_eq!(
            d.validate().unwrap_err().path.to_string(),
            "shaft_diameter_m"
        );
        let d = MotorDesign {
            air_gap_m: f64::NAN,
            ..MotorDesign::default()
        };
        assert_eq!(d.validate().unwrap_err().path.to_string(), "air_gap_m");
    }
}
