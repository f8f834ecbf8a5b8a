//! A simulation scenario: geometry, physical parameters, operating point, fault, duration and
//! sampling, as one serde document (documented in `openapi.yaml` as `Scenario`), with the
//! paper's decoupled presets and `key=value` overrides.
//!
//! # Operating point of the paper
//! The rig runs the motor from a 30 Hz supply at 35 % load (section 4); the motor, and in
//! the decoupled cases the sun, turns at f_s = 14.911 Hz (physics notes §4, §5: slip
//! 0.0059). The load is 35 % of the rated output torque: the 11 kW motor's rated torque
//! 11 000 W / (1465 rpm · 2π/60) = 71.7 N m times the stage ratio 1 + 62/13 = 5.769 gives
//! 413.7 N m at the carrier, of which 35 % is 144.8 N m.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::crack::ToothCrack;
use super::geometry::GearParams;
use super::mesh_stiffness::MeshStiffnessOptions;
use super::stage_model::GearPhysics;
use crate::motor::cage::BarFault;
use crate::motor::motor_scenario::MotorScenario;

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

/// Names of the presets.
pub const PRESETS: [&str; 10] = [
    "g0", "g25", "g50", "g75", "b0g0", "b1g0", "b1g25", "b1g75", "b0g25", "b0g75",
];

/// Settling time of the coupled presets (s): the electromechanical transient after the
/// magnetised start (see `coupled::operating_point`), with margin.
pub const COUPLED_SETTLE_S: f64 = 0.5;

/// A preset: the paper's cases (tables 3-5). `gN`: decoupled, sun driven at 14.911 Hz, a
/// root crack of level N % on tooth 0 of planet 1 (`g0` healthy). `bKgN`: coupled with the
/// default motor on the 30 Hz supply, K broken bars (bar 0), the same crack; 35 % load.
pub fn preset(name: &str) -> Option<Scenario> {
    let (broken, level) = match name {
        "g0" => (None, 0.0),
        "g25" => (None, 0.25),
        "g50" => (None, 0.5),
        "g75" => (None, 0.75),
        "b0g0" => (Some(0), 0.0),
        "b1g0" => (Some(1), 0.0),
        "b1g25" => (Some(1), 0.25),
        "b1g75" => (Some(1), 0.75),
        "b0g25" => (Some(0), 0.25),
        "b0g75" => (Some(0), 0.75),
        _ => return None,
    };
    let motor = broken.map(|k| MotorScenario {
        bar_faults: (0..k)
            .map(|bar| BarFault {
                bar,
                resistance_factor: None,
            })
            .collect(),
        ..MotorScenario::default()
    });
    Some(Scenario {
        name: name.to_string(),
        crack: (level > 0.0).then(|| ToothCrack {
            level,
            ..ToothCrack::default()
        }),
        settle_s: if motor.is_some() {
            COUPLED_SETTLE_S
        } else {
            Scenario::default().settle_s
        },
        motor,
        ..Scenario::default()
    })
}

/// A `key=value` override that cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--set {key}: {reason}")]
pub struct OverrideError {
    /// The dotted key.
    pub key: String,
    /// Why.
    pub reason: String,
}

impl Scenario {
    /// Applies `key=value` overrides, keys dotted paths into the scenario document
    /// (`operating.load_torque_n_m=200`, `crack.level=0.5`, `gear.module_m=0.003`). The value
    /// is read as JSON when it parses (numbers, `true`, `null`, arrays), else as a string.
    /// Setting a field of an absent `crack` creates it with defaults first.
    pub fn with_overrides<'a>(
        &self,
        overrides: impl IntoIterator<Item = &'a str>,
    ) -> Result<Scenario, OverrideError> {
        let mut doc = serde_json::to_value(self).map_err(|e| OverrideError {
            key: String::new(),
            reason: e.to_string(),
        })?;
        let mut last_key = String::new();
        for item in overrides {
            let (key, raw) = item.split_once('=').ok_or_else(|| OverrideError {
                key: item.to_string(),
                reason: "expected key=value".into(),
            })?;
            let key = key.trim();
            last_key = key.to_string();
            let value: Value =
                serde_json::from_str(raw).unwrap_or_else(|_| Value::String(raw.to_string()));
            set_path(&mut doc, key, value)?;
        }
        serde_json::from_value(doc).map_err(|e| OverrideError {
            key: last_key,
            reason: e.to_string(),
        })
    }
}

fn set_path(doc: &mut Value, key: &str, value: Value) -> Result<(), OverrideError> {
    let err = |reason: String| OverrideError {
        key: key.to_string(),
        reason,
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("empty path segment".into()));
    }
    let mut node = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        if node.is_null() {
            // An absent optional section (e.g. `crack`): start from its defaults.
            *node = match parts[..i] {
                ["crack"] => {
                    serde_json::to_value(ToothCrack::default()).map_err(|e| err(e.to_string()))?
                }
                ["motor"] => serde_json::to_value(MotorScenario::default())
                    .map_err(|e| err(e.to_string()))?,
                _ => Value::Object(Default::default()),
            };
        }
        let Value::Object(map) = node else {
            return Err(err(format!("`{}` is not a section", parts[..i].join("."))));
        };
        if !map.contains_key(*part) {
            return Err(err(format!(
                "unknown field `{part}`; known here: {}",
                map.keys().cloned().collect::<Vec<_>>().join(", ")
            )));
        }
        if last {
            map.insert((*part).to_string(), value);
            return Ok(());
        }
        // Checked just above.
        node = map
            .get_mut(*part)
            .ok_or_else(|| err("unreachable".into()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_differ_only_in_the_crack_level() {
        let g0 = preset("g0").unwrap();
        assert!(g0.crack.is_none() && g0.motor.is_none());
        let b1g25 = preset("b1g25").unwrap();
        assert_eq!(b1g25.motor.as_ref().unwrap().bar_faults.len(), 1);
        assert_eq!(b1g25.crack.as_ref().unwrap().level, 0.25);
        assert!(preset("b0g0").unwrap().motor.unwrap().bar_faults.is_empty());
        for (name, level) in [("g25", 0.25), ("g50", 0.5), ("g75", 0.75)] {
            let s = preset(name).unwrap();
            assert_eq!(s.crack.as_ref().unwrap().level, level);
            assert_eq!(
                Scenario {
                    crack: None,
                    name: "g0".into(),
                    ..s
                },
                g0
            );
        }
        assert!(preset("g100").is_none());
    }

    #[test]
    fn overrides_set_nested_fields_and_reject_unknown_ones() {
        let s = preset("g0").unwrap();
        let t = s
            .with_overrides([
                "operating.load_torque_n_m=200",
                "crack.level=0.5",
                "duration_s=1",
            ])
            .unwrap();
        assert_eq!(t.operating.load_torque_n_m, 200.0);
        assert_eq!(t.crack.unwrap().level, 0.5);
        assert_eq!(t.duration_s, 1.0);
        let e = s.with_overrides(["operating.speed=3"]).unwrap_err();
        assert!(e.to_string().contains("unknown field `speed`"), "{e}");
        let e = s.with_overrides(["duration_s=abc"]).unwrap_err();
        assert!(e.to_string().contains("duration_s"), "{e}");
        let e = s.with_overrides(["duration_s"]).unwrap_err();
        assert!(e.to_string().contains("key=value"), "{e}");
    }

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
