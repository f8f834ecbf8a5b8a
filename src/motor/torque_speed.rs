//! The steady-state torque-speed curve of the permeance network against the equivalent
//! circuit of the same geometry.
//!
//! Each point runs the network at a prescribed speed from an unmagnetised start, lets the
//! electrical transient decay (0.4 s: the stator-connected transients decay at 50-100 s⁻¹),
//! and averages torque and current over whole supply periods. Differences from the circuit
//! come from what only the network has: slotting, harmonic (differential) leakage and, with
//! broken bars, the rotor asymmetry.

use serde::Serialize;

use super::cage::BarFault;
use super::design::MotorDesign;
use super::equivalent_circuit::EquivalentCircuit;
use super::induction_motor::{InductionMotor, MotorError};
use super::motor_run::{run_motor, Mechanics, MotorRunSettings};
use super::supply::Supply;

/// Settling of each point (s).
pub const POINT_SETTLE_S: f64 = 0.4;

/// One point of the curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueSpeedPoint {
    /// Slip.
    pub slip: f64,
    /// Rotor speed (rpm).
    pub speed_rpm: f64,
    /// Mean torque of the network (N m).
    pub network_torque_n_m: f64,
    /// Torque of the equivalent circuit (N m).
    pub circuit_torque_n_m: f64,
    /// RMS line current of the network (A).
    pub network_line_current_a: f64,
    /// RMS line current of the circuit (A).
    pub circuit_line_current_a: f64,
}

/// The curve at the given slips.
pub fn torque_speed_curve(
    design: &MotorDesign,
    supply: &Supply,
    faults: &[BarFault],
    slips: &[f64],
) -> Result<Vec<TorqueSpeedPoint>, MotorError> {
    let motor = InductionMotor::new(design, supply, faults)?;
    let ec = EquivalentCircuit::new(design);
    let f1 = supply.frequency_hz;
    let sync = design.synchronous_speed_hz(f1);
    let phase_v = supply.phase_voltage(design);
    let line_factor = design.connection.line_per_phase_current();
    // At least 10 kHz and 100 samples per supply period.
    let fs = (100.0 * f1).max(10_000.0);
    slips
        .iter()
        .map(|&slip| {
            if !(slip.is_finite() && slip > -1.0 && slip <= 1.0) {
                return Err(MotorError(format!("slip {slip}: must be in (-1, 1]")));
            }
            let rec = run_motor(
                &motor,
                &MotorRunSettings {
                    mechanics: Mechanics::PrescribedSpeed(sync * (1.0 - slip)),
                    settle_s: POINT_SETTLE_S,
                    hold_speed_s: 0.0,
                    duration_s: 5.0 / f1,
                    sample_rate_hz: fs,
                },
            )?;
            let n = rec.torque_n_m.len() as f64;
            let torque = rec.torque_n_m.iter().sum::<f64>() / n;
            let current = (rec.line_current_a[0].iter().map(|x| x * x).sum::<f64>() / n).sqrt();
            let c = ec.at_slip(slip, phase_v, f1);
            Ok(TorqueSpeedPoint {
                slip,
                speed_rpm: 60.0 * sync * (1.0 - slip),
                network_torque_n_m: torque,
                circuit_torque_n_m: c.torque_n_m,
                network_line_current_a: current,
                circuit_line_current_a: c.stator_current_a * line_factor,
            })
        })
        .collect()
}
