//! The steady operating point a coupled run starts from.
//!
//! A cold start (unmagnetised motor at standstill) would spend seconds of simulated time
//! running up and settling the rotor flux. Instead the run starts where it will end up:
//!
//! 1. the load torque on the carrier, divided by the stage ratio 1 + Z_r/Z_s, is the motor
//!    torque the steady state needs; the equivalent circuit from the same geometry gives the
//!    slip at which the motor delivers it, hence the rotor speed;
//! 2. the gear starts in its static equilibrium at that speed (as in the decoupled runs);
//! 3. the motor's electrical states are built up at that constant speed from zero flux for
//!    `magnetise_s` (the stator and rotor transients decay at ~50–100 s⁻¹, so 0.3 s leaves
//!    e⁻¹⁵ of them);
//! 4. then everything runs coupled for the scenario's `settle_s` before recording: the small
//!    mismatch between the circuit's slip and the network's (slotting, harmonic leakage,
//!    broken bars) settles at the electromechanical time constant, tens of ms.

use crate::field_error::FieldError;
use crate::motor::design::MotorDesign;
use crate::motor::equivalent_circuit::EquivalentCircuit;
use crate::motor::supply::Supply;

/// The predicted steady state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OperatingPoint {
    /// Motor torque needed (N m).
    pub motor_torque_n_m: f64,
    /// Slip the equivalent circuit predicts.
    pub slip: f64,
    /// Rotor speed (Hz).
    pub rotor_speed_hz: f64,
}

/// The operating point for a carrier load torque and a stage ratio (carrier turns per sun
/// turn, Z_s/(Z_s + Z_r)). A load beyond the breakdown torque is refused as the scenario's
/// `operating.load_torque_n_m`.
pub fn operating_point(
    design: &MotorDesign,
    supply: &Supply,
    carrier_load_n_m: f64,
    carrier_per_sun: f64,
) -> Result<OperatingPoint, FieldError> {
    let ec = EquivalentCircuit::new(design);
    let torque = carrier_load_n_m * carrier_per_sun;
    let phase_v = supply.phase_voltage(design);
    let slip = ec
        .slip_for_torque(torque, phase_v, supply.frequency_hz)
        .ok_or_else(|| {
            FieldError::new(
                "load_torque_n_m",
                format!(
                    "the motor cannot deliver the {torque:.1} N m this load needs at {:.1} V, {:.1} Hz (beyond its breakdown torque)",
                    phase_v, supply.frequency_hz
                ),
            )
            .within("operating")
        })?;
    Ok(OperatingPoint {
        motor_torque_n_m: torque,
        slip,
        rotor_speed_hz: design.synchronous_speed_hz(supply.frequency_hz) * (1.0 - slip),
    })
}
