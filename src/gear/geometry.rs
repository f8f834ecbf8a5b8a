//! Involute geometry of the planetary stage (paper table 1: Z_s = 13, four Z_p = 24 planets,
//! Z_r = 62, ring fixed) with profile shift, one shared centre distance, contact paths and
//! contact ratios, assemblable planet angles, mesh phases and simple inertias.
//!
//! Everything in [`StageGeometry`] is derived from [`GearParams`]; nothing is typed in.
//!
//! Conventions:
//! - Profile shift coefficients follow the usual sign rules (ISO 21771 / KHK): positive `x` on
//!   an external gear thickens its tooth; positive `x` on the internal ring moves the cutter
//!   radially outwards, which widens the ring's tooth space (ring tooth thickness at the
//!   reference circle `m (π/2 − 2 x_r tan α)`, tip radius `m (Z_r/2 − h_a* + x_r)`).
//! - Planet angles ψ_n are measured in the carrier frame in the sun's forward rotation direction
//!   (for a fixed ring this is also the carrier's direction).
//! - "Roll length" of a gear is the distance along a line of action from that gear's
//!   base-circle tangency point; it equals `r_b tan α` at a point of pressure angle α.
//!
//! Sources: standard involute relations; profile-shift equations
//! `inv α_w = inv α + 2 tan α Σx / ΣZ`; Sainsot, Velex & Duverger 2004 for the fillet angle
//! θ_f used by the fillet-foundation term.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

use crate::field_error::{finite, positive, FieldError};

/// Minimum tooth thickness at the tip circle, in modules ("pointed tip" limit).
const MIN_TIP_THICKNESS_MODULES: f64 = 0.2;
/// Smallest tooth counts accepted for the sun and the planet.
const MIN_TEETH: usize = 6;
/// The ring must have at least this many more teeth than the planet.
const MIN_RING_PLANET_DIFFERENCE: usize = 4;
/// Most teeth of any gear: the mesh-stiffness tables, the dynamic model and the spectra
/// are sized by them (a 1000-tooth ring is beyond any planetary stage built).
pub const MAX_TEETH: usize = 1000;
/// Most planets (the lateral-torsional model has 3 degrees of freedom per planet).
pub const MAX_PLANETS: usize = 32;
/// Tolerance, in modules, on an explicitly given `x_sun` reproducing the shared centre distance.
const CENTRE_DISTANCE_TOLERANCE_MODULES: f64 = 1e-4;
/// Tolerance, in modules, of geometric inequality checks (interference, clearances).
const GEOMETRY_TOLERANCE_MODULES: f64 = 1e-9;

/// Design parameters of the single planetary stage.
///
/// The default is the paper's PG1 (table 1: 13/24/62, four planets, ring fixed) with a
/// consistent design of our own (the paper gives no module or shifts): m = 2.5 mm, α = 20°,
/// b = 25 mm, h_a* = 1, c* = 0.25, x_p = x_r = 0.10 (ring mesh at the standard centre distance
/// 19 m), x_s solved so the sun mesh shares that centre distance (≈ 0.447), steel. The bores
/// (sun 7 mm, planet 10 mm radius) keep Sainsot's h_fi = r_f/r_int at 2.03 (sun) and 2.71
/// (planet), inside his 1.4–7 range. The ring outer radius (92.5 mm) only sets the ring's
/// inertia. The ring is fixed (the stage's only arrangement here).
///
/// Two computed tip corrections make this design consistent (see [`StageGeometry`]): the
/// assemblable angles leave an 86.4° gap in which the k_y-shortened planet tip circles would
/// overlap by 0.23 mm, so the planet tips are shortened by a further 0.43 mm; and the nominal
/// ring tip would start contact below the planet's form circle, so it is raised by 0.25 mm.
/// Resulting contact ratios: 1.209 (sun-planet), 1.610 (ring-planet).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GearParams {
    /// Sun teeth Z_s.
    pub sun_teeth: usize,
    /// Planet teeth Z_p.
    pub planet_teeth: usize,
    /// Ring teeth Z_r.
    pub ring_teeth: usize,
    /// Number of planets N.
    pub n_planets: usize,
    /// Module m (m).
    pub module_m: f64,
    /// Reference pressure angle α (degrees).
    pub pressure_angle_deg: f64,
    /// Face width b (m).
    pub face_width_m: f64,
    /// Addendum coefficient h_a*.
    pub addendum_coefficient: f64,
    /// Bottom clearance coefficient c*.
    pub clearance_coefficient: f64,
    /// Sun profile shift x_s. `None`: solved so the sun-planet operating centre distance
    /// equals the ring-planet one (required since Z_s + 2 Z_p ≠ Z_r).
    pub x_sun: Option<f64>,
    /// Planet profile shift x_p.
    pub x_planet: f64,
    /// Ring profile shift x_r (sign convention in the module documentation).
    pub x_ring: f64,
    /// Minimum radial clearance between adjacent planets' tip circles, in modules. Planet tips
    /// are shortened as far as needed to keep it (see [`StageGeometry::planet_tip_reduction_m`]).
    pub planet_gap_coefficient: f64,
    /// Sun bore radius r_int (m): inner radius of the sun blank and Sainsot's r_int.
    pub sun_bore_radius_m: f64,
    /// Planet bore radius r_int (m): inner radius of the planet blank and Sainsot's r_int.
    pub planet_bore_radius_m: f64,
    /// Ring outer radius (m): outer radius of the ring blank.
    pub ring_outer_radius_m: f64,
    /// Young's modulus E (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Density (kg/m³).
    pub density_kg_per_m3: f64,
    /// Planet angles ψ_n in degrees (carrier frame, sun's forward direction). `None`: the
    /// assemblable angles 2πk_n/(Z_s + Z_r) nearest to equal spacing.
    pub planet_angles_deg: Option<Vec<f64>>,
}

impl Default for GearParams {
    fn default() -> Self {
        GearParams {
            sun_teeth: 13,
            planet_teeth: 24,
            ring_teeth: 62,
            n_planets: 4,
            module_m: 2.5e-3,
            pressure_angle_deg: 20.0,
            face_width_m: 0.025,
            addendum_coefficient: 1.0,
            clearance_coefficient: 0.25,
            x_sun: None,
            x_planet: 0.10,
            x_ring: 0.10,
            planet_gap_coefficient: 0.25,
            sun_bore_radius_m: 0.007,
            planet_bore_radius_m: 0.010,
            ring_outer_radius_m: 0.0925,
            youngs_modulus_pa: 206e9,
            poisson_ratio: 0.3,
            density_kg_per_m3: 7850.0,
            planet_angles_deg: None,
        }
    }
}

/// Derived geometry of one gear of the stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GearGeometry {
    /// Tooth count Z.
    pub teeth: usize,
    /// Profile shift coefficient x.
    pub profile_shift: f64,
    /// Base radius r_b = m Z cos α / 2 (m).
    pub base_radius_m: f64,
    /// Reference pitch radius m Z / 2 (m).
    pub reference_radius_m: f64,
    /// Tip radius r_a (m), after the tip corrections of [`StageGeometry`]. For the ring this is
    /// its inner (tip) circle.
    pub tip_radius_m: f64,
    /// Root radius r_f (m). For the ring this is its outer (root) circle.
    pub root_radius_m: f64,
    /// Radius where the generated involute begins (m). External gears: the rack-cutter limit
    /// `√(r_b² + (r sin α − (h_a* − x) m / sin α)²)`. Ring: its root end, approximated as
    /// `r_f − c* m` (the cutter tip rounding zone).
    pub form_radius_m: f64,
    /// Half tooth angle at the base circle (rad). External gear:
    /// α₂ = π/(2Z) + 2x tan α/Z + inv α, the half-angle at radius r being α₂ − inv α_r.
    /// Ring: the constant C_r = π/(2Z) − 2x tan α/Z − inv α, the tooth half-angle at radius r
    /// being C_r + inv α_r (the ring tooth widens outwards).
    pub half_tooth_angle_base_rad: f64,
    /// Tooth thickness (chord-free arc) at the tip circle (m).
    pub tip_thickness_m: f64,
    /// Sainsot's θ_f, the half-angle of the tooth at the root circle (rad), from the ROSS
    /// expression `[π/2 + 2x tan α + 2 tan α (h_a* − ρ*) + 2ρ*/cos α]/Z`, ρ* = c*/(1 − sin α),
    /// extended with the profile-shift term. `None` for the ring (no fillet term).
    pub fillet_half_angle_rad: Option<f64>,
    /// Inner radius of the equivalent blank (m): the bore for sun and planet, the reference
    /// radius for the ring.
    pub blank_inner_radius_m: f64,
    /// Outer radius of the equivalent blank (m): the reference radius for sun and planet, the
    /// ring's outer radius for the ring.
    pub blank_outer_radius_m: f64,
    /// Mass of the equivalent annular disk of face width b (kg).
    pub mass_kg: f64,
    /// Polar moment of inertia of that disk, m (R² + r²)/2 (kg m²).
    pub polar_inertia_kg_m2: f64,
}

