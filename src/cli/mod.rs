//! Subcommands of the binary.

pub mod analyze;
pub mod frequencies;
pub mod mesh_stiffness;
pub mod simulate;
