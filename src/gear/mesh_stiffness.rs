//! Time-varying mesh stiffness of one planet's sun-planet or ring-planet mesh.
//!
//! - Single pair, paper eq 6: K_j = (1/K_h + 1/K_f + Σ_{i=1,2}(1/K_bi + 1/K_si + 1/K_ai))⁻¹ with
//!   the tooth terms of [`super::tooth_compliance`] (fillet foundation per external gear; none
//!   for the ring), the cracked planet tooth by the slice method of [`super::crack`].
//! - Total, paper eq 7 (Chen, Zhai et al. 2016): K_total = Σ K_j / (1 + Σ K_j E_j / F), E_j the
//!   spacing error (m) of the pair in which planet tooth j is engaged, F the line-of-action
//!   force (N). Without spacing errors this is the plain sum of the pairs in contact.
//!
//! # Contact kinematics (the convention the dynamics relies on)
//!
//! Work in the carrier frame, planet-local: angles measured from the direction pointing from
//! the planet centre to the sun centre.
//!
//! - **Roll** ρ (`roll_rad`): the planet's rotation relative to the carrier, positive in its
//!   running direction, i.e. the direction it turns when the sun turns forward relative to the
//!   carrier (opposite to the sun). Rigid kinematics: ρ_n = (Z_s/Z_p) θ_sc + ρ_n0 with θ_sc the
//!   sun's forward rotation relative to the carrier and ρ_n0 from [`planet_initial_roll_rad`].
//! - **Teeth**: at ρ = 0 the centre-line of planet tooth 0 points at the sun centre; tooth k is
//!   k tooth pitches behind tooth 0 in the running sense (its centre-line sits at −2πk/Z_p from
//!   tooth 0's, measured in the running sense), so it reaches the sun mesh k pitches later.
//!   Tooth k's centre-line is at φ_k = ρ − 2πk/Z_p from the sun direction, in the running sense.
//! - **Sun mesh**: the sun drives; it loads the planet's trailing flank; contact runs from the
//!   planet's tip to its root. The line of action touches the planet base circle at α_w behind
//!   the sun direction (against the running sense); tooth k's trailing flank meets it at planet
//!   roll length t_k = r_bp (α_w + α₂ + 2πk/Z_p − ρ) (mod 2π r_bp), α₂ the planet's half tooth
//!   angle on the base circle (profile shift included).
//! - **Ring mesh** (ring fixed: in the carrier frame the train sun → planet → ring has a fixed
//!   carrier and the planet drives the ring): it loads the planet's leading flank, on the side
//!   opposite the sun; contact runs from the planet's root to its tip. The line of action
//!   touches the planet base circle at π + α_w′ from the sun direction (against the running
//!   sense); tooth k's leading flank meets it at t′_k = r_bp (π + α_w′ + α₂ − 2πk/Z_p + ρ).
//! - **Position** of a contact (`position_m`): distance along the path of contact from its
//!   start (sun mesh: the planet's tip; ring mesh: the ring's tip). It advances by r_bp per
//!   radian of roll, and consecutive teeth are one base pitch apart, so the mesh period is one
//!   tooth pitch of roll, 2π/Z_p.
//!
//! The sun-ring phase of a planet therefore follows from the tooth geometry (α₂, α_w, α_w′,
//! the two paths of contact) and is not assumed. Both flanks being involutes, the
//! contact points computed this way lie exactly on the flanks (checked in the tests).

use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::crack::{sliced_beam_compliance_m_per_n, CrackShape, SlicedCrack, ToothCrack};
use super::geometry::{MeshGeometry, StageGeometry};
use super::lateral_torsional::ideal_teeth_force;
use super::tooth_compliance::{
    hertz_compliance_m_per_n, Compliance, ComponentStiffness, ExternalTooth, InternalTooth,
    Material,
};
use super::tooth_errors::{FlankErrors, ToothErrorSpec};
use crate::field_error::{positive, FieldError, Within};

/// Which mesh of a planet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshKind {
    /// External sun-planet mesh ("sun-planet").
    SunPlanet,
    /// Internal ring-planet mesh ("ring-planet").
    RingPlanet,
}

impl MeshKind {
    /// Both meshes.
    #[cfg(test)]
    pub const ALL: [MeshKind; 2] = [MeshKind::SunPlanet, MeshKind::RingPlanet];

    /// The CLI / JSON name.
    pub fn as_str(&self) -> &'static str {
        match self {
            MeshKind::SunPlanet => "sun-planet",
            MeshKind::RingPlanet => "ring-planet",
        }
    }
}

impl fmt::Display for MeshKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An unknown mesh name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown mesh {0:?}: expected \"sun-planet\" or \"ring-planet\"")]
pub struct ParseMeshKindError(pub String);

impl FromStr for MeshKind {
    type Err = ParseMeshKindError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "sun-planet" => Ok(MeshKind::SunPlanet),
            "ring-planet" => Ok(MeshKind::RingPlanet),
            _ => Err(ParseMeshKindError(s.to_string())),
        }
    }
}

/// Options of [`MeshStiffness::new`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshStiffnessOptions {
    /// Points of the single-pair stiffness tables over the path of contact (linear
    /// interpolation between them). At least 16.
    pub table_points: usize,
    /// Slices of the face width for the cracked tooth (slice method). At least 1.
    pub crack_slices: usize,
    /// Spacing error E_j (m, ≥ 0: the gap the pair must close before it carries load) of the
    /// pair in which planet tooth j is engaged, one per planet tooth, or empty for none (eq 7).
    pub spacing_errors_m: Vec<f64>,
    /// Line-of-action force F (N) used by [`MeshStiffness::stiffness`] in eq 7 (only matters with
    /// spacing errors; [`MeshStiffness::stiffness_at_load`] takes the actual force).
    pub nominal_force_n: f64,
    /// Manufacturing errors of every tooth flank of the sun, planets and ring, drawn for an
    /// ISO 1328-1 grade (see [`super::tooth_errors`]): each pair in contact then carries
    /// k_j (δ − e_j) while δ > e_j. `null` = ideal teeth. Not together with
    /// `spacing_errors_m` (two models of the same thing).
    pub tooth_errors: Option<ToothErrorSpec>,
}

impl Default for MeshStiffnessOptions {
    fn default() -> Self {
        MeshStiffnessOptions {
            table_points: 256,
            crack_slices: 40,
            spacing_errors_m: Vec::new(),
            nominal_force_n: 1100.0,
            tooth_errors: None,
        }
    }
}

impl MeshStiffnessOptions {
    /// Checks the ranges for planets of `planet_teeth` teeth, naming the member
    /// (`table_points`).
    pub fn validate(&self, planet_teeth: usize) -> Result<(), FieldError> {
        let teeth = planet_teeth;
        if !(16..=1_000_000).contains(&self.table_points) {
            return Err(FieldError::new(
                "table_points",
                format!("must lie in 16..=1000000, got {}", self.table_points),
            ));
        }
        if !(1..=10_000).contains(&self.crack_slices) {
            return Err(FieldError::new(
                "crack_slices",
                format!("must lie in 1..=10000, got {}", self.crack_slices),
            ));
        }
        let errors = &self.spacing_errors_m;
        if !errors.is_empty() && errors.len() != teeth {
            return Err(FieldError::new(
                "spacing_errors_m",
                format!(
                    "needs one value per planet tooth ({teeth}) or none, got {}",
                    errors.len()
                ),
            ));
        }
        if let Some(e) = errors.iter().find(|e| !(e.is_finite() && **e >= 0.0)) {
            return Err(FieldError::new(
                "spacing_errors_m",
                format!("spacing errors must be finite and >= 0, got {e}"),
            ));
        }
        positive("nominal_force_n", self.nominal_force_n)?;
        if let Some(t) = &self.tooth_errors {
            t.validate().within("tooth_errors")?;
            if !errors.is_empty() {
                return Err(FieldError::new(
                    "tooth_errors",
                    "give either tooth_errors or spacing_errors_m (eq 7), not both",
                ));
            }
        }
        Ok(())
    }
}

/// One tooth pair in contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contact {
    /// Planet tooth index (0-based).
    pub tooth: usize,
    /// Position along the path of contact from its start (m).
    pub position_m: f64,
    /// Single-pair stiffness K_j (N/m).
    pub stiffness_n_per_m: f64,
}

/// Mesh stiffness over one planet revolution relative to the carrier.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStiffnessCurve {
    /// Planet roll (rad), 0 ≤ ρ < 2π.
    pub angle_rad: Vec<f64>,
    /// Total mesh stiffness (N/m).
    pub stiffness_n_per_m: Vec<f64>,
}

/// Minimum, maximum and mean (N/m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessStats {
    /// Minimum.
    pub min_n_per_m: f64,
    /// Maximum.
    pub max_n_per_m: f64,
    /// Mean.
    pub mean_n_per_m: f64,
}

/// The stiffness loss caused by the crack while the cracked tooth is engaged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackReduction {
    /// The crack.
    pub crack: ToothCrack,
    /// Roll at which the cracked tooth enters this mesh (rad, in [0, 2π)).
    pub engagement_start_roll_rad: f64,
    /// Roll at which it leaves (rad; may exceed 2π).
    pub engagement_end_roll_rad: f64,
    /// Largest relative reduction of the total mesh stiffness, max(1 − K_cracked/K_healthy).
    pub max_reduction: f64,
    /// Relative reduction of the mean total stiffness over the engagement.
    pub mean_reduction: f64,
    /// Mean relative reduction over the part of the engagement where the fewest pairs are in
    /// contact (the single-tooth zone when 1 < ε < 2).
    pub single_tooth_zone_mean_reduction: f64,
    /// Largest relative reduction in that zone.
    pub single_tooth_zone_max_reduction: f64,
    /// Largest relative reduction of the cracked pair's own stiffness along the path.
    pub single_pair_max_reduction: f64,
}