/// Geometry of one mesh of a planet (sun-planet or ring-planet).
///
/// Positions on the line of action are planet roll lengths: distances from the planet's
/// base-circle tangency point T_p. On the external sun mesh the sun's tangency point lies at
/// `line_of_action_m` beyond T_p (sun roll = `line_of_action_m` − planet roll); on the internal
/// ring mesh the ring's lies at `line_of_action_m` behind T_p (ring roll = planet roll +
/// `line_of_action_m`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshGeometry {
    /// Operating pressure angle α_w (rad).
    pub operating_pressure_angle_rad: f64,
    /// Planet operating pitch radius in this mesh (m).
    pub planet_operating_radius_m: f64,
    /// Mate (sun or ring) operating pitch radius (m).
    pub mate_operating_radius_m: f64,
    /// Distance between the two base tangency points, a_w sin α_w (m).
    pub line_of_action_m: f64,
    /// Planet roll length where contact starts (m). Sun mesh: the planet's tip (contact runs
    /// from the planet's tip to its root). Ring mesh: the ring's tip (planet root to tip).
    pub start_planet_roll_m: f64,
    /// Planet roll length where contact ends (m).
    pub end_planet_roll_m: f64,
    /// Length of the path of contact (m).
    pub path_length_m: f64,
    /// Planet roll length of the pitch point, r_bp tan α_w (m).
    pub pitch_point_planet_roll_m: f64,
    /// Transverse contact ratio ε = path length / base pitch.
    pub contact_ratio: f64,
}

/// Geometry of the stage derived from [`GearParams`] by [`StageGeometry::new`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageGeometry {
    /// The parameters this geometry was derived from.
    pub params: GearParams,
    /// Module m (m).
    pub module_m: f64,
    /// Reference pressure angle α (rad).
    pub pressure_angle_rad: f64,
    /// Face width b (m).
    pub face_width_m: f64,
    /// Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Sun profile shift actually used (solved or given).
    pub x_sun: f64,
    /// Operating centre distance a_w shared by both meshes (m).
    pub centre_distance_m: f64,
    /// Tip shortening coefficient k_y = (x_s + x_p) − y of the external mesh, which keeps the
    /// root clearances at c* m (applied to the sun and planet tips).
    pub tip_shortening_coefficient: f64,
    /// Extra reduction of the planet tip radius (m) so adjacent planets' tip circles keep
    /// `planet_gap_coefficient · m` between them (0 when not needed). With the default design
    /// the 86.4° gap of the assemblable angles needs it: the k_y-shortened tips would overlap.
    pub planet_tip_reduction_m: f64,
    /// Enlargement of the ring tip radius over `m (Z_r/2 − h_a* + x_r)` (m) so the ring's first
    /// contact is not below the planet's form circle (its tip would otherwise dig into the
    /// planet's trochoidal fillet: fillet interference at the internal mesh). 0 when not needed.
    pub ring_tip_enlargement_m: f64,
    /// Base pitch p_b = π m cos α (m), common to the three gears.
    pub base_pitch_m: f64,
    /// Sun.
    pub sun: GearGeometry,
    /// Planet (all planets are identical).
    pub planet: GearGeometry,
    /// Ring.
    pub ring: GearGeometry,
    /// External sun-planet mesh.
    pub sun_planet: MeshGeometry,
    /// Internal ring-planet mesh.
    pub ring_planet: MeshGeometry,
    /// Number of planets.
    pub n_planets: usize,
    /// Planet angles ψ_n (rad), carrier frame, sun's forward direction.
    pub planet_angles_rad: Vec<f64>,
    /// Whether the planet angles satisfy the assembly condition (Z_s + Z_r)(ψ_n − ψ_0)/2π ∈ ℤ.
    /// Explicit non-assemblable angles are accepted (an idealisation) but flagged here.
    pub assemblable: bool,
    /// Sun-planet mesh phases γ_sn = frac(Z_s (ψ_n − ψ_0)/2π), in mesh cycles:
    /// planet n's sun mesh lags planet 0's by γ_sn cycles.
    pub sun_mesh_phase: Vec<f64>,
    /// Ring-planet mesh phases γ_rn = frac(−Z_r (ψ_n − ψ_0)/2π), in mesh cycles. Equal to
    /// `sun_mesh_phase` exactly when the stage is assemblable.
    pub ring_mesh_phase: Vec<f64>,
    /// Smallest clearance between adjacent planets' tip circles (m); `None` for one planet.
    pub min_planet_tip_gap_m: Option<f64>,
}

/// The involute function inv α = tan α − α.
pub fn involute(alpha_rad: f64) -> f64 {
    alpha_rad.tan() - alpha_rad
}

/// The inverse of the involute function on [0, π/2): the α ≥ 0 with inv α = `value`.
/// `None` for a negative or non-finite value.
pub fn inverse_involute(value: f64) -> Option<f64> {
    if !value.is_finite() || value < 0.0 {
        return None;
    }
    if value == 0.0 {
        return Some(0.0);
    }
    // inv is increasing on [0, π/2); Newton from inv α ≈ α³/3, safeguarded by bisection.
    let (mut lo, mut hi) = (0.0_f64, FRAC_PI_2);
    let mut a = (3.0 * value).cbrt().min(1.4);
    for _ in 0..200 {
        let f = involute(a) - value;
        if f > 0.0 {
            hi = a;
        } else {
            lo = a;
        }
        let t = a.tan();
        let mut next = a - f / (t * t);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - a).abs() <= 4.0 * f64::EPSILON * a {
            return Some(next);
        }
        a = next;
    }
    Some(a)
}

/// Operating pressure angle of an external pair from the shift sum:
/// inv α_w = inv α + 2 tan α (x₁ + x₂)/(Z₁ + Z₂). `None` if no angle exists.
pub fn external_operating_pressure_angle(
    z1: usize,
    z2: usize,
    x_sum: f64,
    pressure_angle_rad: f64,
) -> Option<f64> {
    let zsum = (z1 + z2) as f64;
    inverse_involute(involute(pressure_angle_rad) + 2.0 * pressure_angle_rad.tan() * x_sum / zsum)
}

/// Operating pressure angle of an internal pair from the shift difference:
/// inv α_w = inv α + 2 tan α (x_ring − x_pinion)/(Z_ring − Z_pinion). `None` if no angle exists.
pub fn internal_operating_pressure_angle(
    z_ring: usize,
    z_pinion: usize,
    x_difference: f64,
    pressure_angle_rad: f64,
) -> Option<f64> {
    if z_ring <= z_pinion {
        return None;
    }
    let zdiff = (z_ring - z_pinion) as f64;
    inverse_involute(
        involute(pressure_angle_rad) + 2.0 * pressure_angle_rad.tan() * x_difference / zdiff,
    )
}

/// Operating centre distance m Z cos α / (2 cos α_w), with Z = Z₁ + Z₂ for an external pair
/// and Z_ring − Z_pinion for an internal one.
pub fn operating_centre_distance(
    module_m: f64,
    tooth_sum_or_difference: usize,
    pressure_angle_rad: f64,
    operating_angle_rad: f64,
) -> f64 {
    module_m * tooth_sum_or_difference as f64 * pressure_angle_rad.cos()
        / (2.0 * operating_angle_rad.cos())
}

/// Half tooth angle of an external gear at its base circle,
/// α₂ = π/(2Z) + 2x tan α/Z + inv α.
pub fn external_half_tooth_angle_base(teeth: usize, shift: f64, pressure_angle_rad: f64) -> f64 {
    let z = teeth as f64;
    PI / (2.0 * z) + 2.0 * shift * pressure_angle_rad.tan() / z + involute(pressure_angle_rad)
}

/// The ring's constant C_r = π/(2Z) − 2x tan α/Z − inv α: its tooth half-angle at radius r is
/// C_r + inv α_r (the tooth space is an external-tooth-like involute shape of half-angle
/// (π/2 + 2x tan α)/Z + inv α − inv α_r at radius r).
pub fn internal_half_tooth_angle_base(teeth: usize, shift: f64, pressure_angle_rad: f64) -> f64 {
    let z = teeth as f64;
    PI / (2.0 * z) - 2.0 * shift * pressure_angle_rad.tan() / z - involute(pressure_angle_rad)
}

/// Sainsot's θ_f for a rack-generated external gear (ROSS expression with the profile-shift
/// term): [π/2 + 2x tan α + 2 tan α (h_a* − ρ*) + 2ρ*/cos α]/Z, ρ* = c*/(1 − sin α).
pub fn fillet_half_angle(
    teeth: usize,
    shift: f64,
    pressure_angle_rad: f64,
    addendum_coefficient: f64,
    clearance_coefficient: f64,
) -> f64 {
    let (s, c, t) = (
        pressure_angle_rad.sin(),
        pressure_angle_rad.cos(),
        pressure_angle_rad.tan(),
    );
    let rho = clearance_coefficient / (1.0 - s);
    (FRAC_PI_2 + 2.0 * shift * t + 2.0 * t * (addendum_coefficient - rho) + 2.0 * rho / c)
        / teeth as f64
}

