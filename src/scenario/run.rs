//! A scenario end to end: geometry, mesh stiffness tables, the stage model, its natural
//! modes, the time integration (with the motor for a coupled scenario). The diagnostics of
//! the simulated record are in [`super::record_analysis`].
//!
//! Shared by `motorgear simulate`, the campaign and the service's simulation jobs.

use std::time::Instant;

use std::ops::Bound::Excluded;

use super::document::{OperatingPoint, Scenario, SunDrive};
use super::motor_drive::MotorDrive;
use super::motor_scenario::MotorScenario;
use super::stage_model::{build_model, linear_model, stage_meshes, sun_inertia_kg_m2, GearPhysics};
use super::start_up::{operating_point, OperatingPoint as OperatingPointPrediction};
use super::summary::{MotorSummary, SimulationSummary, StageFrequencies};
use crate::diagnostics::frequencies::gear_frequencies;
use crate::diagnostics::kinematics::PlanetaryStage;
use crate::field_error::{finite, in_range, non_negative, FieldError, Within};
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
    /// The scenario is invalid: the path names the member of the scenario document
    /// (`gear.x_ring`, `motor.bar_faults[0].resistance_factor`).
    #[error("{0}")]
    Invalid(FieldError),
    /// The integration diverged or found no equilibrium: the parameters are not physical.
    #[error("{0}")]
    Failed(String),
    /// Cancelled on request.
    #[error("cancelled")]
    Cancelled,
}