/// Single-pair stiffness and its terms at the pitch point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PitchPointStiffness {
    /// Position of the pitch point along the path of contact (m).
    pub position_m: f64,
    /// Hertz k_h (N/m), once per pair.
    pub hertz_n_per_m: f64,
    /// Planet tooth terms.
    pub planet: ComponentStiffness,
    /// Sun or ring tooth terms (ring: no fillet term).
    pub mate: ComponentStiffness,
    /// The healthy single-pair stiffness K_j (N/m).
    pub single_pair_n_per_m: f64,
}

/// What a user wants beside the curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStiffnessSummary {
    /// Mesh.
    pub kind: MeshKind,
    /// Planet index.
    pub planet: usize,
    /// Transverse contact ratio.
    pub contact_ratio: f64,
    /// Mesh period in planet roll, 2π/Z_p (rad).
    pub mesh_period_roll_rad: f64,
    /// Path of contact length (m).
    pub path_length_m: f64,
    /// Healthy single-pair stiffness over the path.
    pub single_pair: StiffnessStats,
    /// Healthy total mesh stiffness over one mesh period.
    pub healthy: StiffnessStats,
    /// Total mesh stiffness over one planet revolution, crack included.
    pub revolution: StiffnessStats,
    /// Whether Sainsot's fit range holds for the planet and (sun mesh) the sun.
    pub sainsot_in_range: bool,
    /// Pitch-point terms.
    pub pitch_point: PitchPointStiffness,
    /// The crack's effect, when this planet carries an effective crack.
    pub crack: Option<CrackReduction>,
}

/// The mating tooth of the planet in a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mate {
    External(ExternalTooth),
    Internal(InternalTooth),
}

/// One tooth pair along the path of contact. Positions are measured along the path from its
/// start; the planet's roll length there is `start_planet_roll_m + direction · position`.
#[derive(Debug, Clone, PartialEq)]
struct PairModel {
    planet: ExternalTooth,
    mate: Mate,
    material: Material,
    width_m: f64,
    /// Distance between the two base tangency points (m).
    line_of_action_m: f64,
    start_planet_roll_m: f64,
    /// −1: planet roll decreases along the path (sun mesh), +1: increases (ring mesh).
    direction: f64,
    path_length_m: f64,
}

impl PairModel {
    fn from_stage(geometry: &StageGeometry, kind: MeshKind) -> Option<PairModel> {
        let planet = ExternalTooth::from_gear(&geometry.planet)?;
        let (mate, mesh, direction) = match kind {
            MeshKind::SunPlanet => (
                Mate::External(ExternalTooth::from_gear(&geometry.sun)?),
                &geometry.sun_planet,
                -1.0,
            ),
            MeshKind::RingPlanet => (
                Mate::Internal(InternalTooth::from_gear(&geometry.ring)),
                &geometry.ring_planet,
                1.0,
            ),
        };
        Some(PairModel {
            planet,
            mate,
            material: Material {
                youngs_modulus_pa: geometry.youngs_modulus_pa,
                poisson_ratio: geometry.poisson_ratio,
            },
            width_m: geometry.face_width_m,
            line_of_action_m: mesh.line_of_action_m,
            start_planet_roll_m: mesh.start_planet_roll_m,
            direction,
            path_length_m: mesh.path_length_m,
        })
    }

    /// Pressure angles at the contact on the planet and on the mate.
    fn pressure_angles(&self, position_m: f64) -> (f64, f64) {
        let t = self.start_planet_roll_m + self.direction * position_m;
        let (mate_roll, mate_base) = match &self.mate {
            Mate::External(m) => (self.line_of_action_m - t, m.base_radius_m),
            Mate::Internal(m) => (self.line_of_action_m + t, m.base_radius_m),
        };
        (
            (t / self.planet.base_radius_m).atan(),
            (mate_roll / mate_base).atan(),
        )
    }

    /// Hertz compliance and the healthy planet and mate tooth compliances.
    fn parts(&self, position_m: f64) -> Option<(f64, Compliance, Compliance)> {
        let (pa_p, pa_m) = self.pressure_angles(position_m);
        let (mat, w) = (&self.material, self.width_m);
        let planet = self.planet.compliance(mat, w, pa_p)?;
        let mate = match &self.mate {
            Mate::External(m) => m.compliance(mat, w, pa_m)?,
            Mate::Internal(m) => m.compliance(mat, w, pa_m)?,
        };
        Some((hertz_compliance_m_per_n(mat, w), planet, mate))
    }

    /// Healthy single-pair stiffness, eq 6.
    fn healthy_stiffness(&self, position_m: f64) -> Option<f64> {
        let (h, p, m) = self.parts(position_m)?;
        Some(1.0 / (h + p.total_m_per_n() + m.total_m_per_n()))
    }

    /// Single-pair stiffness with the planet tooth cracked (slice method for the beam terms,
    /// Hertz and fillets for the full width in series).
    fn cracked_stiffness(&self, position_m: f64, crack: &SlicedCrack) -> Option<f64> {
        let (h, p, m) = self.parts(position_m)?;
        let (pa_p, _) = self.pressure_angles(position_m);
        let beam = sliced_beam_compliance_m_per_n(
            &self.planet,
            &self.material,
            self.width_m,
            pa_p,
            m.beam_m_per_n(),
            crack,
        )?;
        Some(1.0 / (h + beam + p.fillet_m_per_n + m.fillet_m_per_n))
    }

    fn sainsot_in_range(&self) -> bool {
        self.planet.sainsot_in_range()
            && match &self.mate {
                Mate::External(m) => m.sainsot_in_range(),
                Mate::Internal(_) => true,
            }
    }
}

/// Time-varying stiffness of one planet's sun or ring mesh, tabulated once.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStiffness {
    kind: MeshKind,
    planet: usize,
    teeth: usize,
    teeth_f: f64,
    base_radius_m: f64,
    base_pitch_m: f64,
    inv_base_pitch: f64,
    path_length_m: f64,
    /// ξ = r_bp ρ + offset is the position of tooth 0 (mod Z_p p_b).
    offset_m: f64,
    inv_step: f64,
    healthy: Vec<f64>,
    cracked: Vec<f64>,
    cracked_tooth: Option<usize>,
    crack: Option<ToothCrack>,
    spacing_errors_m: Vec<f64>,
    nominal_force_n: f64,
    contact_ratio: f64,
    pitch_position_m: f64,
    pair: PairModel,
    pair_errors: Option<PairErrors>,
}

/// The flank errors a mesh's pairs see: the planet's flank in this mesh and the sun's or
/// ring's. The sun or ring tooth of the pair that entered at (unwrapped) mesh cycle c is
/// (offset + direction·c) mod Z.
#[derive(Debug, Clone, PartialEq)]
struct PairErrors {
    planet: FlankErrors,
    other: FlankErrors,
    other_teeth: i64,
    other_offset: i64,
    other_direction: i64,
}

impl PairErrors {
    /// Builds them for planet `planet`'s mesh of `kind`, whose first pair in contact at the
    /// planet's initial roll entered at mesh cycle `initial_cycle`.
    fn new(
        spec: &ToothErrorSpec,
        geometry: &StageGeometry,
        kind: MeshKind,
        planet: usize,
        initial_cycle: i64,
    ) -> PairErrors {
        let m = geometry.module_m;
        let p = &geometry.planet;
        let (other, gear_id, planet_flank, direction) = match kind {
            MeshKind::SunPlanet => (&geometry.sun, 0, 0, -1),
            MeshKind::RingPlanet => (&geometry.ring, 1, 1, 1),
        };
        let planet_errors = spec.flank_errors(
            2 + planet as u64,
            planet_flank,
            p.teeth,
            m,
            2.0 * p.reference_radius_m,
        );
        let other_errors =
            spec.flank_errors(gear_id, 0, other.teeth, m, 2.0 * other.reference_radius_m);
        // The sun or ring tooth facing planet n at the start: the one at the planet's angle
        // (sun and carrier at angle 0). As the sun turns forward relative to the carrier its
        // teeth pass a planet in descending order; the ring's in ascending order.
        let psi = geometry
            .planet_angles_rad
            .get(planet)
            .copied()
            .unwrap_or(0.0);
        let z = other.teeth as i64;
        let facing = (psi / TAU * z as f64).round() as i64;
        PairErrors {
            planet: planet_errors,
            other: other_errors,
            other_teeth: z,
            other_offset: facing - direction * initial_cycle,
            other_direction: direction,
        }
    }

    #[inline]
    fn other_tooth(&self, cycle: i64) -> usize {
        (self.other_offset + self.other_direction * cycle).rem_euclid(self.other_teeth) as usize
    }

    #[inline]
    fn error(&self, planet_tooth: usize, cycle: i64, fraction: f64) -> f64 {
        self.planet.at(planet_tooth, fraction) + self.other.at(self.other_tooth(cycle), fraction)
    }

    /// The pair's error and its slope along the path (m per unit fraction of the path).
    fn error_and_slope(&self, planet_tooth: usize, cycle: i64, fraction: f64) -> (f64, f64) {
        let j = self.other_tooth(cycle);
        (
            self.planet.at(planet_tooth, fraction) + self.other.at(j, fraction),
            self.planet.profile_slope_m[planet_tooth] + self.other.profile_slope_m[j],
        )
    }
}

/// Smallest t in (0, horizon] with c + b t + a t² = 0, if any (roots in the
/// cancellation-free forms).
fn first_root(c: f64, b: f64, a: f64, horizon: f64) -> Option<f64> {
    if c == 0.0 {
        return None;
    }
    // Cannot reach zero within the horizon: |c| beyond what the rate and curvature can cover.
    if c.abs() > b.abs() * horizon + a.abs() * horizon * horizon {
        return None;
    }
    // A curvature too small to matter within the horizon: the linear root.
    let roots = if (a * horizon * horizon).abs() < 1e-12 * c.abs() {
        if b == 0.0 {
            return None;
        }
        [-c / b, f64::NAN]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        [q / a, if q != 0.0 { c / q } else { f64::NAN }]
    };
    roots
        .into_iter()
        .filter(|t| t.is_finite() && *t > 0.0 && *t <= horizon)
        .fold(None, |best: Option<f64>, t| {
            Some(best.map_or(t, |b| b.min(t)))
        })
}