/// Roll length (from the base tangency point) of the lowest point of the involute generated by
/// a rack with addendum h_a* m: r sin α − (h_a* − x) m / sin α. Negative means undercut.
fn rack_form_roll(
    module_m: f64,
    teeth: usize,
    shift: f64,
    pressure_angle_rad: f64,
    addendum_coefficient: f64,
) -> f64 {
    let r = module_m * teeth as f64 / 2.0;
    r * pressure_angle_rad.sin()
        - (addendum_coefficient - shift) * module_m / pressure_angle_rad.sin()
}

/// Roll length of a point at `radius` on an involute of base radius `base`.
fn roll_length(radius: f64, base: f64) -> f64 {
    (radius * radius - base * base).max(0.0).sqrt()
}

/// Pressure angle at `radius` of an involute of base radius `base` (0 inside the base circle).
fn pressure_angle_at(radius: f64, base: f64) -> f64 {
    if radius <= base {
        0.0
    } else {
        (base / radius).acos()
    }
}

/// The fractional part in [0, 1), robust to values a rounding error below an integer.
fn frac(v: f64) -> f64 {
    let f = v - v.floor();
    if f > 1.0 - 1e-12 {
        0.0
    } else {
        f
    }
}

fn validate_scalars(p: &GearParams) -> Result<(), FieldError> {
    positive("module_m", p.module_m)?;
    if !(p.pressure_angle_deg.is_finite()
        && p.pressure_angle_deg > 0.0
        && p.pressure_angle_deg < 45.0)
    {
        return Err(FieldError::new(
            "pressure_angle_deg",
            format!("must lie in (0, 45) degrees, got {}", p.pressure_angle_deg),
        ));
    }
    positive("face_width_m", p.face_width_m)?;
    positive("addendum_coefficient", p.addendum_coefficient)?;
    if !(p.clearance_coefficient.is_finite() && p.clearance_coefficient >= 0.0) {
        return Err(FieldError::new(
            "clearance_coefficient",
            format!("must be finite and >= 0, got {}", p.clearance_coefficient),
        ));
    }
    if let Some(x) = p.x_sun {
        finite("x_sun", x)?;
    }
    finite("x_planet", p.x_planet)?;
    finite("x_ring", p.x_ring)?;
    if !(p.planet_gap_coefficient.is_finite() && p.planet_gap_coefficient >= 0.0) {
        return Err(FieldError::new(
            "planet_gap_coefficient",
            format!("must be finite and >= 0, got {}", p.planet_gap_coefficient),
        ));
    }
    positive("sun_bore_radius_m", p.sun_bore_radius_m)?;
    positive("planet_bore_radius_m", p.planet_bore_radius_m)?;
    positive("ring_outer_radius_m", p.ring_outer_radius_m)?;
    positive("youngs_modulus_pa", p.youngs_modulus_pa)?;
    if !(p.poisson_ratio.is_finite() && p.poisson_ratio > 0.0 && p.poisson_ratio < 0.5) {
        return Err(FieldError::new(
            "poisson_ratio",
            format!("must lie in (0, 0.5), got {}", p.poisson_ratio),
        ));
    }
    positive("density_kg_per_m3", p.density_kg_per_m3)?;
    if p.sun_teeth < MIN_TEETH {
        return Err(FieldError::new(
            "sun_teeth",
            format!("must be at least {MIN_TEETH}, got {}", p.sun_teeth),
        ));
    }
    if p.planet_teeth < MIN_TEETH {
        return Err(FieldError::new(
            "planet_teeth",
            format!("must be at least {MIN_TEETH}, got {}", p.planet_teeth),
        ));
    }
    if p.ring_teeth < p.planet_teeth + MIN_RING_PLANET_DIFFERENCE {
        return Err(FieldError::new(
            "ring_teeth",
            format!(
                "must exceed planet_teeth ({}) by at least {MIN_RING_PLANET_DIFFERENCE}, got {}",
                p.planet_teeth, p.ring_teeth
            ),
        ));
    }
    if p.n_planets == 0 {
        return Err(FieldError::new("n_planets", "must be at least 1"));
    }
    for (field, n) in [
        ("sun_teeth", p.sun_teeth),
        ("planet_teeth", p.planet_teeth),
        ("ring_teeth", p.ring_teeth),
    ] {
        if n > MAX_TEETH {
            return Err(FieldError::new(
                field,
                format!("at most {MAX_TEETH} teeth, got {n}"),
            ));
        }
    }
    if p.n_planets > MAX_PLANETS {
        return Err(FieldError::new(
            "n_planets",
            format!("at most {MAX_PLANETS} planets, got {}", p.n_planets),
        ));
    }
    Ok(())
}

/// Planet angles (rad): explicit or the assemblable set nearest to equal spacing.
fn resolve_planet_angles(p: &GearParams) -> Result<Vec<f64>, FieldError> {
    let n = p.n_planets;
    match &p.planet_angles_deg {
        Some(deg) => {
            if deg.len() != n {
                return Err(FieldError::new(
                    "planet_angles_deg",
                    format!("has {} angles but n_planets is {n}", deg.len()),
                ));
            }
            if let Some(bad) = deg.iter().find(|a| !a.is_finite()) {
                return Err(FieldError::new(
                    "planet_angles_deg",
                    format!("angles must be finite, got {bad}"),
                ));
            }
            Ok(deg.iter().map(|a| a.to_radians()).collect())
        }
        None => {
            let zsum = (p.sun_teeth + p.ring_teeth) as f64;
            if n as f64 > zsum {
                return Err(FieldError::new(
                    "n_planets",
                    format!("more planets ({n}) than assembly positions Z_s + Z_r"),
                ));
            }
            // k_n = round(n (Z_s + Z_r)/N): the assembly position nearest to equal spacing.
            Ok((0..n)
                .map(|i| {
                    let k = (i as f64 * zsum / n as f64).round();
                    TAU * k / zsum
                })
                .collect())
        }
    }
}

/// Smallest angular gap between adjacent planets (rad); `None` for one planet.
fn min_angular_gap(angles: &[f64]) -> Option<f64> {
    if angles.len() < 2 {
        return None;
    }
    let mut a: Vec<f64> = angles.iter().map(|x| x.rem_euclid(TAU)).collect();
    a.sort_by(f64::total_cmp);
    let mut gap = TAU - (a[a.len() - 1] - a[0]);
    for w in a.windows(2) {
        gap = gap.min(w[1] - w[0]);
    }
    Some(gap)
}

fn annulus(inner: f64, outer: f64, width: f64, density: f64) -> (f64, f64) {
    let mass = density * PI * (outer * outer - inner * inner) * width;
    (mass, 0.5 * mass * (outer * outer + inner * inner))
}

/// The parameters every step of [`StageGeometry::new`] reads, unpacked once.
#[derive(Debug, Clone, Copy)]
struct Basics {
    /// Module m (m).
    m: f64,
    /// Reference pressure angle α (rad).
    alpha: f64,
    zs: usize,
    zp: usize,
    zr: usize,
    /// Addendum coefficient h_a*.
    ha: f64,
    /// Clearance coefficient c*.
    cc: f64,
    xp: f64,
    xr: f64,
    /// Tolerance of the geometric inequality checks (m).
    tol: f64,
}

impl Basics {
    fn of(p: &GearParams) -> Basics {
        let m = p.module_m;
        Basics {
            m,
            alpha: p.pressure_angle_deg.to_radians(),
            zs: p.sun_teeth,
            zp: p.planet_teeth,
            zr: p.ring_teeth,
            ha: p.addendum_coefficient,
            cc: p.clearance_coefficient,
            xp: p.x_planet,
            xr: p.x_ring,
            tol: GEOMETRY_TOLERANCE_MODULES * m,
        }
    }

    /// Base radius r_b = m Z cos α / 2 (m).
    fn rb(&self, z: usize) -> f64 {
        self.m * z as f64 * self.alpha.cos() / 2.0
    }

    /// Reference pitch radius m Z / 2 (m).
    fn rref(&self, z: usize) -> f64 {
        self.m * z as f64 / 2.0
    }
}

/// The operating mesh both planets' meshes share.
#[derive(Debug, Clone, Copy)]
struct OperatingMesh {
    /// Ring-planet operating pressure angle α_wr (rad).
    alpha_wr: f64,
    /// Sun-planet operating pressure angle α_ws (rad).
    alpha_ws: f64,
    /// Shared operating centre distance a_w (m).
    aw: f64,
    /// Sun profile shift (solved or given).
    x_sun: f64,
    /// Tip shortening coefficient k_y = (x_s + x_p) − y.
    k_y: f64,
}

