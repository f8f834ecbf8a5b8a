//! Tooth root crack on a planet tooth and the stiffness of the cracked tooth.
//!
//! The paper's crack level is the effective crack length (the crack's extent projected on the
//! tooth width at the root) divided by the face width; the crack is non-uniform along the width
//! (its ref \[27\], Chen, Zhai, Shao, Wang & Sun 2016). Here:
//!
//! - Shape (Chen & Shao 2011, partial-width form): a straight crack from the root of the
//!   cantilever at angle ν to the tooth centre-line, depth q(z) = q₀ √(1 − z/W_c) for
//!   z < W_c = level · L and none beyond (or q₀ over all of W_c, `profile: uniform`);
//!   q₀ = `depth_ratio` · q_max with
//!   q_max = h_root / sin ν (the crack tip reaching the centre-line).
//! - Section (Tian 2004 / Wu 2008): a section of healthy half-thickness h ≥ h_q keeps
//!   h_q = h_root − q sin ν on its cracked side: A = (h + h_q) dz, I = (h + h_q)³ dz/12
//!   ([`CrackedSection`]); applied from the root, root-to-base segment included.
//! - Width (slice method, Chen, Zhai et al. 2016): the face width is cut into slices; slice i is
//!   a thin pair whose cracked tooth has the local depth q(z_i) at the slice centre; its
//!   bending + shear + axial stack (cracked planet tooth + healthy mate, both for width Δz) is in
//!   series, the slices act in parallel. Hertz and both fillet-foundation terms are taken for the
//!   full width, in series with the sliced part (the fillet is a property of the gear body, and
//!   the load-independent Hertz term does not see the crack).
//!
//! The section model is symmetric in the two flanks (the moment stays referred to the original
//! centre-line), so one cracked planet tooth weakens both its sun mesh and its ring mesh, at
//! their own engagement times (Liang, Zuo & Pandey 2014).
//!
//! The `fracture` model ([`CrackModel::Fracture`], [`super::crack_fracture`]) replaces the
//! section rule by the crack's local flexibility from fracture mechanics, with the same
//! depth profile and slices; it reaches past the centre-line (depth_ratio up to 1.8, the crack
//! tip at 90 % of the root thickness) and opens only under the sun mesh's load.

use serde::{Deserialize, Serialize};

use super::crack_fracture::{added_compliance_m_per_n, EdgeCrack, MAX_DEPTH_FRACTION};
use super::geometry::StageGeometry;
use super::tooth_compliance::{CrackedSection, ExternalTooth, Material, PreparedCrack};
use crate::field_error::FieldError;

/// A root crack on one planet tooth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToothCrack {
    /// Planet carrying the crack (0-based).
    pub planet: usize,
    /// Cracked tooth of that planet (0-based planet tooth index, numbering of
    /// [`super::mesh_stiffness`]).
    pub tooth: usize,
    /// Crack level 0..=1: cracked fraction of the face width, W_c / L (the paper's measure).
    pub level: f64,
    /// Crack depth at the cracked face relative to q_max = h_root / sin ν: in [0, 1) for
    /// the section model, [0, 1.8] for the fracture model (1 reaches the centre-line, 2
    /// would cut the root through). Default 0.5.
    pub depth_ratio: f64,
    /// ν, the crack's angle to the tooth centre-line (degrees, in (0, 90)). Default 45.
    pub angle_deg: f64,
    /// How the crack softens the tooth. Default `section`.
    pub model: CrackModel,
    /// How the depth varies over the cracked part of the width. Default `parabolic`.
    pub profile: CrackProfile,
}

/// The crack's depth along the cracked part of the face width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackProfile {
    /// q(z) = q₀ √(1 − z/W_c): deepest at the cracked face, none at the crack's end
    /// (Chen & Shao 2011).
    #[default]
    Parabolic,
    /// q(z) = q₀ over the whole cracked part: a crack whose front has crossed W_c at full
    /// depth (the through-width crack of Wu 2008 when level = 1).
    Uniform,
}

/// The cracked tooth's compliance model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackModel {
    /// Tian's cut section (A and I of the remaining section up to the crack's reach), as
    /// in the paper's refs \[8\], \[27\]; both meshes of the planet see it.
    #[default]
    Section,
    /// The edge crack's local flexibility from fracture mechanics
    /// ([`super::crack_fracture`]); open under the sun mesh's load, closed under the ring's.
    Fracture,
}

