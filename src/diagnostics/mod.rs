//! Signal processing for gear diagnostics: pure functions, no I/O, no async, deterministic.
//!
//! Encoder → shaft angle ([`encoder`], [`spline`]) or an estimated period ([`period`]; from
//! the mesh and the kinematics: [`mesh_period`]; refined on the average's own energy:
//! [`sync_energy`]), or, without an encoder on a varying speed, the angle tracked from the
//! vibration ([`order_tracking`]); target shaft from the stage's kinematics
//! ([`kinematics`]); angular-synchronous average ([`asa`]); regular/residual/difference
//! signals ([`residual`]; for an unknown gearbox around the dominant orders found in the data:
//! [`regular_lines`]); indicators ([`indicators`]); IRatio ([`baseline`]); spectra
//! ([`spectrum`]) and labelled peaks ([`peaks`]) with the characteristic frequencies of paper
//! eqs 8-12 ([`frequencies`]).

pub mod asa;
pub mod baseline;
pub mod encoder;
pub mod fft;
pub mod frequencies;
pub mod golden_section;
pub mod indicators;
pub mod interpolation;
pub mod kinematics;
pub mod mesh_period;
pub mod order_tracking;
pub mod parabola;
pub mod peaks;
pub mod period;
pub mod regular_lines;
pub mod residual;
pub mod spectrum;
pub mod spline;
pub mod sync_energy;
