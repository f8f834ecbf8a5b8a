//! Planetary gear physics (paper section 2.2, eqs 4-7): tooth geometry, time-varying mesh
//! stiffness by the potential energy method with a planet tooth root crack, and the
//! lateral-torsional model in the frame rotating with the carrier.
//!
//! - [`geometry`]: the profile-shifted stage; [`tooth_compliance`], [`crack`],
//!   [`mesh_stiffness`]: the potential energy method with a root crack (eqs 6-7);
//!   [`crack_fracture`]: the crack's flexibility from fracture mechanics instead;
//! - [`lin_parker`], [`modal`]: the linear model at mean mesh stiffness (Lin & Parker 1999)
//!   and its natural modes;
//! - [`lateral_torsional`]: the non-linear equations of motion used in the time domain;
//! - [`simulation`]: static equilibrium, step choice and integration; [`outputs`]: the
//!   recorded series; [`anti_alias`]: the filter between the internal and the output rate;
//!   [`mesh_stiffness_report`]: one mesh's stiffness over a planet revolution;
//! - [`tooth_errors`]: pitch and profile errors of every flank, for an ISO 1328-1 grade.
//!
//! What a user runs, and how it becomes a model, is in the `scenario` module above.
//!
//! Pure and deterministic: no I/O, no async. Imports nothing above itself: only the
//! utilities [`crate::progress`] (cancellation of long integrations) and
//! [`crate::field_error`] (invalid input, named by its member: `x_ring`).

pub mod anti_alias;
pub mod crack;
pub mod crack_fracture;
pub mod geometry;
pub mod lateral_torsional;
pub mod lin_parker;
pub mod mesh_stiffness;
pub mod mesh_stiffness_report;
pub mod modal;
pub mod outputs;
pub mod simulation;
pub mod tooth_compliance;
pub mod tooth_errors;
