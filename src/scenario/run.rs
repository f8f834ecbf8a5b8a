//! A scenario end to end: geometry, mesh stiffness tables, the stage model, its natural
//! modes, the time integration (with the motor for a coupled scenario). The diagnostics of
//! the simulated record are in [`super::record_analysis`].
//!
//! Shared by `motorgear simulate`, the campaign and the service's simulation jobs.

use std::time::Instant;

use super::document::{Scenario, SunDrive};
use super::motor_drive::MotorDrive;
use super::stage_model::{build_model, linear_model, stage_meshes, sun_inertia_kg_m2};
use super::start_up::operating_point;
use super::summary::{MotorSummary, SimulationSummary, StageFrequencies};
use crate::diagnostics::frequencies::gear_frequencies;
use crate::diagnostics::kinematics::PlanetaryStage;
use crate::gear::geometry::StageGeometry;
use crate::gear::lateral_torsional::{DriveShaft, SunInput};
use crate::gear::modal::modal_summary;
use crate::gear::outputs::SimulationTable;
use crate::gear::simulation::{
    check_settings, run_with_drive, Drive, RunSettings, SimulationError,
};
use crate::motor::equivalent_circuit::EquivalentCircuit;
use crate::motor::induction_motor::InductionMotor;
use crate::progress::Progress;

/// Why a scenario did not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// The scenario is invalid (the message names the field).
    #[error("{0}")]
    Invalid(String),
    /// The integration diverged or found no equilibrium: the parameters are not physical.
    #[error("{0}")]
    Failed(String),
    /// Cancelled on request.
    #[error("cancelled")]
    Cancelled,
}

/// Magnetising time of a coupled run before its settling (s); see
/// `scenario::start_up`.
pub const MAGNETISE_S: f64 = 0.3;

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationRun {
    /// What was run.
    pub scenario: Scenario,
    /// Summary.
    pub summary: SimulationSummary,
    /// The recorded series.
    pub table: SimulationTable,
}

/// The planet whose sun-planet mesh force the diagnostics average: the cracked one, else the
/// first (1-based, as in the column names).
pub fn faulty_planet(scenario: &Scenario) -> usize {
    scenario.crack.as_ref().map(|c| c.planet + 1).unwrap_or(1)
}

fn check_operating(scenario: &Scenario) -> Result<(), SimulateError> {
    let op = &scenario.operating;
    if !(op.sun_speed_hz.is_finite() && op.sun_speed_hz > 0.0 && op.sun_speed_hz < 300.0) {
        return Err(SimulateError::Invalid(format!(
            "operating.sun_speed_hz: must be in (0, 300) Hz, got {}",
            op.sun_speed_hz
        )));
    }
    if !(op.load_torque_n_m.is_finite() && op.load_torque_n_m > 0.0 && op.load_torque_n_m < 1e5) {
        return Err(SimulateError::Invalid(format!(
            "operating.load_torque_n_m: must be in (0, 1e5) N m (it loads the meshes; contact needs a load), got {}",
            op.load_torque_n_m
        )));
    }
    if !(op.load_damping_n_m_s.is_finite() && op.load_damping_n_m_s >= 0.0) {
        return Err(SimulateError::Invalid(format!(
            "operating.load_damping_n_m_s: must be non-negative, got {}",
            op.load_damping_n_m_s
        )));
    }
    if let Some(t) = op.sun_torque_n_m {
        if !t.is_finite() {
            return Err(SimulateError::Invalid(
                "operating.sun_torque_n_m: must be finite".into(),
            ));
        }
    }
    Ok(())
}

