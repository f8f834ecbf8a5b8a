//! Planetary gear physics (paper section 2.2, eqs 4-7): tooth geometry, time-varying mesh
//! stiffness by the potential energy method with a planet tooth root crack, and the
//! lateral-torsional model in the frame rotating with the carrier.
//!
//! Pure and deterministic: no I/O, no async. The service and the CLI wrap it.

pub mod crack;
pub mod geometry;
pub mod mesh_stiffness;
pub mod tooth_compliance;
