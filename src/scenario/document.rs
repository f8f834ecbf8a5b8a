//! A simulation scenario: geometry, physical parameters, operating point, fault, duration and
//! sampling, as one serde document (documented in `openapi.yaml` as `Scenario`).
//!
//! # Operating point of the paper
//! The rig runs the motor from a 30 Hz supply at 35 % load (section 4); the motor, and in
//! the decoupled cases the sun, turns at f_s = 14.911 Hz (slip
//! 0.0059). The load is 35 % of the rated output torque: the 11 kW motor's rated torque
//! 11 000 W / (1465 rpm · 2π/60) = 71.7 N m times the stage ratio 1 + 62/13 = 5.769 gives
//! 413.7 N m at the carrier, of which 35 % is 144.8 N m.

use serde::{Deserialize, Serialize};

use super::motor_scenario::MotorScenario;
use super::stage_model::GearPhysics;
use crate::gear::crack::ToothCrack;
use crate::gear::geometry::GearParams;
use crate::gear::mesh_stiffness::MeshStiffnessOptions;

/// Default sun speed (Hz): the paper's motor speed at the 30 Hz, 35 % load point.
pub const PAPER_SUN_SPEED_HZ: f64 = 14.911;
/// Default carrier load torque (N m): 35 % of the rated output torque (module docs).
pub const PAPER_LOAD_TORQUE_N_M: f64 = 144.8;

/// How the sun is driven.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SunDrive {
    /// The sun turns at exactly `sun_speed_hz` (the paper's "decoupled with motor": the gear
    /// alone, driven directly).
    #[default]
    Speed,
    /// A constant torque acts on the sun, `sun_torque_n_m`; the stage settles where the
    /// carrier load (with its viscous part) balances it.
    Torque,
}

/// The operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperatingPoint {
    /// How the sun is driven.
    pub drive: SunDrive,
    /// Sun speed (Hz): prescribed for `speed`, the initial speed for `torque`.
    pub sun_speed_hz: f64,
    /// Torque on the sun (N m) for the `torque` drive; `None` = the torque that balances the
    /// load at `sun_speed_hz`.
    pub sun_torque_n_m: Option<f64>,
    /// Load torque on the carrier (N m), opposing its rotation.
    pub load_torque_n_m: f64,
    /// Viscous part of the load (N m s/rad) about the nominal carrier speed: makes the torque
    /// drive speed-stable (a real load, e.g. the rig's DC generator, has one).
    pub load_damping_n_m_s: f64,
}

impl Default for OperatingPoint {
    fn default() -> Self {
        OperatingPoint {
            drive: SunDrive::Speed,
            sun_speed_hz: PAPER_SUN_SPEED_HZ,
            sun_torque_n_m: None,
            load_torque_n_m: PAPER_LOAD_TORQUE_N_M,
            load_damping_n_m_s: 20.0,
        }
    }
}

/// A simulation scenario. Every field has a default; a JSON document names only what it
/// changes. Unknown fields are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Name (a preset's name, or the user's).
    pub name: String,
    /// Tooth geometry and material.
    pub gear: GearParams,
    /// Masses, supports and damping.
    pub physics: GearPhysics,
    /// Mesh stiffness tabulation (table resolution, crack slices, spacing errors).
    pub mesh: MeshStiffnessOptions,
    /// Operating point.
    pub operating: OperatingPoint,
    /// A planet tooth root crack, or none (healthy).
    pub crack: Option<ToothCrack>,
    /// The induction motor driving the sun through a shaft (the coupled system); `null` =
    /// decoupled, the sun driven as `operating.drive` says. When present the motor sets the
    /// speed: `operating.drive`, `sun_speed_hz` and `sun_torque_n_m` are not used.
    pub motor: Option<MotorScenario>,
    /// Recorded duration (s).
    pub duration_s: f64,
    /// Simulated time before recording (s): lets the start transient decay.
    pub settle_s: f64,
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Integration steps per output sample; `null` = chosen from the highest natural
    /// frequency (see `gear::simulation`).
    pub substeps: Option<u32>,
    /// Low-pass (8th-order Butterworth at 0.35 × sample rate) every recorded signal before
    /// sampling, as an acquisition system would (see `gear::anti_alias`).
    pub anti_alias: bool,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "custom".into(),
            gear: GearParams::default(),
            physics: GearPhysics::default(),
            mesh: MeshStiffnessOptions::default(),
            operating: OperatingPoint::default(),
            crack: None,
            motor: None,
            duration_s: 3.0,
            settle_s: 0.2,
            sample_rate_hz: 20_000.0,
            substeps: None,
            anti_alias: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_json_round_trips_and_defaults_fill_in() {
        let s: Scenario = serde_json::from_str(r#"{"name": "x", "duration_s": 0.5}"#).unwrap();
        assert_eq!(s.duration_s, 0.5);
        assert_eq!(s.sample_rate_hz, 20_000.0);
        let back: Scenario = serde_json::from_value(serde_json::to_value(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        assert!(serde_json::from_str::<Scenario>(r#"{"durations": 1}"#).is_err());
    }
}
