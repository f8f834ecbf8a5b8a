//! A scenario, run end to end: what a user asks for (one serde document), how it becomes the
//! gear model and, for a coupled run, the motor driving it (paper section 2.2 end), the time
//! integration, the diagnostics of the simulated record, and campaigns of many scenarios
//! tabulated as the paper's tables 3-5.
//!
//! This is the layer above the physics: it is the only place that joins [`crate::gear`] and
//! [`crate::motor`], and it reads its records back with [`crate::analysis`].
//!
//! - [`document`]: the [`document::Scenario`] document and its operating point;
//!   [`presets`]: the paper's cases; [`overrides`]: `key=value` changes (the CLI's `--set`);
//! - [`stage_model`]: masses, supports and damping ([`stage_model::GearPhysics`]), and the
//!   lateral-torsional model with the tabulated mesh stiffness of eqs 6-7;
//! - [`motor_scenario`]: the motor section of a coupled scenario (design, supply, bar
//!   faults, shaft); [`start_up`]: the steady operating point a coupled run starts from;
//!   [`motor_drive`]: the motor as the gear integrator's [`crate::gear::simulation::Drive`];
//! - [`run`]: validation and the run itself; [`summary`]: what a run reports besides its
//!   series; [`record_analysis`]: the diagnostics pipeline on the simulated record;
//! - [`campaign`]: many scenarios in parallel, FM4/M6A/Kurtosis with IRatio (eq 14), the
//!   motor current signature (eqs 10-11).
//!
//! Pure computation: no async, no SQL, no HTTP; the CLI and the service's jobs call it.

pub mod campaign;
pub mod document;
pub mod motor_drive;
pub mod motor_scenario;
pub mod overrides;
pub mod presets;
pub mod record_analysis;
pub mod run;
pub mod stage_model;
pub mod start_up;
pub mod summary;