/// Linear interpolation in an evenly spaced table starting at 0 (`table.len()` ≥ 2).
#[inline]
fn lerp(table: &[f64], inv_step: f64, position_m: f64) -> f64 {
    let f = position_m * inv_step;
    let i = (f as usize).min(table.len() - 2);
    let t = f - i as f64;
    table[i] + t * (table[i + 1] - table[i])
}

fn mesh_of(geometry: &StageGeometry, kind: MeshKind) -> &MeshGeometry {
    match kind {
        MeshKind::SunPlanet => &geometry.sun_planet,
        MeshKind::RingPlanet => &geometry.ring_planet,
    }
}

impl MeshStiffness {
    /// Tabulates the mesh of `kind` of planet `planet`. `crack` may name any planet: it is
    /// applied only when `crack.planet == planet` (and only if it is effective: level > 0 and
    /// depth > 0; otherwise the result is exactly the healthy mesh).
    pub fn new(
        geometry: &StageGeometry,
        kind: MeshKind,
        planet: usize,
        crack: Option<&ToothCrack>,
        options: &MeshStiffnessOptions,
    ) -> Result<MeshStiffness, FieldError> {
        if planet >= geometry.n_planets {
            return Err(FieldError::new(
                "planet",
                format!(
                    "planet {planet} does not exist (the stage has {})",
                    geometry.n_planets
                ),
            ));
        }
        if let Some(c) = crack {
            c.validate_for(geometry).within("crack")?;
        }
        let mesh = mesh_of(geometry, kind);
        let pair = PairModel::from_stage(geometry, kind).ok_or_else(|| {
            FieldError::new("geometry", "the sun and planet must be external gears")
        })?;
        let r_bp = geometry.planet.base_radius_m;
        let alpha2 = geometry.planet.half_tooth_angle_base_rad;
        let alpha_w = mesh.operating_pressure_angle_rad;
        let offset_m = match kind {
            MeshKind::SunPlanet => mesh.start_planet_roll_m - r_bp * (alpha_w + alpha2),
            MeshKind::RingPlanet => r_bp * (PI + alpha_w + alpha2) - mesh.start_planet_roll_m,
        };
        let pitch_position_m =
            (mesh.pitch_point_planet_roll_m - mesh.start_planet_roll_m) * pair.direction;
        // A fracture-model crack opens under the sun mesh's load only (crack_fracture.rs).
        let crack = crack
            .filter(|c| c.planet == planet && c.is_effective())
            .filter(|c| kind == MeshKind::SunPlanet || c.model.acts_in_ring_mesh())
            .map(|c| (c, c.shape(&pair.planet)));
        let mut mesh = Self::from_pair(
            pair,
            kind,
            planet,
            geometry.planet.teeth,
            geometry.base_pitch_m,
            offset_m,
            pitch_position_m,
            crack,
            options,
        )?;
        if let Some(spec) = &options.tooth_errors {
            let roll = planet_initial_roll_rad(geometry, planet)?;
            let cycle = mesh.contact_cycles(roll).1 as i64;
            mesh.pair_errors = Some(PairErrors::new(spec, geometry, kind, planet, cycle));
        }
        Ok(mesh)
    }

    #[allow(clippy::too_many_arguments)]
    fn from_pair(
        pair: PairModel,
        kind: MeshKind,
        planet: usize,
        teeth: usize,
        base_pitch_m: f64,
        offset_m: f64,
        pitch_position_m: f64,
        crack: Option<(&ToothCrack, CrackShape)>,
        options: &MeshStiffnessOptions,
    ) -> Result<MeshStiffness, FieldError> {
        options.validate(teeth)?;
        let n = options.table_points;
        let len = pair.path_length_m;
        let step = len / (n - 1) as f64;
        let table = |f: &dyn Fn(f64) -> Option<f64>| -> Result<Vec<f64>, FieldError> {
            (0..n)
                .map(|i| {
                    f(step * i as f64).ok_or_else(|| {
                        FieldError::new(
                            "geometry",
                            "a contact point of the path lies off a tooth's involute",
                        )
                    })
                })
                .collect()
        };
        let healthy = table(&|s| pair.healthy_stiffness(s))?;
        let (cracked, cracked_tooth) = match &crack {
            Some((c, shape)) => {
                let sliced = SlicedCrack::new(&pair.planet, shape, options.crack_slices);
                (
                    table(&|s| pair.cracked_stiffness(s, &sliced))?,
                    Some(c.tooth),
                )
            }
            None => (Vec::new(), None),
        };
        Ok(MeshStiffness {
            kind,
            planet,
            teeth,
            teeth_f: teeth as f64,
            base_radius_m: pair.planet.base_radius_m,
            base_pitch_m,
            inv_base_pitch: 1.0 / base_pitch_m,
            path_length_m: len,
            offset_m,
            inv_step: 1.0 / step,
            healthy,
            cracked,
            cracked_tooth,
            crack: crack.map(|(c, _)| c.clone()),
            spacing_errors_m: options.spacing_errors_m.clone(),
            nominal_force_n: options.nominal_force_n,
            contact_ratio: len / base_pitch_m,
            pitch_position_m,
            pair,
            pair_errors: None,
        })
    }

    /// Transverse contact ratio.
    #[cfg(test)]
    pub fn contact_ratio(&self) -> f64 {
        self.contact_ratio
    }

    /// Length of the path of contact (m).
    pub fn path_length_m(&self) -> f64 {
        self.path_length_m
    }

    /// Mesh period in planet roll, 2π/Z_p (rad).
    pub fn mesh_period_roll_rad(&self) -> f64 {
        TAU / self.teeth_f
    }

    /// Position of tooth 0's flank along the path (mod Z_p p_b) at `roll_rad`, split into the
    /// position of the first tooth in [0, p_b) and that tooth's index.
    #[inline]
    fn first_contact(&self, roll_rad: f64) -> (f64, usize) {
        let (xi, cycles) = self.contact_cycles(roll_rad);
        let position = (xi - cycles * self.base_pitch_m).clamp(0.0, self.base_pitch_m);
        let tooth = cycles.rem_euclid(self.teeth_f) as usize;
        (position, tooth.min(self.teeth - 1))
    }

    #[inline]
    fn pair_stiffness(&self, tooth: usize, position_m: f64, with_crack: bool) -> f64 {
        if with_crack && Some(tooth) == self.cracked_tooth {
            lerp(&self.cracked, self.inv_step, position_m)
        } else {
            lerp(&self.healthy, self.inv_step, position_m)
        }
    }

    #[inline]
    fn total(&self, roll_rad: f64, force_n: f64, with_crack: bool) -> f64 {
        let (mut position, mut tooth) = self.first_contact(roll_rad);
        let mut sum_k = 0.0;
        let mut sum_ke = 0.0;
        let errors = !self.spacing_errors_m.is_empty() && force_n > 0.0;
        while position <= self.path_length_m {
            let k = self.pair_stiffness(tooth, position, with_crack);
            sum_k += k;
            if errors {
                sum_ke += k * self.spacing_errors_m.get(tooth).copied().unwrap_or(0.0);
            }
            position += self.base_pitch_m;
            tooth = if tooth == 0 {
                self.teeth - 1
            } else {
                tooth - 1
            };
        }
        if errors {
            sum_k / (1.0 + sum_ke / force_n)
        } else {
            sum_k
        }
    }

    /// Total mesh stiffness K_total (N/m) at planet roll `roll_rad` (eq 7 with the nominal
    /// force when spacing errors are set). No allocation, no trigonometry, O(ε) work.
    #[inline]
    pub fn stiffness(&self, roll_rad: f64) -> f64 {
        self.total(roll_rad, self.nominal_force_n, true)
    }

    /// Total mesh stiffness (N/m) with the actual line-of-action force `force_n` in eq 7.
    /// A non-positive force (teeth separated) gives the plain sum.
    #[inline]
    #[cfg(test)]
    pub fn stiffness_at_load(&self, roll_rad: f64, force_n: f64) -> f64 {
        self.total(roll_rad, force_n, true)
    }

    /// Whether the teeth have manufacturing errors ([`MeshStiffnessOptions::tooth_errors`]).
    pub fn has_tooth_errors(&self) -> bool {
        self.pair_errors.is_some()
    }

    /// ξ = r_bp ρ + offset at `roll_rad`, and the unwrapped mesh cycle ⌊ξ / p_b⌋ at which the
    /// first pair in contact entered (pair i of [`Self::contacts`] entered at that minus i).
    #[inline]
    fn contact_cycles(&self, roll_rad: f64) -> (f64, f64) {
        let xi = self.base_radius_m * roll_rad + self.offset_m;
        (xi, (xi * self.inv_base_pitch).floor())
    }