impl From<FieldError> for SimulateError {
    fn from(e: FieldError) -> SimulateError {
        SimulateError::Invalid(e)
    }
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

/// The operating section's ranges, naming its member (`sun_speed_hz`).
fn check_operating(op: &OperatingPoint) -> Result<(), FieldError> {
    in_range(
        "sun_speed_hz",
        op.sun_speed_hz,
        (Excluded(0.0), Excluded(300.0)),
        "(0, 300) Hz",
    )?;
    in_range(
        "load_torque_n_m",
        op.load_torque_n_m,
        (Excluded(0.0), Excluded(1e5)),
        "(0, 1e5) N m (it loads the meshes; contact needs a load)",
    )?;
    non_negative("load_damping_n_m_s", op.load_damping_n_m_s)?;
    if let Some(t) = op.sun_torque_n_m {
        finite("sun_torque_n_m", t)?;
    }
    Ok(())
}

/// The run settings of a scenario, with the sun at its operating speed.
fn run_settings(scenario: &Scenario, input: SunInput, sun_speed_rad_s: f64) -> RunSettings {
    RunSettings {
        input,
        sun_speed_rad_s,
        settle_s: scenario.settle_s,
        duration_s: scenario.duration_s,
        sample_rate_hz: scenario.sample_rate_hz,
        substeps: scenario.substeps,
        anti_alias: scenario.anti_alias,
    }
}

/// A simulation error as a scenario's: bad settings name their scenario member (the names
/// are the same), the rest is a failed run.
fn from_simulation(e: SimulationError) -> SimulateError {
    match e {
        SimulationError::Cancelled => SimulateError::Cancelled,
        SimulationError::Settings(e) => SimulateError::Invalid(e),
        other => SimulateError::Failed(other.to_string()),
    }
}

/// The geometry and the checks of the gear's sections: `gear`, `crack`, `physics`,
/// `operating`.
fn checked_geometry(scenario: &Scenario) -> Result<StageGeometry, FieldError> {
    let geometry = StageGeometry::new(&scenario.gear).within("gear")?;
    if let Some(c) = &scenario.crack {
        c.validate_for(&geometry).within("crack")?;
    }
    scenario.physics.validate().within("physics")?;
    check_operating(&scenario.operating).within("operating")?;
    Ok(geometry)
}

/// The cheap checks of a scenario (everything but the integration): geometry, crack,
/// physics, operating point, motor, run settings. The service runs them before it answers
/// 202; the error's path names the scenario's member (the campaign puts `scenarios[i]` in
/// front).
pub fn validate(scenario: &Scenario) -> Result<(), FieldError> {
    checked_geometry(scenario)?;
    if let Some(m) = &scenario.motor {
        m.validate().within("motor")?;
    }
    let omega_s = 2.0 * std::f64::consts::PI * scenario.operating.sun_speed_hz;
    check_settings(&run_settings(scenario, SunInput::Speed(omega_s), omega_s))?;
    // The lower limits need the tables and fail the job instead (see the mesh options).
    if scenario.mesh.table_points > 1_000_000 {
        let n = scenario.mesh.table_points;
        let e = FieldError::new("table_points", format!("must be at most 1e6, got {n}"));
        return Err(e.within("mesh"));
    }
    if scenario.mesh.crack_slices > 10_000 {
        let n = scenario.mesh.crack_slices;
        let e = FieldError::new("crack_slices", format!("must be at most 1e4, got {n}"));
        return Err(e.within("mesh"));
    }
    Ok(())
}

/// A coupled run's motor: the model, its start-up point and what the summary says of it.
struct CoupledMotor {
    motor: InductionMotor,
    point: OperatingPointPrediction,
    summary: MotorSummary,
}

/// Builds the motor of a coupled scenario and its start-up speed from the equivalent
/// circuit (see [`super::start_up`]).
fn coupled_motor(
    ms: &MotorScenario,
    scenario: &Scenario,
    carrier_per_sun: f64,
    progress: &dyn Progress,
) -> Result<CoupledMotor, FieldError> {
    ms.validate().within("motor")?;
    progress.report(0.0, "motor permeance network");
    let t = Instant::now();
    let motor = InductionMotor::new(&ms.design, &ms.supply, &ms.bar_faults)
        .map_err(|e| FieldError::new("motor", e.0))?;
    let table_wall_s = t.elapsed().as_secs_f64();
    let load = scenario.operating.load_torque_n_m;
    let point = operating_point(&ms.design, &ms.supply, load, carrier_per_sun)?;
    let substeps = motor
        .substeps_for(1.0 / scenario.sample_rate_hz)
        .within("motor")?;
    let summary = MotorSummary {
        line_voltage_v: ms.supply.line_voltage(&ms.design),
        supply_frequency_hz: ms.supply.frequency_hz,
        operating_point: point,
        equivalent_circuit: EquivalentCircuit::new(&ms.design),
        broken_bars: motor.cage().broken.clone(),
        rotor_inertia_kg_m2: ms.design.rotor_inertia_kg_m2(),
        electrical_substeps: substeps,
        magnetise_s: MAGNETISE_S,
        table_wall_s,
    };
    Ok(CoupledMotor {
        motor,
        point,
        summary,
    })
}

/// The torsional shaft from the motor rotor to the sun, its damping from the ratio against
/// the sun's inertia: c_sh = 2 ζ √(k_sh J_sun).
fn drive_shaft(ms: &MotorScenario, geometry: &StageGeometry, physics: &GearPhysics) -> DriveShaft {
    let j_sun = sun_inertia_kg_m2(geometry, physics);
    DriveShaft {
        stiffness_n_m_per_rad: ms.shaft.stiffness_n_m_per_rad,
        damping_n_m_s_per_rad: 2.0
            * ms.shaft.damping_ratio
            * (ms.shaft.stiffness_n_m_per_rad * j_sun).sqrt(),
        rotor_inertia_kg_m2: ms.design.rotor_inertia_kg_m2(),
    }
}

/// Runs a scenario.
pub fn simulate(
    scenario: &Scenario,
    progress: &dyn Progress,
) -> Result<SimulationRun, SimulateError> {
    progress.report(0.0, "geometry and mesh stiffness");
    let geometry = checked_geometry(scenario)?;
    let meshes = stage_meshes(&geometry, scenario.crack.as_ref(), &scenario.mesh)?;
    let planet = faulty_planet(scenario) - 1;
    let sun_planet_mesh = meshes.sun[planet].summary();
    let ring_planet_mesh = meshes.ring[planet].summary();
    let k_sp = meshes.sun[0].mean_stiffness();
    let k_rp = meshes.ring[0].mean_stiffness();
    let op = &scenario.operating;
    let (rbs, rbr) = (geometry.sun.base_radius_m, geometry.ring.base_radius_m);
    let carrier_per_sun = rbs / (rbs + rbr);
    // Coupled: the motor, its start-up speed from the equivalent circuit, the shaft.
    let motor = match &scenario.motor {
        None => None,
        Some(ms) => Some(coupled_motor(ms, scenario, carrier_per_sun, progress)?),
    };
    let sun_speed_hz = motor
        .as_ref()
        .map(|m| m.point.rotor_speed_hz)
        .unwrap_or(op.sun_speed_hz);
    let omega_s = 2.0 * std::f64::consts::PI * sun_speed_hz;
    let omega_c = omega_s * carrier_per_sun;
    let modes = modal_summary(&linear_model(&geometry, &scenario.physics, k_sp, k_rp))
        .map_err(|e| SimulateError::Failed(format!("modal analysis: {e}")))?;
    let shaft = (scenario.motor.as_ref()).map(|ms| drive_shaft(ms, &geometry, &scenario.physics));
    let model = build_model(
        &geometry,
        &scenario.physics,
        meshes,
        op.load_torque_n_m,
        op.load_damping_n_m_s,
        omega_c,
        shaft,
    )?;
    let input = match (&motor, op.drive) {
        (Some(m), _) => SunInput::Torque(m.point.motor_torque_n_m),
        (None, SunDrive::Speed) => SunInput::Speed(omega_s),
        (None, SunDrive::Torque) => SunInput::Torque(
            op.sun_torque_n_m
                .unwrap_or(op.load_torque_n_m * carrier_per_sun),
        ),
    };
    let settings = run_settings(scenario, input, omega_s);
    let capacity = (scenario.duration_s * scenario.sample_rate_hz).clamp(0.0, 2e8) as usize;
    let mut table = SimulationTable::new(geometry.n_planets, capacity);
    if motor.is_some() {
        table = table.with_motor_columns();
    }
    let mut drive = match &motor {
        None => None,
        Some(m) => {
            progress.report(0.0, "magnetising the motor");
            Some(
                MotorDrive::magnetised(
                    &m.motor,
                    omega_s,
                    0.0,
                    MAGNETISE_S,
                    1.0 / scenario.sample_rate_hz,
                )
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
    .map_err(from_simulation)?;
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
        motor: motor.map(|m| m.summary),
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