/// Profile shift: the ring mesh fixes the centre distance a_w (from
/// `inv α_w = inv α + 2 tan α Σx / ΣZ` of the internal mesh), and the sun's shift is the one
/// whose external mesh shares it (solved, or a given `x_sun` checked against it); with the
/// tip shortening k_y that keeps the root clearances at c* m.
fn operating_mesh(b: &Basics, p: &GearParams) -> Result<OperatingMesh, FieldError> {
    let Basics {
        m,
        alpha,
        zs,
        zp,
        zr,
        xp,
        xr,
        ..
    } = *b;
    // Ring mesh fixes the centre distance.
    let alpha_wr = internal_operating_pressure_angle(zr, zp, xr - xp, alpha).ok_or_else(|| {
        FieldError::new(
            "x_ring",
            format!(
                "x_ring − x_planet = {} leaves no operating pressure angle",
                xr - xp
            ),
        )
    })?;
    let aw = operating_centre_distance(m, zr - zp, alpha, alpha_wr);

    // The sun mesh must share it.
    let cos_ws = m * (zs + zp) as f64 * alpha.cos() / (2.0 * aw);
    if cos_ws.is_nan() || cos_ws >= 1.0 {
        return Err(FieldError::new(
            "x_ring",
            format!(
                "the ring-planet centre distance {aw:.6e} m is below the sun-planet base \
                 radius sum; the two meshes cannot share it"
            ),
        ));
    }
    let alpha_ws = cos_ws.acos();
    let x_sum_needed =
        (involute(alpha_ws) - involute(alpha)) * (zs + zp) as f64 / (2.0 * alpha.tan());
    let x_sun = match p.x_sun {
        None => x_sum_needed - xp,
        Some(xs) => {
            let a_given = external_operating_pressure_angle(zs, zp, xs + xp, alpha)
                .map(|aw_s| operating_centre_distance(m, zs + zp, alpha, aw_s));
            match a_given {
                Some(a) if (a - aw).abs() <= CENTRE_DISTANCE_TOLERANCE_MODULES * m => xs,
                _ => {
                    return Err(FieldError::new(
                        "x_sun",
                        format!(
                            "x_sun = {xs} does not give the ring mesh's centre distance \
                             {aw:.6e} m; the consistent value is {:.6}",
                            x_sum_needed - xp
                        ),
                    ))
                }
            }
        }
    };
    let x_sum = x_sun + xp;
    let y = aw / m - (zs + zp) as f64 / 2.0;
    let k_y = (x_sum - y).max(0.0);
    Ok(OperatingMesh {
        alpha_wr,
        alpha_ws,
        aw,
        x_sun,
        k_y,
    })
}

/// Undercut check: the rack's straight flank must reach the base circle of sun and planet.
/// Returns their form roll lengths (sun, planet), clamped at 0 (m).
fn form_rolls(b: &Basics, x_sun: f64) -> Result<(f64, f64), FieldError> {
    let Basics {
        m,
        alpha,
        zs,
        zp,
        ha,
        xp,
        tol,
        ..
    } = *b;
    let sun_form_roll = rack_form_roll(m, zs, x_sun, alpha, ha);
    if sun_form_roll < -tol {
        return Err(FieldError::new(
            "x_sun",
            format!(
                "the sun is undercut: x_sun = {x_sun:.4} < {:.4}",
                ha - zs as f64 * alpha.sin().powi(2) / 2.0
            ),
        ));
    }
    let planet_form_roll = rack_form_roll(m, zp, xp, alpha, ha);
    if planet_form_roll < -tol {
        return Err(FieldError::new(
            "x_planet",
            format!(
                "the planet is undercut: x_planet = {xp} < {:.4}",
                ha - zp as f64 * alpha.sin().powi(2) / 2.0
            ),
        ));
    }
    Ok((sun_form_roll.max(0.0), planet_form_roll.max(0.0)))
}

/// Base, root and (sun) tip radii of the three gears (m).
#[derive(Debug, Clone, Copy)]
struct Radii {
    rbs: f64,
    rbp: f64,
    rbr: f64,
    rfs: f64,
    rfp: f64,
    rfr: f64,
    /// Sun tip radius m (Z_s/2 + h_a* + x_s − k_y).
    ras: f64,
}

/// Base radii, root radii r_f = m (Z/2 ∓ h_a* ∓ c* + x) and the k_y-shortened sun tip, with
/// the check that the bores lie below the roots and the ring's outer radius above its root.
fn radii(b: &Basics, p: &GearParams, x_sun: f64, k_y: f64) -> Result<Radii, FieldError> {
    let Basics {
        m,
        zs,
        zp,
        zr,
        ha,
        cc,
        xp,
        xr,
        ..
    } = *b;
    let (rbs, rbp, rbr) = (b.rb(zs), b.rb(zp), b.rb(zr));
    let rfs = m * (zs as f64 / 2.0 - ha - cc + x_sun);
    let rfp = m * (zp as f64 / 2.0 - ha - cc + xp);
    let rfr = m * (zr as f64 / 2.0 + ha + cc + xr);
    let ras = m * (zs as f64 / 2.0 + ha + x_sun - k_y);

    if p.sun_bore_radius_m >= rfs {
        return Err(FieldError::new(
            "sun_bore_radius_m",
            format!(
                "{} m is not below the sun root radius {rfs:.6e} m",
                p.sun_bore_radius_m
            ),
        ));
    }
    if p.planet_bore_radius_m >= rfp {
        return Err(FieldError::new(
            "planet_bore_radius_m",
            format!(
                "{} m is not below the planet root radius {rfp:.6e} m",
                p.planet_bore_radius_m
            ),
        ));
    }
    if p.ring_outer_radius_m <= rfr {
        return Err(FieldError::new(
            "ring_outer_radius_m",
            format!(
                "{} m is not above the ring root radius {rfr:.6e} m",
                p.ring_outer_radius_m
            ),
        ));
    }
    Ok(Radii {
        rbs,
        rbp,
        rbr,
        rfs,
        rfp,
        rfr,
        ras,
    })
}

/// The planets' places and the planet tip they leave room for.
#[derive(Debug, Clone)]
struct PlanetLayout {
    /// Planet angles ψ_n (rad).
    angles_rad: Vec<f64>,
    /// Planet tip radius after both tip corrections (m).
    rap: f64,
    /// Reduction of the planet tip below its k_y-shortened value (m).
    tip_reduction_m: f64,
    /// Smallest clearance between adjacent planets' tip circles (m).
    min_tip_gap_m: Option<f64>,
}

/// Planet layout and the planet tip correction: the planet angles (given, or the assemblable
/// set nearest to equal spacing), and the k_y-shortened planet tip m (Z_p/2 + h_a* + x_p − k_y)
/// further shortened when adjacent planets' tip circles would come closer than
/// `planet_gap_coefficient · m` (centre spacing 2 a_w sin(gap/2)).
fn planet_layout(
    b: &Basics,
    p: &GearParams,
    aw: f64,
    k_y: f64,
) -> Result<PlanetLayout, FieldError> {
    let Basics { m, zp, ha, xp, .. } = *b;
    let planet_angles_rad = resolve_planet_angles(p)?;
    let angles_field = if p.planet_angles_deg.is_some() {
        "planet_angles_deg"
    } else {
        "n_planets"
    };
    let gap = min_angular_gap(&planet_angles_rad);
    if let Some(g) = gap {
        if g <= 1e-9 {
            return Err(FieldError::new(
                angles_field,
                "two planets share the same angle",
            ));
        }
    }
    let rap_nominal = m * (zp as f64 / 2.0 + ha + xp - k_y);
    let rap_limit = gap.map(|g| aw * (g / 2.0).sin() - 0.5 * p.planet_gap_coefficient * m);
    let rap = match rap_limit {
        Some(limit) if limit < rap_nominal => {
            if limit <= b.rref(zp) {
                return Err(FieldError::new(
                    angles_field,
                    format!(
                        "adjacent planets' tip circles overlap (centre spacing {:.6e} m, tip \
                         diameter {:.6e} m); shortening the tips to clear them would remove \
                         the planet addendum",
                        2.0 * aw * (gap.unwrap_or(0.0) / 2.0).sin(),
                        2.0 * rap_nominal
                    ),
                ));
            }
            limit
        }
        _ => rap_nominal,
    };
    Ok(PlanetLayout {
        angles_rad: planet_angles_rad,
        rap,
        tip_reduction_m: rap_nominal - rap,
        min_tip_gap_m: gap.map(|g| 2.0 * aw * (g / 2.0).sin() - 2.0 * rap),
    })
}

/// Ring tip correction: the nominal ring tip m (Z_r/2 − h_a* + x_r), enlarged so that the
/// ring's first contact is on the planet's involute (not below its form circle). Returns the
/// ring tip radius and its enlargement (m).
fn ring_tip(
    b: &Basics,
    mesh: &OperatingMesh,
    rbr: f64,
    planet_form_roll: f64,
) -> Result<(f64, f64), FieldError> {
    let rar_nominal = b.m * (b.zr as f64 / 2.0 - b.ha + b.xr);
    if rar_nominal <= rbr {
        return Err(FieldError::new(
            "x_ring",
            format!(
                "the ring tip circle {rar_nominal:.6e} m lies inside its base circle {rbr:.6e} m"
            ),
        ));
    }
    let g_r = mesh.aw * mesh.alpha_wr.sin();
    let rar_needed = (rbr * rbr + (g_r + planet_form_roll).powi(2)).sqrt();
    let rar = rar_nominal.max(rar_needed);
    Ok((rar, rar - rar_nominal))
}