/// The cheap checks of a scenario (everything but the integration): geometry, crack,
/// physics, operating point, run settings. The service runs them before it answers 202.
pub fn validate(scenario: &Scenario) -> Result<(), SimulateError> {
    let invalid = |e: &dyn std::fmt::Display| SimulateError::Invalid(e.to_string());
    let geometry = StageGeometry::new(&scenario.gear).map_err(|e| invalid(&e))?;
    if let Some(c) = &scenario.crack {
        c.validate_for(&geometry).map_err(|e| invalid(&e))?;
    }
    scenario.physics.validate().map_err(|e| invalid(&e))?;
    check_operating(scenario)?;
    if let Some(m) = &scenario.motor {
        m.validate().map_err(SimulateError::Invalid)?;
    }
    let omega_s = 2.0 * std::f64::consts::PI * scenario.operating.sun_speed_hz;
    check_settings(&RunSettings {
        input: SunInput::Speed(omega_s),
        sun_speed_rad_s: omega_s,
        settle_s: scenario.settle_s,
        duration_s: scenario.duration_s,
        sample_rate_hz: scenario.sample_rate_hz,
        substeps: scenario.substeps,
        anti_alias: scenario.anti_alias,
    })
    .map_err(|e| invalid(&e))?;
    if scenario.mesh.table_points > 1_000_000 || scenario.mesh.crack_slices > 10_000 {
        return Err(SimulateError::Invalid(
            "mesh.table_points (at most 1e6) or mesh.crack_slices (at most 1e4) too large".into(),
        ));
    }
    Ok(())
}

