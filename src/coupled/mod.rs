//! The electromechanical system: the induction motor driving the planetary stage through a
//! torsional shaft (paper section 2.2 end). The gear model is the same code as in the
//! decoupled runs, with one more rotation (the motor rotor) and its input torque supplied
//! by the motor model step by step.
//!
//! - [`motor_drive`]: the motor as the gear integrator's [`crate::gear::simulation::Drive`],
//!   and its magnetised start.
//! - [`operating_point`]: the start-up state from the equivalent circuit.

pub mod motor_drive;
pub mod operating_point;