    /// The pairs in contact at `roll_rad`, each with the unwrapped cycle at which it entered.
    fn contacts_with_cycles(&self, roll_rad: f64) -> impl Iterator<Item = (Contact, i64)> + '_ {
        let first = self.contact_cycles(roll_rad).1 as i64;
        self.contacts(roll_rad)
            .enumerate()
            .map(move |(i, c)| (c, first - i as i64))
    }

    /// Elastic force (N) at mesh deflection `deflection_m`, the stiffness of the pairs
    /// carrying it (N/m) and whether any pair touches: Σ k_j (δ − e_j) over the pairs in
    /// contact with δ > e_j (all of them if `bilateral`), e_j the pair's flank errors at its
    /// point of the path. Without tooth errors: K_total δ, as
    /// [`crate::gear::lateral_torsional::MeshStiffnessModel`]'s default.
    pub fn elastic_force(
        &self,
        roll_rad: f64,
        deflection_m: f64,
        bilateral: bool,
    ) -> (f64, f64, bool) {
        let Some(errors) = &self.pair_errors else {
            return ideal_teeth_force(self.stiffness(roll_rad), deflection_m, bilateral);
        };
        let inv_len = 1.0 / self.path_length_m;
        let (mut force, mut stiffness, mut touching) = (0.0, 0.0, false);
        for (c, cycle) in self.contacts_with_cycles(roll_rad) {
            let gap = deflection_m - errors.error(c.tooth, cycle, c.position_m * inv_len);
            if bilateral || gap > 0.0 {
                force += c.stiffness_n_per_m * gap;
                stiffness += c.stiffness_n_per_m;
                touching = true;
            }
        }
        (force, stiffness, touching)
    }

    /// Time (s) within `horizon_s` until a pair in contact starts or stops carrying load: the
    /// smallest positive root of its gap g(t) = δ(t) − e_j(t) to second order, from the
    /// planet's `roll` = [ρ, ρ̇, ρ̈] and the mesh `deflection` = [δ, δ̇, δ̈] (e_j moves along its
    /// profile slope as the contact point travels r_b ρ̇ along the path). `None` without
    /// tooth errors, or when no gap closes or opens within the horizon.
    pub fn time_to_contact_change(
        &self,
        roll: [f64; 3],
        deflection: [f64; 3],
        horizon_s: f64,
    ) -> Option<f64> {
        let errors = self.pair_errors.as_ref()?;
        let inv_len = 1.0 / self.path_length_m;
        // d(fraction)/d(roll).
        let travel = self.base_radius_m * inv_len;
        let mut best: Option<f64> = None;
        for (c, cycle) in self.contacts_with_cycles(roll[0]) {
            let (e, slope) = errors.error_and_slope(c.tooth, cycle, c.position_m * inv_len);
            let g = deflection[0] - e;
            let g1 = deflection[1] - slope * travel * roll[1];
            let g2 = deflection[2] - slope * travel * roll[2];
            if let Some(t) = first_root(g, g1, 0.5 * g2, horizon_s) {
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
        best
    }

    /// The same mesh with the crack ignored (N/m).
    pub fn healthy_stiffness(&self, roll_rad: f64) -> f64 {
        self.total(roll_rad, self.nominal_force_n, false)
    }

    /// The pairs in contact at `roll_rad` (no allocation).
    pub fn contacts(&self, roll_rad: f64) -> impl Iterator<Item = Contact> + '_ {
        let (position, tooth) = self.first_contact(roll_rad);
        Contacts {
            mesh: self,
            position,
            tooth,
        }
    }

    /// Mean healthy mesh stiffness over one mesh period (N/m), no spacing error: the integral
    /// of the (linearly interpolated) single-pair stiffness over the path divided by p_b.
    pub fn mean_stiffness(&self) -> f64 {
        let step = 1.0 / self.inv_step;
        let n = self.healthy.len();
        let inner: f64 = self.healthy[1..n - 1].iter().sum();
        let integral = step * (inner + 0.5 * (self.healthy[0] + self.healthy[n - 1]));
        integral / self.base_pitch_m
    }

    /// The total stiffness over one planet revolution relative to the carrier, at `points`
    /// evenly spaced rolls from 0.
    pub fn curve(&self, points: usize) -> MeshStiffnessCurve {
        let angle_rad: Vec<f64> = (0..points)
            .map(|i| TAU * i as f64 / points as f64)
            .collect();
        let stiffness_n_per_m = angle_rad.iter().map(|&a| self.stiffness(a)).collect();
        MeshStiffnessCurve {
            angle_rad,
            stiffness_n_per_m,
        }
    }

    /// Roll (rad, in [0, 2π)) at which planet tooth `tooth` enters the path of contact.
    pub fn engagement_roll_rad(&self, tooth: usize) -> f64 {
        ((tooth as f64 * self.base_pitch_m - self.offset_m) / self.base_radius_m).rem_euclid(TAU)
    }

    /// Contact ratio, stiffness ranges, crack reduction and pitch-point terms.
    pub fn summary(&self) -> MeshStiffnessSummary {
        let stats = |values: &mut dyn Iterator<Item = f64>| {
            let (mut min, mut max, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
            for v in values {
                min = min.min(v);
                max = max.max(v);
                sum += v;
                n += 1;
            }
            StiffnessStats {
                min_n_per_m: min,
                max_n_per_m: max,
                mean_n_per_m: sum / n.max(1) as f64,
            }
        };
        let single_pair = stats(&mut self.healthy.iter().copied());
        let period = self.mesh_period_roll_rad();
        let samples = 4096;
        let mut healthy = stats(
            &mut (0..samples).map(|i| self.healthy_stiffness(period * i as f64 / samples as f64)),
        );
        healthy.mean_n_per_m = self.mean_stiffness();
        let revolution_samples = 256 * self.teeth;
        let revolution = stats(
            &mut (0..revolution_samples)
                .map(|i| self.stiffness(TAU * i as f64 / revolution_samples as f64)),
        );
        let (hertz, planet, mate) = self.pair.parts(self.pitch_position_m).unwrap_or((
            f64::NAN,
            Compliance::default(),
            Compliance::default(),
        ));
        let pitch_point = PitchPointStiffness {
            position_m: self.pitch_position_m,
            hertz_n_per_m: 1.0 / hertz,
            planet: planet.stiffness(),
            mate: mate.stiffness(),
            single_pair_n_per_m: 1.0 / (hertz + planet.total_m_per_n() + mate.total_m_per_n()),
        };
        MeshStiffnessSummary {
            kind: self.kind,
            planet: self.planet,
            contact_ratio: self.contact_ratio,
            mesh_period_roll_rad: period,
            path_length_m: self.path_length_m,
            single_pair,
            healthy,
            revolution,
            sainsot_in_range: self.pair.sainsot_in_range(),
            pitch_point,
            crack: self.crack_reduction(),
        }
    }

    fn crack_reduction(&self) -> Option<CrackReduction> {
        let tooth = self.cracked_tooth?;
        let crack = self.crack.clone()?;
        let start = self.engagement_roll_rad(tooth);
        let span = self.path_length_m / self.base_radius_m;
        let samples = 2000;
        let mut rows = Vec::with_capacity(samples + 1);
        for i in 0..=samples {
            // Stay strictly inside the engagement.
            let roll = start + span * (i as f64 + 0.5) / (samples + 1) as f64;
            let kc = self.stiffness(roll);
            let kh = self.healthy_stiffness(roll);
            rows.push((kc, kh, self.contacts(roll).count()));
        }
        let fewest = rows.iter().map(|r| r.2).min().unwrap_or(0);
        let (sum_c, sum_h) = rows.iter().fold((0.0, 0.0), |a, r| (a.0 + r.0, a.1 + r.1));
        let reduction = |r: &(f64, f64, usize)| 1.0 - r.0 / r.1;
        let max_reduction = rows.iter().map(reduction).fold(0.0, f64::max);
        let zone: Vec<f64> = rows
            .iter()
            .filter(|r| r.2 == fewest)
            .map(reduction)
            .collect();
        let single_pair_max_reduction = self
            .healthy
            .iter()
            .zip(&self.cracked)
            .map(|(h, c)| 1.0 - c / h)
            .fold(0.0, f64::max);
        Some(CrackReduction {
            crack,
            engagement_start_roll_rad: start,
            engagement_end_roll_rad: start + span,
            max_reduction,
            mean_reduction: 1.0 - sum_c / sum_h,
            single_tooth_zone_mean_reduction: zone.iter().sum::<f64>() / zone.len().max(1) as f64,
            single_tooth_zone_max_reduction: zone.iter().copied().fold(0.0, f64::max),
            single_pair_max_reduction,
        })
    }
}

/// Iterator over the pairs in contact.
struct Contacts<'a> {
    mesh: &'a MeshStiffness,
    position: f64,
    tooth: usize,
}

impl Iterator for Contacts<'_> {
    type Item = Contact;

    fn next(&mut self) -> Option<Contact> {
        let m = self.mesh;
        if self.position > m.path_length_m {
            return None;
        }
        let c = Contact {
            tooth: self.tooth,
            position_m: self.position,
            stiffness_n_per_m: m.pair_stiffness(self.tooth, self.position, true),
        };
        self.position += m.base_pitch_m;
        self.tooth = if self.tooth == 0 {
            m.teeth - 1
        } else {
            self.tooth - 1
        };
        Some(c)
    }
}

/// Roll of planet `n` when the sun angle (relative to the carrier) is 0 and planet 0 has roll
/// 0, such that the sun teeth interlock with every planet: ρ_n0 = −(2π/Z_p) γ_sn with
/// γ_sn = frac(Z_s (ψ_n − ψ_0)/2π): planet n lags planet 0 by γ_sn mesh cycles.
///
/// Reference: at sun angle 0 a sun tooth space is centred on the line to planet 0 (which
/// holds tooth 0 of planet 0 pointing at the sun). With rigid kinematics
/// ρ_n = (Z_s/Z_p) θ_sc + ρ_n0 ([`kinematic_planet_roll_rad`]). The ring meshes follow from each
/// planet's roll; they are mutually consistent exactly when the stage is assemblable.
pub fn planet_initial_roll_rad(geometry: &StageGeometry, n: usize) -> Result<f64, FieldError> {
    let gamma = geometry.sun_mesh_phase.get(n).ok_or_else(|| {
        FieldError::new(
            "planet",
            format!(
                "planet {n} does not exist (the stage has {})",
                geometry.n_planets
            ),
        )
    })?;
    Ok(-TAU / geometry.planet.teeth as f64 * gamma)
}

/// Rigid-kinematics roll of planet `n` for a sun rotation `sun_relative_angle_rad` relative to
/// the carrier (forward positive): (Z_s/Z_p) θ_sc + ρ_n0.
#[cfg(test)]
pub fn kinematic_planet_roll_rad(
    geometry: &StageGeometry,
    n: usize,
    sun_relative_angle_rad: f64,
) -> Result<f64, FieldError> {
    let ratio = geometry.sun.teeth as f64 / geometry.planet.teeth as f64;
    Ok(ratio * sun_relative_angle_rad + planet_initial_roll_rad(geometry, n)?)
}

#[cfg(test)]
mod tests {
    use super::super::crack::{CrackModel, CrackProfile, DepthProfile};
    use super::super::geometry::{
        external_half_tooth_angle_base, fillet_half_angle, involute, GearParams,
    };
    use super::*;