/// Runs a scenario.
pub fn simulate(
    scenario: &Scenario,
    progress: &dyn Progress,
) -> Result<SimulationRun, SimulateError> {
    let invalid = |e: &dyn std::fmt::Display| SimulateError::Invalid(e.to_string());
    progress.report(0.0, "geometry and mesh stiffness");
    let geometry = StageGeometry::new(&scenario.gear).map_err(|e| invalid(&e))?;
    if let Some(c) = &scenario.crack {
        c.validate_for(&geometry).map_err(|e| invalid(&e))?;
    }
    scenario.physics.validate().map_err(|e| invalid(&e))?;
    let meshes = stage_meshes(&geometry, scenario.crack.as_ref(), &scenario.mesh)
        .map_err(|e| invalid(&e))?;
    let planet = faulty_planet(scenario) - 1;
    let sun_planet_mesh = meshes.sun[planet].summary();
    let ring_planet_mesh = meshes.ring[planet].summary();
    let k_sp = meshes.sun[0].mean_stiffness();
    let k_rp = meshes.ring[0].mean_stiffness();
    let op = &scenario.operating;
    check_operating(scenario)?;
    let (rbs, rbr) = (geometry.sun.base_radius_m, geometry.ring.base_radius_m);
    let carrier_per_sun = rbs / (rbs + rbr);
    // Coupled: the motor, its start-up speed from the equivalent circuit, the shaft.
    let mut motor_summary = None;
    let motor = match &scenario.motor {
        None => None,
        Some(ms) => {
            ms.validate().map_err(SimulateError::Invalid)?;
            progress.report(0.0, "motor permeance network");
            let t = Instant::now();
            let motor = InductionMotor::new(&ms.design, &ms.supply, &ms.bar_faults)
                .map_err(|e| SimulateError::Invalid(format!("motor: {e}")))?;
            let table_wall_s = t.elapsed().as_secs_f64();
            let point =
                operating_point(&ms.design, &ms.supply, op.load_torque_n_m, carrier_per_sun)
                    .map_err(SimulateError::Invalid)?;
            let substeps = motor
                .substeps_for(1.0 / scenario.sample_rate_hz)
                .map_err(|e| SimulateError::Invalid(format!("motor.{e}")))?;
            motor_summary = Some(MotorSummary {
                line_voltage_v: ms.supply.line_voltage(&ms.design),
                supply_frequency_hz: ms.supply.frequency_hz,
                operating_point: point,
                equivalent_circuit: EquivalentCircuit::new(&ms.design),
                broken_bars: motor.cage().broken.clone(),
                rotor_inertia_kg_m2: ms.design.rotor_inertia_kg_m2(),
                electrical_substeps: substeps,
                magnetise_s: MAGNETISE_S,
                table_wall_s,
            });
            Some((motor, point))
        }
    };
    let sun_speed_hz = motor
        .as_ref()
        .map(|(_, p)| p.rotor_speed_hz)
        .unwrap_or(op.sun_speed_hz);
    let omega_s = 2.0 * std::f64::consts::PI * sun_speed_hz;
    let omega_c = omega_s * carrier_per_sun;
    let modes = modal_summary(&linear_model(&geometry, &scenario.physics, k_sp, k_rp))
        .map_err(|e| SimulateError::Failed(format!("modal analysis: {e}")))?;
    let shaft = scenario.motor.as_ref().map(|ms| {
        let j_sun = sun_inertia_kg_m2(&geometry, &scenario.physics);
        DriveShaft {
            stiffness_n_m_per_rad: ms.shaft.stiffness_n_m_per_rad,
            damping_n_m_s_per_rad: 2.0
                * ms.shaft.damping_ratio
                * (ms.shaft.stiffness_n_m_per_rad * j_sun).sqrt(),
            rotor_inertia_kg_m2: ms.design.rotor_inertia_kg_m2(),
        }
    });
    let model = build_model(
        &geometry,
        &scenario.physics,
        meshes,
        op.load_torque_n_m,
        op.load_damping_n_m_s,
        omega_c,
        shaft,
    )
    .map_err(|e| invalid(&e))?;
    let input = match (&motor, op.drive) {
        (Some((_, p)), _) => SunInput::Torque(p.motor_torque_n_m),
        (None, SunDrive::Speed) => SunInput::Speed(omega_s),
        (None, SunDrive::Torque) => SunInput::Torque(
            op.sun_torque_n_m
                .unwrap_or(op.load_torque_n_m * carrier_per_sun),
        ),
    };
    let settings = RunSettings {
        input,
        sun_speed_rad_s: omega_s,
        settle_s: scenario.settle_s,
        duration_s: scenario.duration_s,
        sample_rate_hz: scenario.sample_rate_hz,
        substeps: scenario.substeps,
        anti_alias: scenario.anti_alias,
    };
    let capacity = (scenario.duration_s * scenario.sample_rate_hz).clamp(0.0, 2e8) as usize;
    let mut table = SimulationTable::new(geometry.n_planets, capacity);
    if motor.is_some() {
        table = table.with_motor_columns();
    }
    let mut drive = match &motor {
        None => None,
        Some((m, _)) => {
            progress.report(0.0, "magnetising the motor");
            Some(
                MotorDrive::magnetised(m, omega_s, 0.0, MAGNETISE_S, 1.0 / scenario.sample_rate_hz)
                    .map_err(|e| SimulateError::Failed(format!("motor: {e}")))?,
            )
        }
    };
    let started = Instant::now();
    let step = run_with_drive(
        &model,
        &settings,
        drive.as_mut().map(|d| d as &mut dyn Drive),
        &mut table,
        progress,
    )
    .map_err(|e| match e {
        SimulationError::Cancelled => SimulateError::Cancelled,
        SimulationError::Settings { field, reason } => {
            SimulateError::Invalid(format!("{field}: {reason}"))
        }
        other => SimulateError::Failed(other.to_string()),
    })?;
    let integration_wall_s = started.elapsed().as_secs_f64();
    let stage = stage_of(&geometry);
    let f = gear_frequencies(&stage, sun_speed_hz);
    let summary = SimulationSummary {
        scenario: scenario.name.clone(),
        geometry,
        sun_planet_mesh,
        ring_planet_mesh,
        modes,
        frequencies: StageFrequencies {
            sun_hz: sun_speed_hz,
            carrier_hz: f.carrier_hz,
            planet_relative_hz: f.planet_spin_hz,
            mesh_hz: f.mesh_hz,
        },
        step: step.into(),
        samples: table.len(),
        integration_wall_s,
        motor: motor_summary,
    };
    Ok(SimulationRun {
        scenario: scenario.clone(),
        summary,
        table,
    })
}

fn stage_of(g: &StageGeometry) -> PlanetaryStage {
    PlanetaryStage {
        sun_teeth: g.sun.teeth as u32,
        planet_teeth: g.planet.teeth as u32,
        ring_teeth: g.ring.teeth as u32,
        planets: g.n_planets as u32,
    }
}