/// Half tooth angles at the base circle and tooth thicknesses at the tip circles.
#[derive(Debug, Clone, Copy)]
struct Tips {
    alpha2_s: f64,
    alpha2_p: f64,
    /// The ring's C_r.
    cr: f64,
    sas: f64,
    sap: f64,
    sar: f64,
}

/// Pointed-tip check: the tip thickness s_a = 2 r_a (α₂ − inv α_a) of sun and planet and
/// 2 r_a (C_r + inv α_a) of the ring must be at least [`MIN_TIP_THICKNESS_MODULES`] modules.
fn tips(b: &Basics, x_sun: f64, r: &Radii, rap: f64, rar: f64) -> Result<Tips, FieldError> {
    let Basics {
        m,
        alpha,
        zs,
        zp,
        zr,
        xp,
        xr,
        ..
    } = *b;
    let alpha2_s = external_half_tooth_angle_base(zs, x_sun, alpha);
    let alpha2_p = external_half_tooth_angle_base(zp, xp, alpha);
    let cr = internal_half_tooth_angle_base(zr, xr, alpha);
    let sas = 2.0 * r.ras * (alpha2_s - involute(pressure_angle_at(r.ras, r.rbs)));
    let sap = 2.0 * rap * (alpha2_p - involute(pressure_angle_at(rap, r.rbp)));
    let sar = 2.0 * rar * (cr + involute(pressure_angle_at(rar, r.rbr)));
    let min_s = MIN_TIP_THICKNESS_MODULES * m;
    if sas < min_s {
        return Err(FieldError::new(
            "x_sun",
            format!(
                "pointed sun tip: thickness {:.3} m (modules) < {MIN_TIP_THICKNESS_MODULES}",
                sas / m
            ),
        ));
    }
    if sap < min_s {
        return Err(FieldError::new(
            "x_planet",
            format!(
                "pointed planet tip: thickness {:.3} m (modules) < {MIN_TIP_THICKNESS_MODULES}",
                sap / m
            ),
        ));
    }
    if sar < min_s {
        return Err(FieldError::new(
            "x_ring",
            format!(
                "pointed ring tip: thickness {:.3} m (modules) < {MIN_TIP_THICKNESS_MODULES}",
                sar / m
            ),
        ));
    }
    Ok(Tips {
        alpha2_s,
        alpha2_p,
        cr,
        sas,
        sap,
        sar,
    })
}

/// Base pitch p_b = π m cos α (m).
fn base_pitch(b: &Basics) -> f64 {
    PI * b.m * b.alpha.cos()
}

/// Sun mesh path of contact, from the planet's tip to the sun's tip along the line of action
/// a_w sin α_ws, with its contact ratio (path / p_b) and the check that neither tip reaches
/// below the mate's form circle (fillet interference).
fn sun_planet_path(
    b: &Basics,
    mesh: &OperatingMesh,
    r: &Radii,
    rap: f64,
    (sun_form_roll, planet_form_roll): (f64, f64),
) -> Result<MeshGeometry, FieldError> {
    let (aw, alpha_ws, zs, zp, tol) = (mesh.aw, mesh.alpha_ws, b.zs, b.zp, b.tol);
    let g_s = aw * alpha_ws.sin();
    let t_pa = roll_length(rap, r.rbp);
    let t_sa = roll_length(r.ras, r.rbs);
    let sp_start = t_pa;
    let sp_end = g_s - t_sa;
    if sp_end < planet_form_roll - tol {
        return Err(FieldError::new(
            "x_sun",
            "the sun tip reaches below the planet's form circle (fillet interference)",
        ));
    }
    if g_s - sp_start < sun_form_roll - tol {
        return Err(FieldError::new(
            "x_sun",
            "the planet tip reaches below the sun's form circle (fillet interference)",
        ));
    }
    let p_b = base_pitch(b);
    Ok(MeshGeometry {
        operating_pressure_angle_rad: alpha_ws,
        planet_operating_radius_m: aw * zp as f64 / (zs + zp) as f64,
        mate_operating_radius_m: aw * zs as f64 / (zs + zp) as f64,
        line_of_action_m: g_s,
        start_planet_roll_m: sp_start,
        end_planet_roll_m: sp_end,
        path_length_m: sp_start - sp_end,
        pitch_point_planet_roll_m: r.rbp * alpha_ws.tan(),
        contact_ratio: (sp_start - sp_end) / p_b,
    })
}

/// The ring's form radius, its root end approximated as r_f − c* m (m).
fn ring_form_radius(b: &Basics, r: &Radii) -> f64 {
    r.rfr - b.cc * b.m
}

/// Ring mesh path of contact, from the ring's tip to the planet's tip along the line of
/// action a_w sin α_wr, with its contact ratio (path / p_b) and the check that the planet tip
/// meets the ring within the ring's form radius.
fn ring_planet_path(
    b: &Basics,
    mesh: &OperatingMesh,
    r: &Radii,
    rap: f64,
    rar: f64,
) -> Result<MeshGeometry, FieldError> {
    let (aw, alpha_wr, zp, zr, tol) = (mesh.aw, mesh.alpha_wr, b.zp, b.zr, b.tol);
    let g_r = aw * alpha_wr.sin();
    let t_pa = roll_length(rap, r.rbp);
    let rp_start = roll_length(rar, r.rbr) - g_r;
    let rp_end = t_pa;
    let ring_form_radius = ring_form_radius(b, r);
    let ring_contact_radius = (r.rbr * r.rbr + (g_r + rp_end).powi(2)).sqrt();
    if ring_contact_radius > ring_form_radius + tol {
        return Err(FieldError::new(
            "x_ring",
            format!(
                "the planet tip contacts the ring at radius {ring_contact_radius:.6e} m, \
                 beyond the ring's form radius {ring_form_radius:.6e} m"
            ),
        ));
    }
    let p_b = base_pitch(b);
    Ok(MeshGeometry {
        operating_pressure_angle_rad: alpha_wr,
        planet_operating_radius_m: aw * zp as f64 / (zr - zp) as f64,
        mate_operating_radius_m: aw * zr as f64 / (zr - zp) as f64,
        line_of_action_m: g_r,
        start_planet_roll_m: rp_start,
        end_planet_roll_m: rp_end,
        path_length_m: rp_end - rp_start,
        pitch_point_planet_roll_m: r.rbp * alpha_wr.tan(),
        contact_ratio: (rp_end - rp_start) / p_b,
    })
}

/// Both meshes must have a contact ratio of at least 1; the error mentions the planet tip
/// reduction when there was one.
fn check_contact_ratios(
    sun_planet: &MeshGeometry,
    ring_planet: &MeshGeometry,
    planet_tip_reduction_m: f64,
) -> Result<(), FieldError> {
    for (name, mesh) in [("sun-planet", sun_planet), ("ring-planet", ring_planet)] {
        if mesh.contact_ratio.is_nan() || mesh.contact_ratio < 1.0 {
            let why = if planet_tip_reduction_m > 0.0 {
                format!(
                    " (the planet tips were shortened by {planet_tip_reduction_m:.3e} m to \
                     clear the adjacent planets)"
                )
            } else {
                String::new()
            };
            return Err(FieldError::new(
                "addendum_coefficient",
                format!(
                    "the {name} contact ratio {:.4} is below 1{why}",
                    mesh.contact_ratio
                ),
            ));
        }
    }
    Ok(())
}

/// Tip (trochoid) interference check of the internal mesh by
/// [`ring_trochoid_penetration`].
fn check_trochoid(
    b: &Basics,
    aw: f64,
    r: &Radii,
    (rap, rar): (f64, f64),
    planet_form_roll: f64,
    t: &Tips,
) -> Result<(), FieldError> {
    let rbp = r.rbp;
    let penetration = ring_trochoid_penetration(&TrochoidInput {
        zp: b.zp,
        zr: b.zr,
        aw,
        rbp,
        rbr: r.rbr,
        rap,
        rar,
        rfr: r.rfr,
        rfp: r.rfp,
        planet_form_radius: (rbp * rbp + planet_form_roll * planet_form_roll).sqrt(),
        alpha2_p: t.alpha2_p,
        cr: t.cr,
    });
    if penetration > b.tol.max(1e-6 * b.m) {
        return Err(FieldError::new(
            "ring_teeth",
            format!(
                "tip (trochoid) interference at the internal mesh: the teeth overlap by \
                 {penetration:.3e} m during engagement"
            ),
        ));
    }
    Ok(())
}

/// Mesh phases and assembly: γ_sn = frac(Z_s (ψ_n − ψ_0)/2π), γ_rn = frac(−Z_r (ψ_n − ψ_0)/2π)
/// in mesh cycles, and whether (Z_s + Z_r)(ψ_n − ψ_0)/2π is an integer for every planet.
fn mesh_phases(angles: &[f64], zs: usize, zr: usize) -> (Vec<f64>, Vec<f64>, bool) {
    let psi0 = angles[0];
    let cycles = |z: f64, psi: f64| z * (psi - psi0) / TAU;
    let sun_mesh_phase: Vec<f64> = angles
        .iter()
        .map(|&psi| frac(cycles(zs as f64, psi)))
        .collect();
    let ring_mesh_phase: Vec<f64> = angles
        .iter()
        .map(|&psi| frac(-cycles(zr as f64, psi)))
        .collect();
    let assemblable = angles.iter().all(|&psi| {
        let c = cycles((zs + zr) as f64, psi);
        (c - c.round()).abs() < 1e-6
    });
    (sun_mesh_phase, ring_mesh_phase, assemblable)
}

