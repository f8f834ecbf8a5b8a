//! The motor section of a coupled scenario: design, supply, rotor bar faults, the shaft to
//! the sun, and the magnetising start.

use serde::{Deserialize, Serialize};

use crate::motor::cage::{BarFault, Cage};
use crate::motor::design::MotorDesign;
use crate::motor::supply::Supply;

/// The torsional shaft between the motor rotor and the sun (the rig's flexible coupling and
/// the sun shaft).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShaftParams {
    /// Torsional stiffness k_sh (N m/rad). Default: a 28 mm steel shaft 0.2 m long,
    /// G J_p/ℓ = 80 GPa · π 0.028⁴/32 / 0.2 ≈ 2.4e4, rounded to 2e4 for the coupling's
    /// compliance.
    pub stiffness_n_m_per_rad: f64,
    /// Damping ratio of the shaft against the sun's inertia: c_sh = 2 ζ √(k_sh J_sun).
    pub damping_ratio: f64,
}

impl Default for ShaftParams {
    fn default() -> Self {
        ShaftParams {
            stiffness_n_m_per_rad: 2.0e4,
            damping_ratio: 0.05,
        }
    }
}

/// The motor of a coupled run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct MotorScenario {
    /// Geometry, winding, materials (default: the 11 kW 48/40 design).
    pub design: MotorDesign,
    /// Supply (default 30 Hz at constant V/f: 249 V, the paper's operating point).
    pub supply: Supply,
    /// Broken or partially broken bars (empty = healthy cage).
    pub bar_faults: Vec<BarFault>,
    /// The shaft to the sun.
    pub shaft: ShaftParams,
}

impl MotorScenario {
    /// Checks what can be checked without building the model.
    pub fn validate(&self) -> Result<(), String> {
        self.design.validate().map_err(|e| e.to_string())?;
        self.supply
            .validate(&self.design)
            .map_err(|e| format!("motor.{e}"))?;
        Cage::new(&self.design, &self.bar_faults).map_err(|e| format!("motor.{e}"))?;
        let k = self.shaft.stiffness_n_m_per_rad;
        if !(k.is_finite() && k > 0.0 && k < 1e9) {
            return Err(format!(
                "motor.shaft.stiffness_n_m_per_rad: must be in (0, 1e9), got {k}"
            ));
        }
        let z = self.shaft.damping_ratio;
        if !(z.is_finite() && (0.0..=5.0).contains(&z)) {
            return Err(format!(
                "motor.shaft.damping_ratio: must be in [0, 5], got {z}"
            ));
        }
        Ok(())
    }
}