impl std::str::FromStr for CrackModel {
    type Err = String;

    /// The names of the scenario document (`section`, `fracture`), for the CLI's flags.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "section" => Ok(CrackModel::Section),
            "fracture" => Ok(CrackModel::Fracture),
            _ => Err(format!(
                "unknown crack model `{s}`; models: section, fracture"
            )),
        }
    }
}

impl std::str::FromStr for CrackProfile {
    type Err = String;

    /// The names of the scenario document (`parabolic`, `uniform`), for the CLI's flags.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "parabolic" => Ok(CrackProfile::Parabolic),
            "uniform" => Ok(CrackProfile::Uniform),
            _ => Err(format!(
                "unknown crack profile `{s}`; profiles: parabolic, uniform"
            )),
        }
    }
}

impl CrackModel {
    /// Whether the crack weakens the planet's ring mesh (the other flank's load).
    pub fn acts_in_ring_mesh(self) -> bool {
        self == CrackModel::Section
    }
}

impl Default for ToothCrack {
    fn default() -> Self {
        ToothCrack {
            planet: 0,
            tooth: 0,
            level: 0.0,
            depth_ratio: 0.5,
            angle_deg: 45.0,
            model: CrackModel::Section,
            profile: CrackProfile::Parabolic,
        }
    }
}

/// How the crack depth varies along the face width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum DepthProfile {
    /// Chen & Shao partial-width crack: q(z) = q₀ √(1 − z/W_c) for z < W_c, W_c = fraction · L.
    Parabolic {
        /// W_c / L, the crack level.
        cracked_fraction: f64,
    },
    /// Depth q₀ for z < W_c = fraction · L, none beyond (fraction 1: Wu 2008's
    /// through-width crack).
    Uniform {
        /// W_c / L, the crack level.
        cracked_fraction: f64,
    },
}

