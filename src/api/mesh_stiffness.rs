//! `GET /v1/mesh-stiffness?pair=sun-planet&crack_level=0.25`: the time-varying mesh stiffness
//! of a planet's mesh over one planet revolution (potential energy method, eqs 6-7), the same
//! document as `motorgear mesh-stiffness --json`.

use axum::extract::{Query, State};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;

use super::problem::Problem;
use super::state::AppState;
use crate::field_error::FieldError;
use crate::gear::crack::{CrackModel, CrackProfile, ToothCrack};
use crate::gear::geometry::GearParams;
use crate::gear::mesh_stiffness::MeshKind;
use crate::gear::mesh_stiffness_report::report;

/// The 422 of a curve that cannot be drawn: `field` names the group of query parameters
/// (`crack` for the `crack_*` ones, `gear` for the stage, `points`), the detail the member.
pub fn mesh_input_refused(e: &FieldError) -> Problem {
    Problem::unprocessable(e.to_string()).field(e.path.head().unwrap_or_default())
}

fn default_points() -> usize {
    2400
}
fn default_depth() -> f64 {
    0.5
}
fn default_angle() -> f64 {
    45.0
}

/// Query parameters (the CLI's flags in snake_case). The stage is the default PG1 design.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshStiffnessQuery {
    /// `sun-planet` (default) or `ring-planet`.
    #[serde(default)]
    pair: Option<String>,
    /// Crack level 0-1 (cracked fraction of the face width).
    #[serde(default)]
    crack_level: f64,
    /// Crack depth at the cracked face relative to the deepest possible, 0-1.
    #[serde(default = "default_depth")]
    crack_depth_ratio: f64,
    /// Crack angle to the tooth centre-line (degrees).
    #[serde(default = "default_angle")]
    crack_angle_deg: f64,
    /// The crack's compliance model: `section` (default) or `fracture`.
    #[serde(default)]
    crack_model: CrackModel,
    /// The crack's depth along the cracked width: `parabolic` (default) or `uniform`.
    #[serde(default)]
    crack_profile: CrackProfile,
    /// Cracked planet tooth (0-based).
    #[serde(default)]
    crack_tooth: usize,
    /// Points over the revolution.
    #[serde(default = "default_points")]
    points: usize,
}

/// The mesh, the crack (planet 1) and the number of points a query asks for.
pub fn parse_request(q: &MeshStiffnessQuery) -> Result<(MeshKind, ToothCrack, usize), Problem> {
    let pair: MeshKind = q.pair.as_deref().unwrap_or("sun-planet").parse().map_err(
        |e: crate::gear::mesh_stiffness::ParseMeshKindError| {
            Problem::unprocessable(e.to_string()).field("pair")
        },
    )?;
    let crack = ToothCrack {
        planet: 0,
        tooth: q.crack_tooth,
        level: q.crack_level,
        depth_ratio: q.crack_depth_ratio,
        angle_deg: q.crack_angle_deg,
        model: q.crack_model,
        profile: q.crack_profile,
    };
    Ok((pair, crack, q.points))
}

/// `GET /v1/mesh-stiffness`.
pub async fn get(
    State(_state): State<AppState>,
    q: Result<Query<MeshStiffnessQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    let (pair, crack, points) = parse_request(&q)?;
    let doc =
        tokio::task::spawn_blocking(move || report(&GearParams::default(), pair, &crack, points))
            .await
            .map_err(Problem::internal)?
            .map_err(|e| mesh_input_refused(&e))?;
    Ok(Json(doc).into_response())
}