    fn stage(p: &GearParams) -> StageGeometry {
        StageGeometry::new(p).unwrap_or_else(|e| panic!("{e}"))
    }

    fn mesh(g: &StageGeometry, kind: MeshKind, crack: Option<&ToothCrack>) -> MeshStiffness {
        MeshStiffness::new(g, kind, 0, crack, &MeshStiffnessOptions::default())
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Deterministic pseudo-random rolls over several revolutions, negative ones included.
    fn rolls() -> impl Iterator<Item = f64> {
        (0..400).map(|i| -20.0 + 0.1234567 * i as f64 + 1e-3 * ((i * 7919) % 101) as f64)
    }

    #[test]
    fn mesh_kind_names() {
        for k in MeshKind::ALL {
            assert_eq!(k.as_str().parse::<MeshKind>(), Ok(k));
            assert_eq!(k.to_string(), k.as_str());
            let json = serde_json::to_string(&k).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", k.as_str()));
        }
        assert!("sun_planet".parse::<MeshKind>().is_err());
    }

    /// Every computed contact lies on the flank the convention says: the contact point on the
    /// line of action (planet-local frame, x towards the sun, counter-clockwise positive, the
    /// planet running clockwise) sits at angle ±(α₂ − inv α) from tooth k's centre-line, on the
    /// trailing (counter-clockwise) side for the sun mesh and the leading side for the ring.
    #[test]
    fn contact_points_lie_on_the_loaded_flanks() {
        let g = stage(&GearParams::default());
        let rb = g.planet.base_radius_m;
        let a2 = g.planet.half_tooth_angle_base_rad;
        let zp = g.planet.teeth as f64;
        for kind in MeshKind::ALL {
            let m = mesh(&g, kind, None);
            let mg = mesh_of(&g, kind);
            let aw = mg.operating_pressure_angle_rad;
            // Tangency point and the unit direction of increasing planet roll length.
            let (tangent_angle, dir) = match kind {
                MeshKind::SunPlanet => (-aw, (aw.sin(), aw.cos())),
                MeshKind::RingPlanet => (PI + aw, (-aw.sin(), aw.cos())),
            };
            let t0 = (rb * tangent_angle.cos(), rb * tangent_angle.sin());
            // The line also touches the mate's base circle (mate centre at (a_w, 0)).
            let cross = |a: (f64, f64), b: (f64, f64)| a.0 * b.1 - a.1 * b.0;
            let to_mate = (g.centre_distance_m - t0.0, -t0.1);
            let mate_rb = match kind {
                MeshKind::SunPlanet => g.sun.base_radius_m,
                MeshKind::RingPlanet => g.ring.base_radius_m,
            };
            assert!((cross(dir, to_mate).abs() - mate_rb).abs() < 1e-12);
            // The force on the planet acts along −dir: it drives the planet (clockwise torque)
            // in the sun mesh and resists it in the ring mesh.
            let torque = cross(t0, (-dir.0, -dir.1));
            match kind {
                MeshKind::SunPlanet => assert!(torque < 0.0),
                MeshKind::RingPlanet => assert!(torque > 0.0),
            }
            let mut seen = 0;
            for roll in rolls() {
                for c in m.contacts(roll) {
                    seen += 1;
                    let t = mg.start_planet_roll_m + m.pair.direction * c.position_m;
                    let x = (t0.0 + t * dir.0, t0.1 + t * dir.1);
                    let r = x.0.hypot(x.1);
                    let centre = -(roll - TAU * c.tooth as f64 / zp);
                    let d = (x.1.atan2(x.0) - centre + PI).rem_euclid(TAU) - PI;
                    let half = a2 - involute((rb / r).acos());
                    let want = match kind {
                        MeshKind::SunPlanet => half,
                        MeshKind::RingPlanet => -half,
                    };
                    assert!(
                        (d - want).abs() < 1e-10,
                        "{kind} roll {roll} tooth {}",
                        c.tooth
                    );
                }
            }
            assert!(seen > 400);
        }
    }

    #[test]
    fn healthy_mesh_is_periodic_and_contacts_advance_with_roll() {
        let g = stage(&GearParams::default());
        for kind in MeshKind::ALL {
            let m = mesh(&g, kind, None);
            let period = m.mesh_period_roll_rad();
            assert!((period - TAU / 24.0).abs() < 1e-15);
            for roll in rolls() {
                let (a, b) = (m.stiffness(roll), m.stiffness(roll + period));
                assert!(rel(a, b) < 1e-9, "{kind} {roll}");
                // Tooth k takes over from tooth k−1 one period later, position unchanged.
                let now: Vec<Contact> = m.contacts(roll).collect();
                let later: Vec<Contact> = m.contacts(roll + period).collect();
                for (c, l) in now.iter().zip(&later) {
                    if (c.position_m - l.position_m).abs() < 1e-9 {
                        assert_eq!((c.tooth + 1) % 24, l.tooth);
                    }
                }
                // Small roll increments move every contact by r_bp per radian.
                let dr = 1e-4;
                let step: Vec<Contact> = m.contacts(roll + dr).collect();
                for c in &now {
                    if let Some(s) = step.iter().find(|s| s.tooth == c.tooth) {
                        let adv = (s.position_m - c.position_m) / dr;
                        assert!(rel(adv, g.planet.base_radius_m) < 1e-6, "{adv}");
                    }
                }
            }
        }
    }

    #[test]
    fn pairs_in_contact_alternate_with_the_right_duty_cycle() {
        let g = stage(&GearParams::default());
        for kind in MeshKind::ALL {
            let m = mesh(&g, kind, None);
            let eps = m.contact_ratio();
            let (lo, hi) = (eps.floor() as usize, eps.ceil() as usize);
            let n = 20_000;
            let mut high = 0;
            for i in 0..n {
                let roll = 0.3 + m.mesh_period_roll_rad() * (i as f64 + 0.5) / n as f64;
                let count = m.contacts(roll).count();
                assert!(
                    count == lo || count == hi,
                    "{kind}: {count} pairs, eps {eps}"
                );
                if count == hi {
                    high += 1;
                }
            }
            let duty = high as f64 / n as f64;
            assert!(
                (duty - (eps - eps.floor())).abs() < 2e-4,
                "{kind}: {duty} vs {eps}"
            );
        }
    }

    #[test]
    fn sun_and_ring_meshes_engage_opposite_sides_of_the_planet() {
        let g = stage(&GearParams::default());
        let sun = mesh(&g, MeshKind::SunPlanet, None);
        let ring = mesh(&g, MeshKind::RingPlanet, None);
        for roll in rolls() {
            let phi = |tooth: usize| (roll - TAU * tooth as f64 / 24.0 + PI).rem_euclid(TAU) - PI;
            // Sun contacts: tooth centre-lines within ±60° of the sun direction; ring: of the
            // opposite direction.
            for c in sun.contacts(roll) {
                assert!(phi(c.tooth).abs() < PI / 3.0);
            }
            for c in ring.contacts(roll) {
                assert!(phi(c.tooth).abs() > 2.0 * PI / 3.0);
            }
        }
        // Tooth 0 meets the sun at roll ~0 and the ring about half a revolution later; the
        // offset from exactly π is the geometric sun-ring phase.
        let s = sun.engagement_roll_rad(0);
        let r = ring.engagement_roll_rad(0);
        let gap = (r - s).rem_euclid(TAU);
        assert!((gap - PI).abs() < 0.6, "{gap}");
    }

    /// A plain external spur pair (gear 1 in the planet's role), for the regression values of
    /// an independent computation: standard rack cut, h_a* 1, c* 0.25, 20°, bore r_f/4, path of contact cut
    /// at the base circles (involute interference of undercut gears excluded).
    fn spur_pair(z1: usize, z2: usize, m: f64, width: f64, e: f64) -> PairModel {
        let a = 20f64.to_radians();
        let tooth = |z: usize| {
            let rf = m * (z as f64 / 2.0 - 1.25);
            ExternalTooth {
                teeth: z,
                base_radius_m: m * z as f64 * a.cos() / 2.0,
                root_radius_m: rf,
                half_angle_base_rad: external_half_tooth_angle_base(z, 0.0, a),
                fillet_half_angle_rad: fillet_half_angle(z, 0.0, a, 1.0, 0.25),
                bore_radius_m: rf / 4.0,
            }
        };
        let (t1, t2) = (tooth(z1), tooth(z2));
        let roll = |z: usize, t: &ExternalTooth| {
            let ra = m * (z as f64 / 2.0 + 1.0);
            (ra * ra - t.base_radius_m * t.base_radius_m).sqrt()
        };
        let g = m * (z1 + z2) as f64 / 2.0 * a.sin();
        // Contact only where both flanks are involutes: the standard 13-tooth gear is undercut
        // and the 24-tooth tip would reach 0.14 m (modules) below its base circle.
        let start = roll(z1, &t1).min(g);
        let end = (g - roll(z2, &t2)).max(0.0);
        PairModel {
            planet: t1,
            mate: Mate::External(t2),
            material: Material {
                youngs_modulus_pa: e,
                poisson_ratio: 0.3,
            },
            width_m: width,
            line_of_action_m: g,
            start_planet_roll_m: start,
            direction: -1.0,
            path_length_m: start - end,
        }
    }

    fn spur_mesh(pair: PairModel, crack: Option<(&ToothCrack, CrackShape)>) -> MeshStiffness {
        let z = pair.planet.teeth;
        let pb = TAU * pair.planet.base_radius_m / z as f64;
        let pitch = pair.start_planet_roll_m - pair.planet.base_radius_m * 20f64.to_radians().tan();
        MeshStiffness::from_pair(
            pair,
            MeshKind::SunPlanet,
            0,
            z,
            pb,
            0.0,
            pitch,
            crack,
            &MeshStiffnessOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"))
    }

    fn close(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            rel(got, want) < tol,
            "{what}: got {got:.4e}, reference {want:.4e}"
        );
    }

    /// The stage's sun-planet pair unshifted (13/24 teeth, m = 2.5 mm, 25 mm face, E = 206 GPa):
    /// contact ratio, single-pair and mesh stiffness ranges and the pitch point's component
    /// stiffnesses (bending, shear, axial, fillet, Hertz; eq 6) within 5 % of reference values
    /// computed apart from this code by the same potential energy method (not published
    /// values).
    #[test]
    fn unshifted_13_24_pair_stiffnesses_and_contact_ratio() {
        let m = spur_mesh(spur_pair(13, 24, 2.5e-3, 0.025, 206e9), None);
        let s = m.summary();
        // The reference ε = 1.52 is the tip-to-tip formula; the 24-tooth tip reaches 0.047 base
        // pitches below the undercut 13-tooth gear's base circle (involute interference), a part
        // of the path without involute contact, which this model refuses: ε = 1.474 here. The
        // stiffness values below differ from the reference values by that missing segment (≤ 4 %).
        let a = 20f64.to_radians();
        let roll = |z: f64| ((z / 2.0 + 1.0).powi(2) - (z / 2.0 * a.cos()).powi(2)).sqrt();
        let tip_to_tip = (roll(13.0) + roll(24.0) - 18.5 * a.sin()) / (PI * a.cos());
        close(tip_to_tip, 1.52, 0.005, "tip-to-tip contact ratio");
        close(
            s.contact_ratio,
            roll(13.0) / (PI * a.cos()),
            1e-12,
            "contact ratio",
        );
        close(s.single_pair.min_n_per_m, 1.75e8, 0.05, "single pair min");
        close(s.single_pair.max_n_per_m, 2.43e8, 0.05, "single pair max");
        close(s.healthy.min_n_per_m, 2.33e8, 0.05, "mesh min");
        close(s.healthy.max_n_per_m, 4.30e8, 0.05, "mesh max");
        close(s.healthy.mean_n_per_m, 3.38e8, 0.05, "mesh mean");
        let p = &s.pitch_point;
        let get = |v: Option<f64>| v.unwrap_or(f64::NAN);
        close(get(p.planet.bending_n_per_m), 4.8e9, 0.05, "sun k_b");
        close(get(p.planet.shear_n_per_m), 2.3e9, 0.05, "sun k_s");
        close(get(p.planet.axial_n_per_m), 1.3e11, 0.05, "sun k_a");
        close(get(p.planet.fillet_n_per_m), 7.2e8, 0.05, "sun k_f");
        close(get(p.mate.bending_n_per_m), 7.4e9, 0.05, "planet k_b");
        close(get(p.mate.shear_n_per_m), 2.5e9, 0.05, "planet k_s");
        close(get(p.mate.axial_n_per_m), 9.2e10, 0.05, "planet k_a");
        close(get(p.mate.fillet_n_per_m), 7.7e8, 0.05, "planet k_f");
        close(p.hertz_n_per_m, 4.46e9, 0.05, "k_h");
    }

    /// A benchmark pair of the crack-stiffness literature (19/48 teeth, m = 3.2 mm, 16 mm
    /// face, E = 206.8 GPa): contact ratio, single-pair and mesh stiffness ranges and mean
    /// within 5 % of reference values computed apart from this code by the same potential
    /// energy method (not published values).
    #[test]
    fn benchmark_19_48_pair_contact_ratio_and_mesh_stiffness() {
        let m = spur_mesh(spur_pair(19, 48, 3.2e-3, 0.016, 206.8e9), None);
        let s = m.summary();
        // The 48-tooth root circle lies above its base circle; its cantilever starts at the
        // root circle here (the reference computation started it at the base circle), which makes
        // this pair 2.6-4.2 % stiffer than the reference values.
        close(s.contact_ratio, 1.646, 0.005, "contact ratio");
        close(s.single_pair.min_n_per_m, 1.16e8, 0.05, "single pair min");
        close(s.single_pair.max_n_per_m, 1.60e8, 0.05, "single pair max");
        close(s.healthy.min_n_per_m, 1.56e8, 0.05, "mesh min");
        close(s.healthy.max_n_per_m, 2.88e8, 0.05, "mesh max");
        close(s.healthy.mean_n_per_m, 2.40e8, 0.05, "mesh mean");
    }

    /// A straight crack through the whole face width at 45°, 25, 50 and 75 % of the depth that
    /// reaches the tooth's centre line: the mean and largest stiffness reduction in the
    /// single-tooth zone within 10 % (relative) of reference values computed apart from this
    /// code by the same method (not published values).
    #[test]
    fn through_width_crack_reduces_the_single_tooth_zone_stiffness() {
        // 24-tooth wheel (cracked, in the planet's role) against the 13-tooth pinion.
        let pair = spur_pair(24, 13, 2.5e-3, 0.025, 206e9);
        let qmax = pair.planet.root_half_thickness_m() / 45f64.to_radians().sin();
        let reference = [
            (0.25, 0.030, 0.041),
            (0.50, 0.077, 0.108),
            (0.75, 0.149, 0.208),
        ];
        for (ratio, mean, max) in reference {
            let crack = ToothCrack {
                level: 1.0,
                depth_ratio: ratio,
                ..ToothCrack::default()
            };
            let shape = CrackShape {
                depth_m: ratio * qmax,
                angle_rad: 45f64.to_radians(),
                profile: DepthProfile::Uniform {
                    cracked_fraction: 1.0,
                },
                model: CrackModel::Section,
            };
            let m = spur_mesh(pair.clone(), Some((&crack, shape)));
            let Some(r) = m.summary().crack else {
                panic!("no crack")
            };
            close(r.single_tooth_zone_mean_reduction, mean, 0.10, "zone mean");
            close(r.single_tooth_zone_max_reduction, max, 0.10, "zone max");
        }
    }

    #[test]
    fn module_invariance() {
        let scaled = |m: f64| {
            let f = m / 2.5e-3;
            GearParams {
                module_m: m,
                sun_bore_radius_m: 0.007 * f,
                planet_bore_radius_m: 0.010 * f,
                ring_outer_radius_m: 0.0925 * f,
                ..GearParams::default()
            }
        };
        let crack = ToothCrack {
            level: 0.5,
            ..ToothCrack::default()
        };
        let base = stage(&scaled(2.5e-3));
        for kind in MeshKind::ALL {
            let reference = mesh(&base, kind, Some(&crack)).curve(480);
            for m in [2e-3, 3e-3] {
                let other = mesh(&stage(&scaled(m)), kind, Some(&crack)).curve(480);
                for (a, b) in reference
                    .stiffness_n_per_m
                    .iter()
                    .zip(&other.stiffness_n_per_m)
                {
                    assert!(rel(*b, *a) < 1e-9, "{kind} m {m}: {b} vs {a}");
                }
            }
        }
    }

    #[test]
    fn no_crack_is_exactly_healthy() {
        let g = stage(&GearParams::default());
        for kind in MeshKind::ALL {
            let healthy = mesh(&g, kind, None).curve(2400);
            for c in [
                ToothCrack {
                    level: 0.0,
                    ..ToothCrack::default()
                },
                ToothCrack {
                    level: 0.75,
                    depth_ratio: 0.0,
                    ..ToothCrack::default()
                },
                ToothCrack {
                    level: 0.75,
                    planet: 2,
                    ..ToothCrack::default()
                },
            ] {
                let m = mesh(&g, kind, Some(&c));
                assert_eq!(m.curve(2400), healthy, "{c:?}");
                assert!(m.summary().crack.is_none());
            }
        }
    }

    #[test]
    fn crack_reduces_only_while_the_cracked_tooth_is_engaged() {
        let g = stage(&GearParams::default());
        let crack = ToothCrack {
            tooth: 5,
            level: 0.5,
            ..ToothCrack::default()
        };
        let mut starts = Vec::new();
        for kind in MeshKind::ALL {
            let m = mesh(&g, kind, Some(&crack));
            let n = 24 * 400;
            let mut runs = 0;
            let mut inside_prev = false;
            for i in 0..n {
                let roll = TAU * i as f64 / n as f64;
                let engaged = m.contacts(roll).any(|c| c.tooth == 5);
                let (kc, kh) = (m.stiffness(roll), m.healthy_stiffness(roll));
                if engaged {
                    assert!(kc < kh, "{kind} {roll}");
                } else {
                    assert_eq!(kc, kh, "{kind} {roll}");
                }
                if engaged && !inside_prev {
                    runs += 1;
                }
                inside_prev = engaged;
            }
            let wraps = inside_prev && m.contacts(0.0).any(|c| c.tooth == 5);
            assert_eq!(runs - usize::from(wraps), 1, "{kind}: once per revolution");
            starts.push(m.engagement_roll_rad(5));
        }
        // The two engagements are about half a planet revolution apart.
        let gap = (starts[1] - starts[0]).rem_euclid(TAU);
        assert!((gap - PI).abs() < 0.6, "{gap}");
    }

    #[test]
    fn reduction_grows_with_level_and_depth() {
        let g = stage(&GearParams::default());
        for kind in MeshKind::ALL {
            let red = |level: f64, depth_ratio: f64| {
                let c = ToothCrack {
                    level,
                    depth_ratio,
                    ..ToothCrack::default()
                };
                mesh(&g, kind, Some(&c))
                    .summary()
                    .crack
                    .map_or(0.0, |r| r.mean_reduction)
            };
            let mut last = 0.0;
            for level in [0.1, 0.25, 0.5, 0.75, 1.0] {
                let r = red(level, 0.5);
                assert!(r > last, "{kind} level {level}: {r}");
                last = r;
            }
            let mut last = 0.0;
            for depth in [0.1, 0.3, 0.5, 0.7, 0.9] {
                let r = red(0.5, depth);
                assert!(r > last, "{kind} depth {depth}: {r}");
                last = r;
            }
        }
    }

    /// Largest sun-mesh stiffness reduction of a 75 % crack of the given model, profile and
    /// depth.
    fn sun_reduction_75(model: CrackModel, profile: CrackProfile, depth_ratio: f64) -> f64 {
        let g = stage(&GearParams::default());
        let c = ToothCrack {
            level: 0.75,
            depth_ratio,
            model,
            profile,
            ..ToothCrack::default()
        };
        mesh(&g, MeshKind::SunPlanet, Some(&c))
            .summary()
            .crack
            .map_or(0.0, |r| r.max_reduction)
    }

    #[test]
    fn section_and_fracture_models_agree_where_both_hold() {
        // Two independent derivations (Tian's cut section; the edge crack's energy release
        // with Tada's factors) of the same crack, up to the centre-line where the section
        // rule ends: within a fifth of each other in the largest stiffness reduction, and
        // within 5 % at the centre-line.
        for profile in [CrackProfile::Parabolic, CrackProfile::Uniform] {
            for (depth, tolerance) in [(0.5, 0.2), (0.99, 0.05)] {
                let s = sun_reduction_75(CrackModel::Section, profile, depth);
                let f = sun_reduction_75(CrackModel::Fracture, profile, depth);
                assert!(
                    (f / s - 1.0).abs() < tolerance,
                    "{profile:?} depth {depth}: {s} vs {f}"
                );
            }
        }
        // Past the centre-line only the fracture model goes on, and softens further; a uniform
        // crack softens more than a parabolic one of the same face depth.
        let mut last = 0.0;
        for depth in [0.99, 1.4, 1.8] {
            let p = sun_reduction_75(CrackModel::Fracture, CrackProfile::Parabolic, depth);
            let u = sun_reduction_75(CrackModel::Fracture, CrackProfile::Uniform, depth);
            assert!(p > last && u > p, "depth {depth}: {p}, {u}");
            last = p;
        }
    }

    #[test]
    fn a_fracture_crack_is_closed_under_the_ring_mesh() {
        let g = stage(&GearParams::default());
        let c = ToothCrack {
            level: 0.75,
            depth_ratio: 1.5,
            model: CrackModel::Fracture,
            ..ToothCrack::default()
        };
        let ring = mesh(&g, MeshKind::RingPlanet, Some(&c));
        let healthy = mesh(&g, MeshKind::RingPlanet, None);
        assert!(ring.summary().crack.is_none());
        assert_eq!(ring.healthy, healthy.healthy);
        assert!(mesh(&g, MeshKind::SunPlanet, Some(&c))
            .summary()
            .crack
            .is_some());
        // The section model's crack weakens both meshes.
        let s = ToothCrack {
            model: CrackModel::Section,
            depth_ratio: 0.9,
            ..c
        };
        assert!(mesh(&g, MeshKind::RingPlanet, Some(&s))
            .summary()
            .crack
            .is_some());
    }

    #[test]
    fn spacing_errors_follow_eq_7() {
        let g = stage(&GearParams::default());
        let mut errors = vec![0.0; 24];
        errors[3] = 5e-6;
        let opts = MeshStiffnessOptions {
            spacing_errors_m: errors.clone(),
            ..MeshStiffnessOptions::default()
        };
        let m = MeshStiffness::new(&g, MeshKind::SunPlanet, 0, None, &opts)
            .unwrap_or_else(|e| panic!("{e}"));
        let plain = mesh(&g, MeshKind::SunPlanet, None);
        let mut affected = 0;
        for roll in rolls() {
            let contacts: Vec<Contact> = m.contacts(roll).collect();
            let sum: f64 = contacts.iter().map(|c| c.stiffness_n_per_m).sum();
            let sum_ke: f64 = contacts
                .iter()
                .map(|c| c.stiffness_n_per_m * errors[c.tooth])
                .sum();
            for f in [500.0, 1100.0, 4000.0] {
                let want = sum / (1.0 + sum_ke / f);
                assert!(rel(m.stiffness_at_load(roll, f), want) < 1e-12);
            }
            assert_eq!(m.stiffness_at_load(roll, 0.0), plain.stiffness(roll));
            assert!(rel(m.stiffness(roll), sum / (1.0 + sum_ke / 1100.0)) < 1e-12);
            if sum_ke > 0.0 {
                affected += 1;
                assert!(m.stiffness(roll) < plain.stiffness(roll));
            }
        }
        assert!(affected > 0);
    }

    /// A mesh whose planet flank errors are `planet` (m, per tooth), the other gear's zero,
    /// no profile slopes.
    fn with_planet_errors(g: &StageGeometry, kind: MeshKind, planet: Vec<f64>) -> MeshStiffness {
        let mut m = mesh(g, kind, None);
        let zeros = |n: usize| FlankErrors {
            position_m: vec![0.0; n],
            profile_slope_m: vec![0.0; n],
        };
        let other = match kind {
            MeshKind::SunPlanet => g.sun.teeth,
            MeshKind::RingPlanet => g.ring.teeth,
        };
        m.pair_errors = Some(PairErrors {
            planet: FlankErrors {
                profile_slope_m: vec![0.0; planet.len()],
                position_m: planet,
            },
            other: zeros(other),
            other_teeth: other as i64,
            other_offset: 0,
            other_direction: 1,
        });
        m
    }

    #[test]
    fn tooth_errors_shift_and_unload_the_pairs() {
        let g = stage(&GearParams::default());
        let plain = mesh(&g, MeshKind::SunPlanet, None);
        // The same error on every tooth is a pure shift: K (δ − e) once δ > e, else nothing.
        let shifted = with_planet_errors(&g, MeshKind::SunPlanet, vec![1e-6; 24]);
        for roll in rolls() {
            let k = plain.stiffness(roll);
            let (f, kl, touch) = shifted.elastic_force(roll, 3e-6, false);
            assert!(rel(f, k * 2e-6) < 1e-12 && rel(kl, k) < 1e-12 && touch);
            assert_eq!(
                shifted.elastic_force(roll, 0.5e-6, false),
                (0.0, 0.0, false)
            );
            let (fb, _, _) = shifted.elastic_force(roll, 0.5e-6, true);
            assert!(rel(fb, -k * 0.5e-6) < 1e-12);
            // Without errors the force is the plain K δ.
            assert_eq!(plain.elastic_force(roll, 3e-6, false), (k * 3e-6, k, true));
        }
        // One tooth standing 10 µm back: while it is in double contact and δ < 10 µm, only the
        // other pair carries load.
        let mut e = vec![0.0; 24];
        e[5] = 10e-6;
        let back = with_planet_errors(&g, MeshKind::SunPlanet, e);
        let mut seen = 0;
        for roll in rolls() {
            let contacts: Vec<Contact> = plain.contacts(roll).collect();
            if contacts.len() == 2 && contacts.iter().any(|c| c.tooth == 5) {
                let other: f64 = contacts
                    .iter()
                    .filter(|c| c.tooth != 5)
                    .map(|c| c.stiffness_n_per_m)
                    .sum();
                let (f, kl, _) = back.elastic_force(roll, 3e-6, false);
                assert!(rel(f, other * 3e-6) < 1e-12 && rel(kl, other) < 1e-12);
                seen += 1;
            }
        }
        assert!(seen > 0);
    }

    #[test]
    fn contact_changes_are_predicted_where_the_gap_closes() {
        let g = stage(&GearParams::default());
        let m = with_planet_errors(&g, MeshKind::SunPlanet, vec![1e-6; 24]);
        // Roll held still, deflection rising at 1 mm/s from 0.5 µm: the gap closes after
        // 0.5 ms; falling from 3 µm at 2 mm/s and decelerating, a quadratic root.
        let roll = [0.3, 0.0, 0.0];
        let t = m
            .time_to_contact_change(roll, [0.5e-6, 1e-3, 0.0], 1e-3)
            .unwrap();
        assert!(rel(t, 0.5e-3) < 1e-12, "{t}");
        assert!(m
            .time_to_contact_change(roll, [0.5e-6, 1e-3, 0.0], 0.4e-3)
            .is_none());
        let (c, b, a) = (2e-6, -2e-3, 0.25);
        let t = m
            .time_to_contact_change(roll, [3e-6, b, 2.0 * a], 1e-2)
            .unwrap();
        let want = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
        assert!(rel(t, want) < 1e-9, "{t} vs {want}");
        assert!(mesh(&g, MeshKind::SunPlanet, None)
            .time_to_contact_change(roll, [0.5e-6, 1e-3, 0.0], 1.0)
            .is_none());
    }

    #[test]
    fn first_root_picks_the_smallest_positive_root_within_the_horizon() {
        assert_eq!(first_root(1.0, -1.0, 0.0, 2.0), Some(1.0));
        assert_eq!(first_root(1.0, -1.0, 0.0, 0.5), None);
        assert_eq!(first_root(1.0, 1.0, 0.0, 10.0), None);
        // (t − 1)(t − 3) = t² − 4t + 3.
        assert!((first_root(3.0, -4.0, 1.0, 10.0).unwrap() - 1.0).abs() < 1e-12);
        assert!((first_root(-3.0, 4.0, -1.0, 10.0).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(first_root(1.0, 0.0, 1.0, 10.0), None);
        assert_eq!(first_root(0.0, 1.0, 0.0, 10.0), None);
    }

    #[test]
    fn tooth_error_options_are_checked() {
        let g = stage(&GearParams::default());
        let graded = |iso_grade: f64, seed: u64| MeshStiffnessOptions {
            tooth_errors: Some(ToothErrorSpec { iso_grade, seed }),
            ..MeshStiffnessOptions::default()
        };
        let e = MeshStiffness::new(&g, MeshKind::SunPlanet, 0, None, &graded(0.0, 0)).unwrap_err();
        assert_eq!(e.path.to_string(), "tooth_errors.iso_grade");
        let both = MeshStiffnessOptions {
            spacing_errors_m: vec![0.0; 24],
            ..graded(5.0, 0)
        };
        let e = MeshStiffness::new(&g, MeshKind::SunPlanet, 0, None, &both).unwrap_err();
        assert_eq!(e.path.to_string(), "tooth_errors");
        // Every planet's sun mesh sees the sun's same errors, each planet its own.
        let ok = graded(5.0, 7);
        let build = |n| MeshStiffness::new(&g, MeshKind::SunPlanet, n, None, &ok).unwrap();
        let (a, b) = (build(0), build(1));
        let (ea, eb) = (a.pair_errors.unwrap(), b.pair_errors.unwrap());
        assert_eq!(ea.other, eb.other);
        assert_ne!(ea.planet, eb.planet);
    }

    #[test]
    fn invalid_inputs_are_named() {
        let g = stage(&GearParams::default());
        let d = MeshStiffnessOptions::default;
        let build = |planet: usize, crack: Option<&ToothCrack>, o: MeshStiffnessOptions| {
            MeshStiffness::new(&g, MeshKind::RingPlanet, planet, crack, &o)
                .err()
                .map(|e| e.path.to_string())
        };
        assert_eq!(build(4, None, d()).as_deref(), Some("planet"));
        let bad = ToothCrack {
            level: 2.0,
            ..ToothCrack::default()
        };
        assert_eq!(build(0, Some(&bad), d()).as_deref(), Some("crack.level"));
        let bad = ToothCrack {
            tooth: 30,
            ..ToothCrack::default()
        };
        assert_eq!(build(0, Some(&bad), d()).as_deref(), Some("crack.tooth"));
        let cases = [
            (
                MeshStiffnessOptions {
                    table_points: 3,
                    ..d()
                },
                "table_points",
            ),
            (
                MeshStiffnessOptions {
                    crack_slices: 0,
                    ..d()
                },
                "crack_slices",
            ),
            (
                MeshStiffnessOptions {
                    spacing_errors_m: vec![0.0; 5],
                    ..d()
                },
                "spacing_errors_m",
            ),
            (
                MeshStiffnessOptions {
                    spacing_errors_m: vec![-1e-6; 24],
                    ..d()
                },
                "spacing_errors_m",
            ),
            (
                MeshStiffnessOptions {
                    nominal_force_n: 0.0,
                    ..d()
                },
                "nominal_force_n",
            ),
            (
                MeshStiffnessOptions {
                    nominal_force_n: f64::NAN,
                    ..d()
                },
                "nominal_force_n",
            ),
        ];
        for (o, field) in cases {
            assert_eq!(build(0, None, o).as_deref(), Some(field));
        }
        assert_eq!(
            planet_initial_roll_rad(&g, 4)
                .err()
                .map(|e| e.path.to_string())
                .as_deref(),
            Some("planet")
        );
    }

    /// Sun angle 0: a sun space is centred on the line to planet 0. For planet n the sun space
    /// nearest to its line of centres is δ_s away (counter-clockwise); interlocking needs the
    /// planet to be (Z_s/Z_p) δ_s of roll past a tooth-on-centre position. For an assemblable
    /// stage the ring (spaces centred on planet 0's outward line, Z_p even) fits every planet.
    #[test]
    fn initial_rolls_interlock_with_the_sun_and_the_ring() {
        let check = |g: &StageGeometry| -> bool {
            let (zs, zp, zr) = (
                g.sun.teeth as f64,
                g.planet.teeth as f64,
                g.ring.teeth as f64,
            );
            let mut ring_ok = true;
            for (n, psi) in g.planet_angles_rad.iter().enumerate() {
                let rho0 = planet_initial_roll_rad(g, n).unwrap_or(f64::NAN);
                let pitch_s = TAU / zs;
                let delta_s = -psi - (-psi / pitch_s).round() * pitch_s;
                let excess = rho0 - zs / zp * delta_s;
                let cycles = excess / (TAU / zp);
                assert!(
                    (cycles - cycles.round()).abs() < 1e-9,
                    "planet {n}: {cycles}"
                );
                // The sun turns θ* = −δ_s to centre the space; the ring turns −(Z_s/Z_r) θ*.
                let theta = -delta_s;
                let ring_pos = (psi + zs / zr * theta) * zr / TAU;
                ring_ok &= (ring_pos - ring_pos.round()).abs() < 1e-9;
                let roll = kinematic_planet_roll_rad(g, n, theta).unwrap_or(f64::NAN);
                let k = roll / (TAU / zp);
                assert!((k - k.round()).abs() < 1e-9);
            }
            ring_ok
        };
        assert!(check(&stage(&GearParams::default())));
        let ideal = GearParams {
            planet_angles_deg: Some(vec![0.0, 90.0, 180.0, 270.0]),
            ..GearParams::default()
        };
        assert!(!check(&stage(&ideal)));
        assert_eq!(
            planet_initial_roll_rad(&stage(&GearParams::default()), 0).ok(),
            Some(-0.0)
        );
    }

    #[test]
    fn summary_and_curve() {
        let g = stage(&GearParams::default());
        let crack = ToothCrack {
            level: 0.25,
            ..ToothCrack::default()
        };
        for kind in MeshKind::ALL {
            let m = mesh(&g, kind, Some(&crack));
            let s = m.summary();
            assert_eq!(s.kind, kind);
            assert!((s.contact_ratio - mesh_of(&g, kind).contact_ratio).abs() < 1e-12);
            assert!(s.healthy.min_n_per_m < s.healthy.mean_n_per_m);
            assert!(s.healthy.mean_n_per_m < s.healthy.max_n_per_m);
            assert!(s.revolution.min_n_per_m < s.healthy.min_n_per_m);
            let r = s.crack.clone().unwrap_or_else(|| panic!("crack missing"));
            assert!(r.max_reduction > r.mean_reduction && r.mean_reduction > 0.0);
            assert!(r.single_pair_max_reduction >= r.max_reduction);
            let pp = &s.pitch_point;
            assert!(pp.position_m > 0.0 && pp.position_m < s.path_length_m);
            let healthy_here = lerp(&m.healthy, m.inv_step, pp.position_m);
            assert!(rel(pp.single_pair_n_per_m, healthy_here) < 1e-4);
            assert!(serde_json::to_value(&s).is_ok());
            let c = m.curve(24 * 64);
            assert_eq!(c.angle_rad.len(), 24 * 64);
            assert!((m.mean_stiffness() - s.healthy.mean_n_per_m).abs() < 1e-9);
            let sampled: f64 = (0..4096)
                .map(|i| m.healthy_stiffness(m.mesh_period_roll_rad() * i as f64 / 4096.0))
                .sum::<f64>()
                / 4096.0;
            // The sampled mean carries the O(jump / samples) error of the contact changes.
            assert!(rel(sampled, m.mean_stiffness()) < 1e-3);
        }
    }

    /// The numbers quoted in the hand-over report (run with --nocapture to see them).
    #[test]
    fn report_numbers() {
        let g = stage(&GearParams::default());
        println!(
            "x_sun {:.5} k_y {:.5} a_w {:.4e} alpha_w sp {:.4} deg rp {:.4} deg eps sp {:.4} rp {:.4}",
            g.x_sun,
            g.tip_shortening_coefficient,
            g.centre_distance_m,
            g.sun_planet.operating_pressure_angle_rad.to_degrees(),
            g.ring_planet.operating_pressure_angle_rad.to_degrees(),
            g.sun_planet.contact_ratio,
            g.ring_planet.contact_ratio
        );
        println!(
            "planet tip reduction {:.4e} m, ring tip enlargement {:.4e} m, planet gap {:?}",
            g.planet_tip_reduction_m, g.ring_tip_enlargement_m, g.min_planet_tip_gap_m
        );
        for kind in MeshKind::ALL {
            let s = mesh(&g, kind, None).summary();
            println!(
                "{kind}: single {:.4e}..{:.4e} mesh {:.4e}..{:.4e} mean {:.4e} pitch {:?}",
                s.single_pair.min_n_per_m,
                s.single_pair.max_n_per_m,
                s.healthy.min_n_per_m,
                s.healthy.max_n_per_m,
                s.healthy.mean_n_per_m,
                s.pitch_point
            );
            for level in [0.25, 0.5, 0.75] {
                let c = ToothCrack {
                    level,
                    ..ToothCrack::default()
                };
                if let Some(r) = mesh(&g, kind, Some(&c)).summary().crack {
                    println!(
                        "  level {level}: max {:.4} mean {:.4} zone mean {:.4} zone max {:.4} pair max {:.4} start {:.4} rad",
                        r.max_reduction,
                        r.mean_reduction,
                        r.single_tooth_zone_mean_reduction,
                        r.single_tooth_zone_max_reduction,
                        r.single_pair_max_reduction,
                        r.engagement_start_roll_rad
                    );
                }
            }
        }
        for (z1, z2, m, w, e) in [
            (13, 24, 2.5e-3, 0.025, 206e9),
            (19, 48, 3.2e-3, 0.016, 206.8e9),
        ] {
            let s = spur_mesh(spur_pair(z1, z2, m, w, e), None).summary();
            println!(
                "{z1}/{z2}: eps {:.4} single {:.4e}..{:.4e} mesh {:.4e}..{:.4e} mean {:.4e} pitch {:?}",
                s.contact_ratio,
                s.single_pair.min_n_per_m,
                s.single_pair.max_n_per_m,
                s.healthy.min_n_per_m,
                s.healthy.max_n_per_m,
                s.healthy.mean_n_per_m,
                s.pitch_point
            );
        }
        let pair = spur_pair(24, 13, 2.5e-3, 0.025, 206e9);
        let qmax = pair.planet.root_half_thickness_m() / 45f64.to_radians().sin();
        for ratio in [0.25, 0.5, 0.75] {
            let crack = ToothCrack {
                level: 1.0,
                depth_ratio: ratio,
                ..ToothCrack::default()
            };
            let shape = CrackShape {
                depth_m: ratio * qmax,
                angle_rad: 45f64.to_radians(),
                profile: DepthProfile::Uniform {
                    cracked_fraction: 1.0,
                },
                model: CrackModel::Section,
            };
            if let Some(r) = spur_mesh(pair.clone(), Some((&crack, shape)))
                .summary()
                .crack
            {
                println!(
                    "through-width {ratio}: zone mean {:.4} zone max {:.4} pair max {:.4} mesh max {:.4}",
                    r.single_tooth_zone_mean_reduction,
                    r.single_tooth_zone_max_reduction,
                    r.single_pair_max_reduction,
                    r.max_reduction
                );
            }
        }
    }
}