/// Everything [`gear_bodies`] needs of the earlier steps.
struct BodyInputs<'a> {
    x_sun: f64,
    radii: &'a Radii,
    rap: f64,
    rar: f64,
    form_rolls: (f64, f64),
    tips: &'a Tips,
}

/// Sun, planet and ring: their radii, tooth angles, Sainsot's fillet angle θ_f (sun and
/// planet), and the mass and polar inertia of the equivalent annular blank of face width b.
fn gear_bodies(b: &Basics, p: &GearParams, i: &BodyInputs) -> [GearGeometry; 3] {
    let Basics {
        alpha,
        zs,
        zp,
        zr,
        ha,
        cc,
        xp,
        xr,
        ..
    } = *b;
    let (x_sun, r, t) = (i.x_sun, i.radii, i.tips);
    let (sun_form_roll, planet_form_roll) = i.form_rolls;
    let (rbs, rbp) = (r.rbs, r.rbp);
    let rho = p.density_kg_per_m3;
    let width = p.face_width_m;
    let theta = |z, x| Some(fillet_half_angle(z, x, alpha, ha, cc));
    let gear = |z: usize,
                x: f64,
                ra: f64,
                rf: f64,
                form: f64,
                a2: f64,
                tip: f64,
                fillet: Option<f64>,
                inner: f64,
                outer: f64| {
        let (mass_kg, polar_inertia_kg_m2) = annulus(inner, outer, width, rho);
        GearGeometry {
            teeth: z,
            profile_shift: x,
            base_radius_m: b.rb(z),
            reference_radius_m: b.rref(z),
            tip_radius_m: ra,
            root_radius_m: rf,
            form_radius_m: form,
            half_tooth_angle_base_rad: a2,
            tip_thickness_m: tip,
            fillet_half_angle_rad: fillet,
            blank_inner_radius_m: inner,
            blank_outer_radius_m: outer,
            mass_kg,
            polar_inertia_kg_m2,
        }
    };
    let sun = gear(
        zs,
        x_sun,
        r.ras,
        r.rfs,
        (rbs * rbs + sun_form_roll * sun_form_roll).sqrt(),
        t.alpha2_s,
        t.sas,
        theta(zs, x_sun),
        p.sun_bore_radius_m,
        b.rref(zs),
    );
    let planet = gear(
        zp,
        xp,
        i.rap,
        r.rfp,
        (rbp * rbp + planet_form_roll * planet_form_roll).sqrt(),
        t.alpha2_p,
        t.sap,
        theta(zp, xp),
        p.planet_bore_radius_m,
        b.rref(zp),
    );
    let ring = gear(
        zr,
        xr,
        i.rar,
        r.rfr,
        ring_form_radius(b, r),
        t.cr,
        t.sar,
        None,
        b.rref(zr),
        p.ring_outer_radius_m,
    );
    [sun, planet, ring]
}

impl StageGeometry {
    /// Derives and validates the stage geometry. Every rejection names the field to change.
    /// The steps, in the order their checks run: the operating mesh and the sun's profile
    /// shift, undercut, radii and bores, planet layout and planet tip, ring tip, pointed tips,
    /// the two paths of contact and their contact ratios, trochoid interference, mesh phases,
    /// and the gear bodies.
    pub fn new(p: &GearParams) -> Result<StageGeometry, FieldError> {
        validate_scalars(p)?;
        let b = Basics::of(p);
        let mesh = operating_mesh(&b, p)?;
        let (x_sun, aw) = (mesh.x_sun, mesh.aw);
        let form = form_rolls(&b, x_sun)?;
        let radii = radii(&b, p, x_sun, mesh.k_y)?;
        let layout = planet_layout(&b, p, aw, mesh.k_y)?;
        let rap = layout.rap;
        let (rar, ring_tip_enlargement_m) = ring_tip(&b, &mesh, radii.rbr, form.1)?;
        let tips = tips(&b, x_sun, &radii, rap, rar)?;
        let sun_planet = sun_planet_path(&b, &mesh, &radii, rap, form)?;
        let ring_planet = ring_planet_path(&b, &mesh, &radii, rap, rar)?;
        check_contact_ratios(&sun_planet, &ring_planet, layout.tip_reduction_m)?;
        check_trochoid(&b, aw, &radii, (rap, rar), form.1, &tips)?;
        let (sun_mesh_phase, ring_mesh_phase, assemblable) =
            mesh_phases(&layout.angles_rad, b.zs, b.zr);
        let [sun, planet, ring] = gear_bodies(
            &b,
            p,
            &BodyInputs {
                x_sun,
                radii: &radii,
                rap,
                rar,
                form_rolls: form,
                tips: &tips,
            },
        );

        Ok(StageGeometry {
            params: p.clone(),
            module_m: b.m,
            pressure_angle_rad: b.alpha,
            face_width_m: p.face_width_m,
            youngs_modulus_pa: p.youngs_modulus_pa,
            poisson_ratio: p.poisson_ratio,
            x_sun,
            centre_distance_m: aw,
            tip_shortening_coefficient: mesh.k_y,
            planet_tip_reduction_m: layout.tip_reduction_m,
            ring_tip_enlargement_m,
            base_pitch_m: base_pitch(&b),
            sun,
            planet,
            ring,
            sun_planet,
            ring_planet,
            n_planets: p.n_planets,
            planet_angles_rad: layout.angles_rad,
            assemblable,
            sun_mesh_phase,
            ring_mesh_phase,
            min_planet_tip_gap_m: layout.min_tip_gap_m,
        })
    }

    /// Sun-planet operating centre distance recomputed from x_s + x_p (m): equals
    /// [`StageGeometry::centre_distance_m`] for a consistent stage.
    #[cfg(test)]
    pub fn sun_planet_centre_distance_m(&self) -> f64 {
        let (zs, zp) = (self.sun.teeth, self.planet.teeth);
        external_operating_pressure_angle(
            zs,
            zp,
            self.x_sun + self.planet.profile_shift,
            self.pressure_angle_rad,
        )
        .map_or(f64::NAN, |a| {
            operating_centre_distance(self.module_m, zs + zp, self.pressure_angle_rad, a)
        })
    }
}

/// Inputs of the internal-mesh tip interference sweep.
struct TrochoidInput {
    zp: usize,
    zr: usize,
    aw: f64,
    rbp: f64,
    rbr: f64,
    rap: f64,
    rar: f64,
    rfr: f64,
    rfp: f64,
    planet_form_radius: f64,
    alpha2_p: f64,
    cr: f64,
}

