//! What a scenario run reports besides its series: derived geometry, the cracked planet's
//! meshes, natural modes, characteristic frequencies (eqs 8-9), the integration step and,
//! for a coupled run, the motor and its start-up point.

use serde::Serialize;

use super::start_up::OperatingPoint;
use crate::gear::geometry::StageGeometry;
use crate::gear::mesh_stiffness::MeshStiffnessSummary;
use crate::gear::modal::ModeGroup;
use crate::gear::simulation::StepChoice;
use crate::motor::equivalent_circuit::EquivalentCircuit;

/// The characteristic frequencies of the simulated stage (paper eqs 8-9), at the sun speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageFrequencies {
    /// Sun speed (Hz).
    pub sun_hz: f64,
    /// Carrier speed (Hz).
    pub carrier_hz: f64,
    /// Planet spin relative to the carrier (Hz).
    pub planet_relative_hz: f64,
    /// Mesh frequency f_m (Hz), eq 8.
    pub mesh_hz: f64,
}

/// What a run produced besides the series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationSummary {
    /// Scenario name.
    pub scenario: String,
    /// Derived geometry (radii, pressure angles, contact ratios, planet angles...).
    pub geometry: StageGeometry,
    /// The sun-planet mesh of the cracked planet (planet 1 when healthy).
    pub sun_planet_mesh: MeshStiffnessSummary,
    /// The ring-planet mesh of the same planet.
    pub ring_planet_mesh: MeshStiffnessSummary,
    /// Natural modes at mean mesh stiffness.
    pub modes: Vec<ModeGroup>,
    /// Characteristic frequencies.
    pub frequencies: StageFrequencies,
    /// Integration step.
    pub step: StepSummary,
    /// Recorded samples.
    pub samples: usize,
    /// Wall time of the integration (s): static equilibrium, step choice, settling and
    /// recording (gear and motor together); a coupled run's magnetising comes before.
    pub integration_wall_s: f64,
    /// The motor of a coupled run.
    pub motor: Option<MotorSummary>,
}

/// What a coupled run's motor was and where it started.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorSummary {
    /// Supply line voltage (V rms).
    pub line_voltage_v: f64,
    /// Supply frequency f₁ (Hz).
    pub supply_frequency_hz: f64,
    /// Start-up operating point from the equivalent circuit.
    pub operating_point: OperatingPoint,
    /// The equivalent circuit of the same geometry.
    pub equivalent_circuit: EquivalentCircuit,
    /// Broken bars (open).
    pub broken_bars: Vec<usize>,
    /// Rotor inertia (kg m²).
    pub rotor_inertia_kg_m2: f64,
    /// Electrical Runge-Kutta substeps per output interval.
    pub electrical_substeps: usize,
    /// Magnetising time before the run (s).
    pub magnetise_s: f64,
    /// Wall time to build the permeance network's inductance table (s).
    pub table_wall_s: f64,
}

/// The step the integrator used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepSummary {
    /// Highest natural frequency of the linearised equations (Hz).
    pub max_natural_frequency_hz: f64,
    /// Steps per output sample.
    pub substeps: u32,
    /// Step (s).
    pub step_s: f64,
    /// ω_max h.
    pub omega_h: f64,
}

impl From<StepChoice> for StepSummary {
    fn from(c: StepChoice) -> StepSummary {
        StepSummary {
            max_natural_frequency_hz: c.max_natural_frequency_hz,
            substeps: c.substeps,
            step_s: c.step_s,
            omega_h: c.omega_h,
        }
    }
}
