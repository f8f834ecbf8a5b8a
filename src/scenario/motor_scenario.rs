//! The motor section of a coupled scenario: design, supply, rotor bar faults, the shaft to
//! the sun, and the magnetising start.

use std::ops::Bound::Excluded;

use serde::{Deserialize, Serialize};

use crate::field_error::{in_range, FieldError, Within};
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
    /// Checks what can be checked without building the model; the error's path starts at
    /// this section (`design.air_gap_m`, `bar_faults[0].bar`).
    pub fn validate(&self) -> Result<(), FieldError> {
        self.design.validate().within("design")?;
        self.supply.validate(&self.design).within("supply")?;
        Cage::new(&self.design, &self.bar_faults)?;
        self.shaft.validate().within("shaft")
    }
}

impl ShaftParams {
    /// Checks the ranges, naming the member (`damping_ratio`).
    pub fn validate(&self) -> Result<(), FieldError> {
        in_range(
            "stiffness_n_m_per_rad",
            self.stiffness_n_m_per_rad,
            (Excluded(0.0), Excluded(1e9)),
            "(0, 1e9)",
        )?;
        in_range("damping_ratio", self.damping_ratio, 0.0..=5.0, "[0, 5]")?;
        Ok(())
    }
}