/// Largest overlap (m, ≤ 0 when clear) of planet and ring teeth while a planet tooth passes
/// through the ring, from the exact rigid kinematics (ring fixed frame, planet centre on the
/// circle a_w at angle β, planet turned by β(1 − Z_r/Z_p)). Checks the planet's tip corners
/// against the ring teeth and the ring's tip corners against the planet teeth, so it detects
/// tip (trochoid) interference as well as fillet interference. Zero-backlash reference: at
/// β = 0 planet tooth 0 points outwards into the ring space centred at angle 0.
fn ring_trochoid_penetration(g: &TrochoidInput) -> f64 {
    let (zp, zr) = (g.zp as f64, g.zr as f64);
    let planet_pitch = TAU / zp;
    let ring_pitch = TAU / zr;
    // Ring space half-angle at radius ρ: π/Z_r − (C_r + inv α_ρ).
    let ring_space_half = |rho: f64| PI / zr - (g.cr + involute(pressure_angle_at(rho, g.rbr)));
    // Planet tooth half-angle at radius ρ.
    let planet_half = |rho: f64| g.alpha2_p - involute(pressure_angle_at(rho, g.rbp));
    let psi_tip_p = planet_half(g.rap);
    let psi_tip_r = g.cr + involute(pressure_angle_at(g.rar, g.rbr));
    // Tooth 0 turns relative to the carrier by −(Z_r/Z_p)β: sweep it through ±90° of outwards.
    let beta_max = FRAC_PI_2 * zp / zr;
    let steps = 4000;
    let mut worst = f64::NEG_INFINITY;
    for i in 0..=steps {
        let beta = -beta_max + 2.0 * beta_max * i as f64 / steps as f64;
        let phi = beta * (1.0 - zr / zp);
        let (cx, cy) = (g.aw * beta.cos(), g.aw * beta.sin());
        // Planet tip corners in the ring frame.
        for sign in [-1.0, 1.0] {
            let a = phi + sign * psi_tip_p;
            let (x, y) = (cx + g.rap * a.cos(), cy + g.rap * a.sin());
            let rho = x.hypot(y);
            if rho <= g.rar {
                continue;
            }
            if rho >= g.rfr {
                worst = worst.max(rho - g.rfr);
                continue;
            }
            let ang = y.atan2(x);
            let d = (ang - (ang / ring_pitch).round() * ring_pitch).abs();
            worst = worst.max((d - ring_space_half(rho)) * rho);
        }
        // Ring tip corners (teeth near the mesh) in the planet frame.
        let i0 = (beta / ring_pitch).round();
        for di in -3..=3 {
            let centre = (i0 + di as f64 + 0.5) * ring_pitch;
            for sign in [-1.0, 1.0] {
                let a = centre + sign * psi_tip_r;
                let (dx, dy) = (g.rar * a.cos() - cx, g.rar * a.sin() - cy);
                let rho = dx.hypot(dy);
                if rho >= g.rap {
                    continue;
                }
                if rho <= g.rfp {
                    worst = worst.max(g.rfp - rho);
                    continue;
                }
                // Below the form circle the fillet is approximated by the radial continuation
                // of the tooth at the form circle.
                let half = planet_half(rho.max(g.planet_form_radius));
                let ang = dy.atan2(dx) - phi;
                let d = (ang - (ang / planet_pitch).round() * planet_pitch).abs();
                worst = worst.max((half - d) * rho);
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_geometry() -> StageGeometry {
        match StageGeometry::new(&GearParams::default()) {
            Ok(g) => g,
            Err(e) => panic!("default geometry rejected: {e}"),
        }
    }

    #[test]
    fn involute_round_trip() {
        for deg in [0.5, 5.0, 14.5, 20.0, 23.8, 30.0, 45.0, 60.0, 80.0] {
            let a = f64::to_radians(deg);
            let back = inverse_involute(involute(a)).unwrap_or(f64::NAN);
            assert!((back - a).abs() < 1e-13, "{deg}: {back} vs {a}");
        }
        assert_eq!(inverse_involute(0.0), Some(0.0));
        assert_eq!(inverse_involute(-1e-3), None);
        assert_eq!(inverse_involute(f64::NAN), None);
        assert!((involute(20f64.to_radians()) - 0.014_904_383_8).abs() < 1e-10);
    }

    /// The stage's sun-planet (13/24 teeth) and ring-planet (62/24) pairs at α = 20°: the
    /// operating pressure angle of each from its profile shifts (the involute-function
    /// relations of [`external_operating_pressure_angle`] and
    /// [`internal_operating_pressure_angle`]), and the centre distance it gives, for two
    /// designs of the stage: a common centre distance of 19 modules (the ring pair unshifted)
    /// and of 18.75 modules. The expected angles are those relations worked out apart from
    /// this code, rounded to 0.01°.
    #[test]
    fn operating_pressure_angles_and_centre_distances_from_profile_shifts() {
        let a = 20f64.to_radians();
        let m = 1.0;
        // a_w = 19 m: x_s + x_p = 0.547 → α_w ≈ 23.80°.
        let aw = external_operating_pressure_angle(13, 24, 0.547, a).unwrap_or(f64::NAN);
        assert!(
            (aw.to_degrees() - 23.80).abs() < 0.01,
            "{}",
            aw.to_degrees()
        );
        assert!((operating_centre_distance(m, 37, a, aw) - 19.0).abs() < 1e-3);
        // a_w = 18.75 m: Σx = 0.262 → 22.00°, x_r − x_p = −0.237 → 17.78°.
        let aw = external_operating_pressure_angle(13, 24, 0.262, a).unwrap_or(f64::NAN);
        assert!(
            (aw.to_degrees() - 22.00).abs() < 0.01,
            "{}",
            aw.to_degrees()
        );
        assert!((operating_centre_distance(m, 37, a, aw) - 18.75).abs() < 1e-3);
        let awr = internal_operating_pressure_angle(62, 24, -0.237, a).unwrap_or(f64::NAN);
        assert!(
            (awr.to_degrees() - 17.78).abs() < 0.01,
            "{}",
            awr.to_degrees()
        );
        assert!((operating_centre_distance(m, 38, a, awr) - 18.75).abs() < 2e-3);
        // Zero shift difference: standard internal centre distance.
        let awr = internal_operating_pressure_angle(62, 24, 0.0, a).unwrap_or(f64::NAN);
        assert!((awr - a).abs() < 1e-14);
    }

    #[test]
    fn default_stage_shares_one_centre_distance() {
        let g = default_geometry();
        assert!((g.centre_distance_m - 19.0 * 2.5e-3).abs() < 1e-12);
        assert!((g.sun_planet_centre_distance_m() - g.centre_distance_m).abs() < 1e-9);
        // x_s solved exactly (≈ 0.447), k_y ≈ 0.047.
        assert!((g.x_sun - 0.4468).abs() < 1e-3, "{}", g.x_sun);
        assert!((g.tip_shortening_coefficient - 0.0468).abs() < 1e-3);
        assert!(
            (g.sun_planet.operating_pressure_angle_rad.to_degrees() - 23.80).abs() < 0.01,
            "{}",
            g.sun_planet.operating_pressure_angle_rad.to_degrees()
        );
        // An explicit x_sun equal to the solution is accepted, a different one is not.
        let p = GearParams {
            x_sun: Some(g.x_sun),
            ..GearParams::default()
        };
        assert!(StageGeometry::new(&p).is_ok());
        let p = GearParams {
            x_sun: Some(0.3),
            ..GearParams::default()
        };
        assert_eq!(
            StageGeometry::new(&p)
                .err()
                .map(|e| e.path.to_string())
                .as_deref(),
            Some("x_sun")
        );
    }

    #[test]
    fn contact_ratios_match_the_standard_formula() {
        let g = default_geometry();
        let ra = |gg: &GearGeometry| roll_length(gg.tip_radius_m, gg.base_radius_m);
        let aw = g.centre_distance_m;
        let eps_sp = (ra(&g.sun) + ra(&g.planet)
            - aw * g.sun_planet.operating_pressure_angle_rad.sin())
            / g.base_pitch_m;
        let eps_rp = (ra(&g.planet) - ra(&g.ring)
            + aw * g.ring_planet.operating_pressure_angle_rad.sin())
            / g.base_pitch_m;
        assert!((g.sun_planet.contact_ratio - eps_sp).abs() < 1e-12);
        assert!((g.ring_planet.contact_ratio - eps_rp).abs() < 1e-12);
        assert!((g.base_pitch_m - PI * 2.5e-3 * 20f64.to_radians().cos()).abs() < 1e-15);
    }

    #[test]
    fn clearances_and_tip_corrections_of_the_default() {
        let g = default_geometry();
        let m = g.module_m;
        let c = 0.25 * m - 1e-12;
        let aw = g.centre_distance_m;
        assert!(aw - g.sun.tip_radius_m - g.planet.root_radius_m >= c);
        assert!(aw - g.planet.tip_radius_m - g.sun.root_radius_m >= c);
        assert!(g.ring.root_radius_m - aw - g.planet.tip_radius_m >= c);
        assert!(g.ring.tip_radius_m - aw - g.planet.root_radius_m >= c);
        // Adjacent planets keep c* m between their tip circles.
        let gap = g.min_planet_tip_gap_m.unwrap_or(f64::NAN);
        assert!(gap >= 0.25 * m - 1e-12, "{gap}");
        assert!(g.planet_tip_reduction_m > 0.0);
        // The ring's first contact sits exactly on the planet's form circle.
        let start_radius =
            (g.planet.base_radius_m.powi(2) + g.ring_planet.start_planet_roll_m.powi(2)).sqrt();
        assert!((start_radius - g.planet.form_radius_m).abs() < 1e-12);
        assert!(g.ring_tip_enlargement_m > 0.0);
        // Sainsot range of h_fi = r_f / r_int.
        for (gear, bore) in [(&g.sun, 0.007), (&g.planet, 0.010)] {
            let h = gear.root_radius_m / bore;
            assert!((1.4..=7.0).contains(&h), "{h}");
        }
        // Root circles below the base circles (the constant root segment applies).
        assert!(g.sun.root_radius_m < g.sun.base_radius_m);
        assert!(g.planet.root_radius_m < g.planet.base_radius_m);
    }

    #[test]
    fn assemblable_angles_nearest_to_equal_spacing() {
        let g = default_geometry();
        let deg: Vec<f64> = g.planet_angles_rad.iter().map(|a| a.to_degrees()).collect();
        for (got, want) in deg.iter().zip([0.0, 91.2, 182.4, 268.8]) {
            assert!((got - want).abs() < 1e-9, "{deg:?}");
        }
        assert!(g.assemblable);
        for (s, r) in g.sun_mesh_phase.iter().zip(&g.ring_mesh_phase) {
            assert!((s - r).abs() < 1e-9);
        }
        let want = [0.0, 0.2933, 0.5867, 0.7067];
        for (s, w) in g.sun_mesh_phase.iter().zip(want) {
            assert!((s - w).abs() < 1e-4, "{:?}", g.sun_mesh_phase);
        }
        // Idealised equal spacing: accepted, flagged, inconsistent phases.
        let p = GearParams {
            planet_angles_deg: Some(vec![0.0, 90.0, 180.0, 270.0]),
            ..GearParams::default()
        };
        let g = StageGeometry::new(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(!g.assemblable);
        assert!((g.ring_mesh_phase[1] - 0.5).abs() < 1e-9);
        assert!((g.sun_mesh_phase[1] - 0.25).abs() < 1e-9);
        assert_eq!(g.planet_tip_reduction_m, 0.0);
        // Equal spacing is assemblable when (Z_s + Z_r)/N is an integer.
        let p = GearParams {
            n_planets: 3,
            ..GearParams::default()
        };
        let g = StageGeometry::new(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(g.assemblable);
        assert!((g.planet_angles_rad[1].to_degrees() - 120.0).abs() < 1e-9);
    }

    #[test]
    fn masses_and_inertias() {
        let g = default_geometry();
        // Planet d = 60 mm, bore 20 mm: ≈ 0.49 kg, 2.5e-4 kg m².
        assert!(
            (g.planet.mass_kg - 0.4932).abs() < 1e-3,
            "{}",
            g.planet.mass_kg
        );
        assert!((g.planet.polar_inertia_kg_m2 - 2.466e-4).abs() < 2e-6);
        assert!((g.ring.mass_kg - 1.572).abs() < 5e-3, "{}", g.ring.mass_kg);
        let (m, i) = annulus(0.007, 0.01625, 0.025, 7850.0);
        assert_eq!((g.sun.mass_kg, g.sun.polar_inertia_kg_m2), (m, i));
    }

    #[test]
    fn internal_mesh_interference_checks() {
        let g = default_geometry();
        let input = TrochoidInput {
            zp: 24,
            zr: 62,
            aw: g.centre_distance_m,
            rbp: g.planet.base_radius_m,
            rbr: g.ring.base_radius_m,
            rap: g.planet.tip_radius_m,
            rar: g.ring.tip_radius_m,
            rfr: g.ring.root_radius_m,
            rfp: g.planet.root_radius_m,
            planet_form_radius: g.planet.form_radius_m,
            alpha2_p: g.planet.half_tooth_angle_base_rad,
            cr: g.ring.half_tooth_angle_base_rad,
        };
        // Zero backlash: the tip corners touch the mating flanks at the path ends (overlap ~0),
        // and nothing overlaps elsewhere.
        let pen = ring_trochoid_penetration(&input);
        assert!(pen <= 1e-9 * g.module_m, "{pen}");
        assert!(pen > -1e-3 * g.module_m, "{pen}");
        // A ring tooth 0.01 rad too thick (negative backlash) overlaps the planet teeth.
        let pen = ring_trochoid_penetration(&TrochoidInput {
            cr: input.cr + 0.01,
            ..input
        });
        assert!(pen > 1e-3 * g.module_m, "{pen}");
        // A planet tip reaching the ring root is caught.
        let pen = ring_trochoid_penetration(&TrochoidInput {
            rap: input.rfr - input.aw + 0.1 * g.module_m,
            ..input
        });
        assert!(pen > 1e-3 * g.module_m, "{pen}");
        // The nominal ring tip m(Z_r/2 − h_a* + x_r) would start contact below the planet's
        // form circle (fillet interference), which is why the tip is enlarged.
        let rar_nominal = g.ring.tip_radius_m - g.ring_tip_enlargement_m;
        let start = roll_length(rar_nominal, g.ring.base_radius_m) - g.ring_planet.line_of_action_m;
        let form = roll_length(g.planet.form_radius_m, g.planet.base_radius_m);
        assert!(start < form - 0.05 * g.module_m, "{start} {form}");
    }

    fn field_of(p: GearParams) -> Option<String> {
        StageGeometry::new(&p).err().map(|e| e.path.to_string())
    }

    #[test]
    fn invalid_fields_are_named() {
        let d = GearParams::default;
        let cases: Vec<(GearParams, &str)> = vec![
            (
                GearParams {
                    module_m: 0.0,
                    ..d()
                },
                "module_m",
            ),
            (
                GearParams {
                    module_m: f64::NAN,
                    ..d()
                },
                "module_m",
            ),
            (
                GearParams {
                    pressure_angle_deg: 0.0,
                    ..d()
                },
                "pressure_angle_deg",
            ),
            (
                GearParams {
                    face_width_m: -0.01,
                    ..d()
                },
                "face_width_m",
            ),
            (
                GearParams {
                    addendum_coefficient: 0.0,
                    ..d()
                },
                "addendum_coefficient",
            ),
            (
                GearParams {
                    clearance_coefficient: -0.1,
                    ..d()
                },
                "clearance_coefficient",
            ),
            (
                GearParams {
                    x_sun: Some(f64::INFINITY),
                    ..d()
                },
                "x_sun",
            ),
            (
                GearParams {
                    x_planet: f64::NAN,
                    ..d()
                },
                "x_planet",
            ),
            (
                GearParams {
                    x_ring: f64::NAN,
                    ..d()
                },
                "x_ring",
            ),
            (
                GearParams {
                    planet_gap_coefficient: -1.0,
                    ..d()
                },
                "planet_gap_coefficient",
            ),
            (
                GearParams {
                    sun_bore_radius_m: 0.0,
                    ..d()
                },
                "sun_bore_radius_m",
            ),
            (
                GearParams {
                    sun_bore_radius_m: 0.0143,
                    ..d()
                },
                "sun_bore_radius_m",
            ),
            (
                GearParams {
                    planet_bore_radius_m: 0.028,
                    ..d()
                },
                "planet_bore_radius_m",
            ),
            (
                GearParams {
                    ring_outer_radius_m: 0.08,
                    ..d()
                },
                "ring_outer_radius_m",
            ),
            (
                GearParams {
                    youngs_modulus_pa: 0.0,
                    ..d()
                },
                "youngs_modulus_pa",
            ),
            (
                GearParams {
                    poisson_ratio: 0.5,
                    ..d()
                },
                "poisson_ratio",
            ),
            (
                GearParams {
                    poisson_ratio: 0.0,
                    ..d()
                },
                "poisson_ratio",
            ),
            (
                GearParams {
                    density_kg_per_m3: -1.0,
                    ..d()
                },
                "density_kg_per_m3",
            ),
            (
                GearParams {
                    sun_teeth: 3,
                    ..d()
                },
                "sun_teeth",
            ),
            (
                GearParams {
                    planet_teeth: 2,
                    ..d()
                },
                "planet_teeth",
            ),
            (
                GearParams {
                    ring_teeth: 26,
                    ..d()
                },
                "ring_teeth",
            ),
            (
                GearParams {
                    n_planets: 0,
                    ..d()
                },
                "n_planets",
            ),
            // Six planets of this size cannot fit around the sun.
            (
                GearParams {
                    n_planets: 6,
                    ..d()
                },
                "n_planets",
            ),
            (
                GearParams {
                    planet_angles_deg: Some(vec![0.0, 90.0]),
                    ..d()
                },
                "planet_angles_deg",
            ),
            (
                GearParams {
                    planet_angles_deg: Some(vec![0.0, 60.0, 180.0, 270.0]),
                    ..d()
                },
                "planet_angles_deg",
            ),
            (
                GearParams {
                    planet_angles_deg: Some(vec![0.0, 0.0, 180.0, 270.0]),
                    ..d()
                },
                "planet_angles_deg",
            ),
            // Undercut planet (x_p below 1 − 24 sin²α / 2 ≈ −0.40).
            (
                GearParams {
                    x_planet: -0.6,
                    x_ring: -0.6,
                    ..d()
                },
                "x_planet",
            ),
            // Undercut sun: the ring mesh pulled in so x_s must be small.
            (
                GearParams {
                    x_planet: 0.1,
                    x_ring: -0.2,
                    ..d()
                },
                "x_sun",
            ),
            // Pointed sun tips.
            (
                GearParams {
                    x_planet: -0.3,
                    x_ring: -0.05,
                    ..d()
                },
                "x_sun",
            ),
            // The planet tip reaching into the sun's fillet (stub cutter, high form circle).
            (
                GearParams {
                    addendum_coefficient: 0.3,
                    ..d()
                },
                "x_sun",
            ),
            // Contact ratio below one (stub teeth).
            (
                GearParams {
                    addendum_coefficient: 0.6,
                    ..d()
                },
                "addendum_coefficient",
            ),
            // ... or planet tips shortened a lot to keep a large gap between the planets.
            (
                GearParams {
                    planet_gap_coefficient: 1.5,
                    ..d()
                },
                "addendum_coefficient",
            ),
        ];
        for (p, want) in cases {
            let got = field_of(p.clone());
            assert_eq!(got.as_deref(), Some(want), "{p:?}");
        }
    }

    #[test]
    fn serde_defaults_and_unknown_fields() {
        let p: GearParams = serde_json::from_str("{}").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p, GearParams::default());
        let p: GearParams =
            serde_json::from_str(r#"{"module_m": 0.003}"#).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.module_m, 0.003);
        assert!(serde_json::from_str::<GearParams>(r#"{"modulus": 1}"#).is_err());
    }
}