impl DepthProfile {
    /// q(z)/q₀ at z/L = `z_over_width` ∈ [0, 1].
    pub fn relative_depth(&self, z_over_width: f64) -> f64 {
        match *self {
            DepthProfile::Parabolic { cracked_fraction } => {
                if cracked_fraction <= 0.0 || z_over_width >= cracked_fraction {
                    0.0
                } else {
                    (1.0 - z_over_width / cracked_fraction).max(0.0).sqrt()
                }
            }
            DepthProfile::Uniform { cracked_fraction } => {
                if z_over_width < cracked_fraction {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// A crack resolved on a given tooth: depth at the cracked face, angle, profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrackShape {
    /// q₀, depth at the cracked face (m).
    pub depth_m: f64,
    /// ν (rad).
    pub angle_rad: f64,
    /// Depth along the width.
    pub profile: DepthProfile,
    /// The compliance model.
    pub model: CrackModel,
}

impl CrackShape {
    /// The remaining half-thickness h_q = h_root − q sin ν at z/L (`None`: no crack there).
    pub fn section_at(&self, tooth: &ExternalTooth, z_over_width: f64) -> Option<CrackedSection> {
        let q = self.depth_m * self.profile.relative_depth(z_over_width);
        (q > 0.0).then(|| CrackedSection {
            remaining_half_thickness_m: tooth.root_half_thickness_m() - q * self.angle_rad.sin(),
        })
    }

    /// The crack's depth normal to the centre-line over the root thickness, a/W =
    /// q sin ν / (2 h_root), at z/L (`None`: no crack there).
    pub fn depth_fraction_at(&self, tooth: &ExternalTooth, z_over_width: f64) -> Option<f64> {
        let q = self.depth_m * self.profile.relative_depth(z_over_width);
        (q > 0.0).then(|| q * self.angle_rad.sin() / (2.0 * tooth.root_half_thickness_m()))
    }

    /// This slice's crack as its model resolves it (`None`: no crack there).
    fn slice_at(&self, tooth: &ExternalTooth, z_over_width: f64) -> Option<SliceCrack> {
        match self.model {
            CrackModel::Section => self
                .section_at(tooth, z_over_width)
                .map(|s| SliceCrack::Section(tooth.prepare_crack(s))),
            CrackModel::Fracture => self
                .depth_fraction_at(tooth, z_over_width)
                .map(|a| SliceCrack::Fracture(EdgeCrack::new(a))),
        }
    }
}

impl ToothCrack {
    /// Checks the ranges: level ∈ [0, 1], depth_ratio ∈ [0, 1) (section) or [0, 1.8]
    /// (fracture), angle_deg ∈ (0, 90).
    pub fn validate(&self) -> Result<(), FieldError> {
        if !(self.level.is_finite() && (0.0..=1.0).contains(&self.level)) {
            return Err(FieldError::new(
                "level",
                format!("must lie in [0, 1], got {}", self.level),
            ));
        }
        let d = self.depth_ratio;
        // depth_ratio 2 would put the tip on the far flank: a/W = depth_ratio / 2.
        let (below_max, range, why) = match self.model {
            CrackModel::Section => (
                d < 1.0,
                "[0, 1)",
                "the section model ends at the centre-line",
            ),
            CrackModel::Fracture => (
                d <= 2.0 * MAX_DEPTH_FRACTION,
                "[0, 1.8]",
                "the fracture model leaves 10 % of the root",
            ),
        };
        if !(d.is_finite() && d >= 0.0 && below_max) {
            return Err(FieldError::new(
                "depth_ratio",
                format!("must lie in {range} ({why}), got {}", self.depth_ratio),
            ));
        }
        if !(self.angle_deg.is_finite() && self.angle_deg > 0.0 && self.angle_deg < 90.0) {
            return Err(FieldError::new(
                "angle_deg",
                format!("must lie in (0, 90) degrees, got {}", self.angle_deg),
            ));
        }
        Ok(())
    }

    /// [`ToothCrack::validate`] plus the planet and tooth indices against the stage.
    pub fn validate_for(&self, geometry: &StageGeometry) -> Result<(), FieldError> {
        self.validate()?;
        if self.planet >= geometry.n_planets {
            return Err(FieldError::new(
                "planet",
                format!(
                    "planet {} does not exist (the stage has {})",
                    self.planet, geometry.n_planets
                ),
            ));
        }
        if self.tooth >= geometry.planet.teeth {
            return Err(FieldError::new(
                "tooth",
                format!(
                    "tooth {} does not exist (planets have {} teeth)",
                    self.tooth, geometry.planet.teeth
                ),
            ));
        }
        Ok(())
    }

    /// Whether the crack changes anything (level > 0 and depth > 0).
    pub fn is_effective(&self) -> bool {
        self.level > 0.0 && self.depth_ratio > 0.0
    }

    /// q_max = h_root / sin ν on this tooth (m).
    pub fn max_depth_m(&self, tooth: &ExternalTooth) -> f64 {
        tooth.root_half_thickness_m() / self.angle_deg.to_radians().sin()
    }

    /// The crack resolved on `tooth` with its width profile.
    pub fn shape(&self, tooth: &ExternalTooth) -> CrackShape {
        let cracked_fraction = self.level;
        CrackShape {
            depth_m: self.depth_ratio * self.max_depth_m(tooth),
            angle_rad: self.angle_deg.to_radians(),
            profile: match self.profile {
                CrackProfile::Parabolic => DepthProfile::Parabolic { cracked_fraction },
                CrackProfile::Uniform => DepthProfile::Uniform { cracked_fraction },
            },
            model: self.model,
        }
    }
}

/// Effective bending + shear + axial compliance (m/N) of a pair whose `tooth` carries `crack`,
/// by the slice method: Σ over `slices` slices of 1/(c_tooth,i + c_mate,i), inverted, where
/// slice i (width Δz = L/slices) uses the local depth at its centre and c_mate,i =
/// `mate_beam_compliance_m_per_n` · slices (the mate's full-width beam compliance scaled to
/// Δz: compliance goes as 1/width). Add the Hertz and fillet terms (full width) in series.
/// `None` if the contact is not on the tooth's involute or `slices` is 0.
pub fn sliced_beam_compliance_m_per_n(
    tooth: &ExternalTooth,
    material: &Material,
    width_m: f64,
    contact_pressure_angle_rad: f64,
    mate_beam_compliance_m_per_n: f64,
    crack: &SlicedCrack,
) -> Option<f64> {
    let slices = crack.slices.len();
    if slices == 0 {
        return None;
    }
    let dz = width_m / slices as f64;
    let mate = mate_beam_compliance_m_per_n * slices as f64;
    let healthy = tooth
        .beam_compliance_closed_form(material, dz, contact_pressure_angle_rad)?
        .beam_m_per_n();
    let mut stiffness = 0.0;
    for slice in &crack.slices {
        let c = match slice {
            Some(SliceCrack::Section(prepared)) => {
                healthy
                    + tooth
                        .crack_added_compliance(material, dz, contact_pressure_angle_rad, prepared)?
                        .beam_m_per_n()
            }
            Some(SliceCrack::Fracture(edge)) => {
                healthy
                    + added_compliance_m_per_n(
                        tooth,
                        material,
                        dz,
                        contact_pressure_angle_rad,
                        edge,
                    )?
            }
            None => healthy,
        };
        stiffness += 1.0 / (c + mate);
    }
    Some(1.0 / stiffness)
}

/// A crack cut into slices along the face width, each slice's crack resolved on the tooth
/// once (see [`PreparedCrack`], [`EdgeCrack`]), for every contact point of a mesh table.
#[derive(Debug, Clone, PartialEq)]
pub struct SlicedCrack {
    /// Per slice (centre at z/L = (i + ½)/n): its crack, or none.
    pub slices: Vec<Option<SliceCrack>>,
}

/// One slice's crack, as its model resolves it.
#[derive(Debug, Clone, PartialEq)]
pub enum SliceCrack {
    /// The cut section (section model).
    Section(PreparedCrack),
    /// The edge crack (fracture model).
    Fracture(EdgeCrack),
}

impl SlicedCrack {
    /// Slices `shape` on `tooth` into `slices` slices.
    pub fn new(tooth: &ExternalTooth, shape: &CrackShape, slices: usize) -> SlicedCrack {
        SlicedCrack {
            slices: (0..slices)
                .map(|i| {
                    let z = (i as f64 + 0.5) / slices as f64;
                    shape.slice_at(tooth, z)
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::geometry::GearParams;
    use super::*;

    fn planet_tooth() -> (StageGeometry, ExternalTooth) {
        let g = StageGeometry::new(&GearParams::default()).unwrap_or_else(|e| panic!("{e}"));
        let Some(t) = ExternalTooth::from_gear(&g.planet) else {
            panic!("planet is external")
        };
        (g, t)
    }

    const STEEL: Material = Material {
        youngs_modulus_pa: 206e9,
        poisson_ratio: 0.3,
    };

    #[test]
    fn validation_names_the_field() {
        let (g, _) = planet_tooth();
        let d = ToothCrack::default;
        let cases = [
            (ToothCrack { level: -0.1, ..d() }, "level"),
            (ToothCrack { level: 1.5, ..d() }, "level"),
            (
                ToothCrack {
                    level: f64::NAN,
                    ..d()
                },
                "level",
            ),
            (
                ToothCrack {
                    depth_ratio: 1.0,
                    ..d()
                },
                "depth_ratio",
            ),
            (
                ToothCrack {
                    depth_ratio: -0.2,
                    ..d()
                },
                "depth_ratio",
            ),
            (
                ToothCrack {
                    angle_deg: 0.0,
                    ..d()
                },
                "angle_deg",
            ),
            (
                ToothCrack {
                    angle_deg: 90.0,
                    ..d()
                },
                "angle_deg",
            ),
            (ToothCrack { planet: 4, ..d() }, "planet"),
            (ToothCrack { tooth: 24, ..d() }, "tooth"),
            (
                ToothCrack {
                    depth_ratio: 1.81,
                    model: CrackModel::Fracture,
                    ..d()
                },
                "depth_ratio",
            ),
        ];
        for (c, field) in cases {
            assert_eq!(
                c.validate_for(&g)
                    .err()
                    .map(|e| e.path.to_string())
                    .as_deref(),
                Some(field),
                "{c:?}"
            );
        }
        assert!(ToothCrack {
            level: 1.0,
            depth_ratio: 0.0,
            ..d()
        }
        .validate_for(&g)
        .is_ok());
        let c: ToothCrack =
            serde_json::from_str(r#"{"level": 0.25}"#).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((c.depth_ratio, c.angle_deg, c.level), (0.5, 45.0, 0.25));
        assert!(serde_json::from_str::<ToothCrack>(r#"{"lvl": 0.25}"#).is_err());
    }

    #[test]
    fn the_fracture_model_reaches_past_the_centre_line() {
        let (g, t) = planet_tooth();
        let deep = ToothCrack {
            level: 0.75,
            depth_ratio: 1.8,
            model: CrackModel::Fracture,
            ..ToothCrack::default()
        };
        assert!(deep.validate_for(&g).is_ok());
        // a/W at the cracked face is depth_ratio / 2 (q_max puts the tip on the centre-line).
        let a = deep.shape(&t).depth_fraction_at(&t, 0.0).unwrap();
        assert!((a - 0.9).abs() < 1e-12, "{a}");
        let msg = ToothCrack {
            depth_ratio: 1.0,
            ..ToothCrack::default()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(msg.contains("centre-line"), "{msg}");
        // The uniform profile keeps the face depth over the cracked width, none beyond.
        let u = CrackProfile::Uniform;
        let shape = ToothCrack { profile: u, ..deep }.shape(&t);
        assert_eq!(shape.profile.relative_depth(0.7), 1.0);
        assert_eq!(shape.profile.relative_depth(0.76), 0.0);
    }

    #[test]
    fn parabolic_profile() {
        let p = DepthProfile::Parabolic {
            cracked_fraction: 0.5,
        };
        assert_eq!(p.relative_depth(0.0), 1.0);
        assert!((p.relative_depth(0.25) - 0.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(p.relative_depth(0.5), 0.0);
        assert_eq!(p.relative_depth(0.9), 0.0);
        let none = DepthProfile::Parabolic {
            cracked_fraction: 0.0,
        };
        assert_eq!(none.relative_depth(0.0), 0.0);
    }

    fn sliced(t: &ExternalTooth, crack: &ToothCrack, slices: usize) -> f64 {
        let sliced = SlicedCrack::new(t, &crack.shape(t), slices);
        sliced_beam_compliance_m_per_n(t, &STEEL, 0.025, 0.35, 1e-10, &sliced).unwrap_or(f64::NAN)
    }

    #[test]
    fn compliance_grows_with_level_and_depth() {
        let (_, t) = planet_tooth();
        let base = ToothCrack::default();
        let healthy = sliced(
            &t,
            &ToothCrack {
                level: 0.0,
                ..base.clone()
            },
            40,
        );
        let mut last = healthy;
        for level in [0.1, 0.25, 0.5, 0.75, 1.0] {
            let c = sliced(
                &t,
                &ToothCrack {
                    level,
                    ..base.clone()
                },
                40,
            );
            assert!(c > last, "level {level}");
            last = c;
        }
        let mut last = healthy;
        for depth_ratio in [0.1, 0.25, 0.5, 0.75, 0.9] {
            let c = sliced(
                &t,
                &ToothCrack {
                    level: 0.5,
                    depth_ratio,
                    ..base.clone()
                },
                40,
            );
            assert!(c > last, "depth {depth_ratio}");
            last = c;
        }
    }

    #[test]
    fn slices_converge() {
        let (_, t) = planet_tooth();
        let crack = ToothCrack {
            level: 0.5,
            ..ToothCrack::default()
        };
        let healthy = sliced(&t, &ToothCrack::default(), 1);
        let inc = |n| sliced(&t, &crack, n) - healthy;
        let (c40, c400) = (inc(40), inc(400));
        // 40 slices carry the crack's added compliance to within 1 % of 400 slices.
        assert!(((c40 - c400) / c400).abs() < 0.01, "{c40} {c400}");
    }

    #[test]
    fn uniform_slices_equal_the_through_width_section() {
        let (_, t) = planet_tooth();
        let mate = 2.5e-10;
        for ratio in [0.25, 0.5, 0.75] {
            let shape = CrackShape {
                depth_m: ratio * t.root_half_thickness_m() / 45f64.to_radians().sin(),
                angle_rad: 45f64.to_radians(),
                profile: DepthProfile::Uniform {
                    cracked_fraction: 1.0,
                },
                model: CrackModel::Section,
            };
            let sliced = SlicedCrack::new(&t, &shape, 40);
            let s = sliced_beam_compliance_m_per_n(&t, &STEEL, 0.025, 0.35, mate, &sliced)
                .unwrap_or(f64::NAN);
            let whole = t
                .beam_compliance_numerical(&STEEL, 0.025, 0.35, shape.section_at(&t, 0.0))
                .map_or(f64::NAN, |c| c.beam_m_per_n())
                + mate;
            assert!(((s - whole) / whole).abs() < 1e-12, "{s} {whole}");
        }
    }
}
