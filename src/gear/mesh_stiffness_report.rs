//! The mesh stiffness of one planet's mesh over a planet revolution, as the CLI's
//! `mesh-stiffness` and the API's `GET /v1/mesh-stiffness` return it.

use serde::Serialize;

use super::crack::ToothCrack;
use super::geometry::{GearParams, StageGeometry};
use super::mesh_stiffness::{MeshKind, MeshStiffness, MeshStiffnessOptions, MeshStiffnessSummary};
use crate::field_error::{FieldError, Within};

/// Most points a curve may have.
pub const MAX_POINTS: usize = 100_000;

/// The curve and its summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStiffnessReport {
    /// `sun-planet` or `ring-planet`.
    pub pair: String,
    /// Planet roll relative to the carrier (rad), over one revolution from 0.
    pub angle_rad: Vec<f64>,
    /// Total mesh stiffness (N/m) at each angle (eq 7 over the pairs in contact).
    pub stiffness_n_per_m: Vec<f64>,
    /// Contact ratio, ranges, crack reduction, pitch-point component stiffnesses.
    pub summary: MeshStiffnessSummary,
}

/// Computes the stiffness of planet 1's `pair` mesh with `crack` (level 0 = healthy) at
/// `points` rolls over one planet revolution.
pub fn report(
    params: &GearParams,
    pair: MeshKind,
    crack: &ToothCrack,
    points: usize,
) -> Result<MeshStiffnessReport, FieldError> {
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(FieldError::new(
            "points",
            format!("must be in 2..={MAX_POINTS}, got {points}"),
        ));
    }
    let geometry = StageGeometry::new(params).within("gear")?;
    crack.validate_for(&geometry).within("crack")?;
    let mesh = MeshStiffness::new(
        &geometry,
        pair,
        crack.planet,
        Some(crack),
        &MeshStiffnessOptions::default(),
    )?;
    let curve = mesh.curve(points);
    Ok(MeshStiffnessReport {
        pair: pair.as_str().to_string(),
        angle_rad: curve.angle_rad,
        stiffness_n_per_m: curve.stiffness_n_per_m,
        summary: mesh.summary(),
    })
}
