//! Subcommands of the binary.

pub mod analyze;
pub mod frequencies;
