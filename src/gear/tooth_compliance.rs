//! Tooth compliances of the potential energy method: the terms of the paper's eq 6,
//! K_j = (1/K_h + 1/K_f + Σ_{i=1,2} (1/K_bi + 1/K_si + 1/K_ai))⁻¹.
//!
//! - Hertz, bending, axial compression: Yang & Lin 1987; shear: Tian 2004 (as quoted by
//!   Wu, Zuo & Parey 2008 and Chen & Shao 2011), load-independent Hertz term
//!   1/k_h = 4(1 − ν²)/(π E L), counted once per pair.
//! - Root circle below the base circle (Z = 13 and Z = 24 here): a constant-section segment of
//!   half-thickness h_b = r_b sin α₂ from the root to the base circle. Its shear and
//!   axial terms carry the 1/r_b factor that the van Eyk code omits (dimensional bug there).
//! - Fillet foundation: Sainsot, Velex & Duverger 2004 (coefficient table). Their
//!   fit covers h_fi = r_f/r_int ∈ [1.4, 7] and θ_f ∈ [0.01, 0.12] rad; the 13-tooth sun
//!   (θ_f ≈ 0.24 rad with its profile shift) and, marginally, the 24-tooth planet (0.121) are
//!   extrapolations. See [`ExternalTooth::sainsot_in_range`].
//! - Internal (ring) tooth: the general section form 1/k_b = ∫ M²/(E I) dy,
//!   1/k_s = ∫ 1.2 cos²α₁/(G A) dy, 1/k_a = ∫ sin²α₁/(E A) dy with I = (2/3) h³ L, A = 2hL,
//!   G = E/(2(1 + ν)), integrated over the real internal involute section from the contact to
//!   the root circle. Its fillet-foundation term is neglected: Sainsot's fit is for external
//!   gear bodies around a bore and does not apply to a ring; the ring's root region is a wide
//!   tooth root on a rim held by the housing. This makes the ring side somewhat too stiff; a rim
//!   model (Chen & Shao 2013) would be the refinement.
//!
//! Geometry of a section is parameterised by τ = tan α_r (the roll angle of the involute point,
//! α_r its pressure angle), which keeps every integrand smooth down to the base circle.
//! Integrals use 16-point Gauss-Legendre (`GL_ORDER`) on each smooth piece (split at the
//! crack's reach), accurate to far better than 1e-6 relative (checked in the tests against
//! doubled panels).

use std::f64::consts::PI;
use std::sync::OnceLock;

use serde::Serialize;

use super::geometry::GearGeometry;

/// Gauss-Legendre order used on every smooth piece. 16 points integrate the sections'
/// smooth integrands to the 1e-10 the convergence tests ask of 1 against 4 panels (32 gave
/// the same digits at twice the cost of the cracked mesh tables).
const GL_ORDER: usize = 16;

/// Elastic constants of the gear material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
}

impl Material {
    /// Shear modulus G = E / (2(1 + ν)) (Pa).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Compliances (m/N) of one tooth for a unit force along the line of action.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Compliance {
    /// Bending, 1/k_b.
    pub bending_m_per_n: f64,
    /// Shear, 1/k_s.
    pub shear_m_per_n: f64,
    /// Axial compression, 1/k_a.
    pub axial_m_per_n: f64,
    /// Fillet foundation, 1/k_f (0 where not modelled: the ring).
    pub fillet_m_per_n: f64,
}

impl Compliance {
    /// Bending + shear + axial (the cantilever part).
    pub fn beam_m_per_n(&self) -> f64 {
        self.bending_m_per_n + self.shear_m_per_n + self.axial_m_per_n
    }

    /// All four terms.
    pub fn total_m_per_n(&self) -> f64 {
        self.beam_m_per_n() + self.fillet_m_per_n
    }

    /// The same terms as stiffnesses (a zero compliance gives `None`: axial at α₁ = 0, or the
    /// ring's unmodelled fillet).
    pub fn stiffness(&self) -> ComponentStiffness {
        let k = |c: f64| if c > 0.0 { Some(1.0 / c) } else { None };
        ComponentStiffness {
            bending_n_per_m: k(self.bending_m_per_n),
            shear_n_per_m: k(self.shear_m_per_n),
            axial_n_per_m: k(self.axial_m_per_n),
            fillet_n_per_m: k(self.fillet_m_per_n),
        }
    }
}

/// Component stiffnesses (N/m) of one tooth; `None` where the compliance is zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComponentStiffness {
    /// k_b.
    pub bending_n_per_m: Option<f64>,
    /// k_s.
    pub shear_n_per_m: Option<f64>,
    /// k_a.
    pub axial_n_per_m: Option<f64>,
    /// k_f.
    pub fillet_n_per_m: Option<f64>,
}

/// Hertzian contact compliance of a pair, 1/k_h = 4(1 − ν²)/(π E L) (Yang & Lin 1987),
/// identical materials. Counted once per pair.
pub fn hertz_compliance_m_per_n(material: &Material, width_m: f64) -> f64 {
    4.0 * (1.0 - material.poisson_ratio * material.poisson_ratio)
        / (PI * material.youngs_modulus_pa * width_m)
}

/// A root crack's effect on the sections of a tooth (Tian 2004 / Wu 2008 / Chen & Shao 2011
/// straight-crack model): every section whose healthy half-thickness h is at
/// least h_q keeps only h_q on its cracked side, so A = (h + h_q) L and I = (h + h_q)³ L/12;
/// thinner sections are healthy (see `cracked_side` for the bulge just above the base
/// circle). The crack starts at the root of the cantilever, so it also applies to the
/// root-to-base segment. The bending moment stays referred to the original centre-line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrackedSection {
    /// h_q = h_root − q sin ν (m), the half-thickness left on the cracked side.
    pub remaining_half_thickness_m: f64,
}

/// A cracked section resolved on its tooth once, for any contact point: where along the tooth
/// (roll parameter τ) the sections stop being thicker than the root (τ_b) and than the
/// remaining half-thickness (τ_q). For a contact at τ_c the integration pieces end at
/// min(τ_b, τ_c) and min(τ_q, τ_c), because {h ≥ h_q} is one interval starting at the root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedCrack {
    /// The section.
    pub section: CrackedSection,
    /// Reach of h ≥ h_root over the whole tooth.
    pub tau_root: f64,
    /// Reach of h ≥ h_q over the whole tooth.
    pub tau_crack: f64,
    /// What the crack adds below τ_crack, as moments independent of the contact:
    /// ∫ yʲ (1/t_c³ − 1/t_h³) dy for j = 0, 1, 2 and ∫ (1/t_c − 1/t_h) dy over [τ₀, τ_crack]
    /// plus the root-to-base segment (t_c cracked, t_h = 2h healthy total thickness). With
    /// the bending arm A − c₁ y of a contact, the added bending sum is A² K₀ − 2 A c₁ K₁ + c₁² K₂.
    moments: [f64; 4],
    /// The same moments over [τ₀, τ_root] only (the bulge above the base circle).
    moments_bulge: [f64; 4],
    /// Root segment: (y_f, y_b, 1/t_c³ − 1/t_h³, 1/t_c − 1/t_h), when the tooth has one.
    root: Option<[f64; 4]>,
}

impl PreparedCrack {
    /// The added integrand at τ: [w₃, y w₃, y² w₃, w₁] with w₃ = (1/t_c³ − 1/t_h³) dy/dτ,
    /// w₁ = (1/t_c − 1/t_h) dy/dτ.
    fn added(&self, tooth: &ExternalTooth, tau: f64) -> [f64; 4] {
        let h_root = tooth.root_half_thickness_m();
        let h_q = self.section.remaining_half_thickness_m.min(h_root);
        let sec = tooth.section(tau);
        let tc = sec.h + cracked_side(sec.h, h_root, h_q);
        let th = 2.0 * sec.h;
        let w3 = (1.0 / tc.powi(3) - 1.0 / th.powi(3)) * sec.dy;
        [
            w3,
            sec.y * w3,
            sec.y * sec.y * w3,
            (1.0 / tc - 1.0 / th) * sec.dy,
        ]
    }

    /// The added moments from τ₀ up to a contact at τ_c: precomputed when the contact lies
    /// above the cracked zone, else the precomputed bulge plus one panel to τ_c.
    fn moments_to(&self, tooth: &ExternalTooth, tau_c: f64) -> [f64; 4] {
        if tau_c >= self.tau_crack {
            return self.moments;
        }
        let f = |t: f64| self.added(tooth, t);
        if tau_c >= self.tau_root {
            let mut m = integrate_moments(self.tau_root, tau_c, &f);
            for (x, b) in m.iter_mut().zip(self.moments_bulge) {
                *x += b;
            }
            m
        } else {
            integrate_moments(tooth.tau_start(), tau_c, &f)
        }
    }
}

/// One external involute tooth (sun or planet) as a non-uniform cantilever on its base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExternalTooth {
    /// Tooth count Z.
    pub teeth: usize,
    /// Base radius r_b (m).
    pub base_radius_m: f64,
    /// Root radius r_f (m).
    pub root_radius_m: f64,
    /// α₂, half tooth angle at the base circle (rad).
    pub half_angle_base_rad: f64,
    /// Sainsot's θ_f (rad).
    pub fillet_half_angle_rad: f64,
    /// Bore radius r_int (m), Sainsot's h_fi = r_f/r_int.
    pub bore_radius_m: f64,
}

/// One internal involute tooth (ring).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InternalTooth {
    /// Tooth count Z.
    pub teeth: usize,
    /// Base radius r_b (m).
    pub base_radius_m: f64,
    /// Root radius r_f (m), the outer end of the tooth.
    pub root_radius_m: f64,
    /// C_r: the tooth half-angle at radius r is C_r + inv α_r (rad).
    pub half_angle_base_rad: f64,
}

/// A tooth section at roll parameter τ: height along the centre-line from the gear centre,
/// half-thickness, and dy/dτ.
#[derive(Debug, Clone, Copy)]
struct Section {
    y: f64,
    h: f64,
    dy: f64,
}

/// The three beam integrands for a given section (without 1/E, 1/L factors gathered later).
#[derive(Debug, Clone, Copy, Default)]
struct BeamSums {
    bending: f64,
    shear: f64,
    axial: f64,
}

impl std::ops::AddAssign for BeamSums {
    fn add_assign(&mut self, o: Self) {
        self.bending += o.bending;
        self.shear += o.shear;
        self.axial += o.axial;
    }
}

/// Nodes and weights of Gauss-Legendre on [−1, 1], computed once (Newton on P_n).
pub(crate) fn gauss_legendre() -> &'static ([f64; GL_ORDER], [f64; GL_ORDER]) {
    static NODES: OnceLock<([f64; GL_ORDER], [f64; GL_ORDER])> = OnceLock::new();
    NODES.get_or_init(|| {
        let n = GL_ORDER;
        let mut x = [0.0; GL_ORDER];
        let mut w = [0.0; GL_ORDER];
        for i in 0..n.div_ceil(2) {
            let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                // Legendre recurrence for P_n(z) and its derivative.
                let (mut p0, mut p1) = (1.0, 0.0);
                for j in 1..=n {
                    let p2 = p1;
                    p1 = p0;
                    p0 = ((2 * j - 1) as f64 * z * p1 - (j - 1) as f64 * p2) / j as f64;
                }
                dp = n as f64 * (z * p0 - p1) / (z * z - 1.0);
                let dz = p0 / dp;
                z -= dz;
                if dz.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = -z;
            x[n - 1 - i] = z;
            let wi = 2.0 / ((1.0 - z * z) * dp * dp);
            w[i] = wi;
            w[n - 1 - i] = wi;
        }
        (x, w)
    })
}

/// ∫_a^b f with `panels` equal Gauss-Legendre panels.
fn integrate(a: f64, b: f64, panels: usize, mut f: impl FnMut(f64) -> BeamSums) -> BeamSums {
    let (x, w) = gauss_legendre();
    let mut acc = BeamSums::default();
    if b <= a || panels == 0 {
        return acc;
    }
    let step = (b - a) / panels as f64;
    for p in 0..panels {
        let lo = a + step * p as f64;
        let half = 0.5 * step;
        let mid = lo + half;
        for (xi, wi) in x.iter().zip(w.iter()) {
            let v = f(mid + half * xi);
            acc.bending += wi * half * v.bending;
            acc.shear += wi * half * v.shear;
            acc.axial += wi * half * v.axial;
        }
    }
    acc
}

/// ∫_a^b of four integrands at once on one Gauss-Legendre panel.
fn integrate_moments(a: f64, b: f64, f: &dyn Fn(f64) -> [f64; 4]) -> [f64; 4] {
    let (x, w) = gauss_legendre();
    let mut acc = [0.0; 4];
    if b <= a {
        return acc;
    }
    let half = 0.5 * (b - a);
    let mid = a + half;
    for (xi, wi) in x.iter().zip(w.iter()) {
        let v = f(mid + half * xi);
        for (s, vi) in acc.iter_mut().zip(v) {
            *s += wi * half * vi;
        }
    }
    acc
}

/// Converts the raw sums (∫ M² dy / h_tot³, ∫ dy / h_tot, same) into compliances:
/// I = h_tot³ L/12, A = h_tot L.
fn beam_compliance(raw: BeamSums, alpha1: f64, material: &Material, width_m: f64) -> Compliance {
    let e = material.youngs_modulus_pa;
    let g = material.shear_modulus_pa();
    Compliance {
        bending_m_per_n: 12.0 * raw.bending / (e * width_m),
        shear_m_per_n: 1.2 * alpha1.cos().powi(2) * raw.shear / (g * width_m),
        axial_m_per_n: alpha1.sin().powi(2) * raw.axial / (e * width_m),
        fillet_m_per_n: 0.0,
    }
}

/// ∫ M(y)² dy over [y0, y1] for M linear in y with slope `slope`: (M(y1)³ − M(y0)³)/(3 slope).
fn integral_of_square_linear(m0: f64, m1: f64, y0: f64, y1: f64) -> f64 {
    let slope = (m1 - m0) / (y1 - y0);
    if slope.abs() < 1e-300 {
        m0 * m0 * (y1 - y0)
    } else {
        (m1.powi(3) - m0.powi(3)) / (3.0 * slope)
    }
}

/// Half-thickness kept on the cracked side of a section of healthy half-thickness `h`, for a
/// crack leaving `h_q` at the root (healthy half-thickness `h_root`): h_q where
/// h_q ≤ h ≤ h_root (Tian's rule: the section is cut at the crack), h itself where h < h_q,
/// and h − (h_root − h_q) on the slight bulge just above the base circle where the involute
/// tooth is up to ~0.2 % thicker than at the root. That last piece keeps the model continuous:
/// a vanishing crack gives back the healthy tooth.
fn cracked_side(h: f64, h_root: f64, h_q: f64) -> f64 {
    if h >= h_root {
        h - (h_root - h_q)
    } else if h >= h_q {
        h_q
    } else {
        h
    }
}

/// Sainsot's coefficients X* = A/θ_f² + B h_fi² + C h_fi/θ_f + D/θ_f + E h_fi + F for
/// L*, M*, P*, Q* (Sainsot, Velex & Duverger 2004).
fn sainsot_coefficients(h_fi: f64, theta_f: f64) -> [f64; 4] {
    const TABLE: [[f64; 6]; 4] = [
        [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
        [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
        [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
        [
            -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
        ],
    ];
    let t = theta_f;
    TABLE.map(|[a, b, c, d, e, f]| {
        a / (t * t) + b * h_fi * h_fi + c * h_fi / t + d / t + e * h_fi + f
    })
}

impl ExternalTooth {
    /// The tooth of an external gear of the stage (sun or planet). `None` for the ring.
    pub fn from_gear(gear: &GearGeometry) -> Option<ExternalTooth> {
        Some(ExternalTooth {
            teeth: gear.teeth,
            base_radius_m: gear.base_radius_m,
            root_radius_m: gear.root_radius_m,
            half_angle_base_rad: gear.half_tooth_angle_base_rad,
            fillet_half_angle_rad: gear.fillet_half_angle_rad?,
            bore_radius_m: gear.blank_inner_radius_m,
        })
    }

    /// Whether the root circle lies below the base circle (constant root segment present).
    pub fn has_root_segment(&self) -> bool {
        self.root_radius_m < self.base_radius_m
    }

    /// Roll parameter τ where the cantilever's involute part begins: 0 (base circle) when the
    /// root is below the base circle, else at the root circle.
    fn tau_start(&self) -> f64 {
        if self.has_root_segment() {
            0.0
        } else {
            ((self.root_radius_m / self.base_radius_m).powi(2) - 1.0)
                .max(0.0)
                .sqrt()
        }
    }

    /// Half-thickness at the root of the cantilever (m): h_b = r_b sin α₂ when the root is below
    /// the base circle, else the involute half-thickness at the root circle. The crack starts
    /// here; q_max = h_root / sin ν.
    pub fn root_half_thickness_m(&self) -> f64 {
        self.section(self.tau_start()).h
    }

    /// Section at roll parameter τ: r = r_b √(1+τ²), half-angle ψ = α₂ − (τ − atan τ),
    /// y = r cos ψ, h = r sin ψ, dy/dτ = r_b τ cos(α₂ − τ).
    fn section(&self, tau: f64) -> Section {
        let rb = self.base_radius_m;
        let a2 = self.half_angle_base_rad;
        let r = rb * (1.0 + tau * tau).sqrt();
        let psi = a2 - (tau - tau.atan());
        let (s, c) = psi.sin_cos();
        Section {
            y: r * c,
            h: r * s,
            dy: rb * tau * (a2 - tau).cos(),
        }
    }

    /// Roll parameter τ_c = tan α_k of a contact, `None` if the point is not on this tooth's
    /// involute (below its start or not finite).
    fn contact_tau(&self, contact_pressure_angle_rad: f64) -> Option<f64> {
        let tau = contact_pressure_angle_rad.tan();
        (tau.is_finite() && contact_pressure_angle_rad >= 0.0 && tau >= self.tau_start() - 1e-12)
            .then_some(tau.max(self.tau_start()))
    }

    /// Full compliance of the healthy tooth (closed-form beam terms + Sainsot fillet) for a
    /// contact of pressure angle α_k on it. `None` if the contact is not on the involute.
    pub fn compliance(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
    ) -> Option<Compliance> {
        let mut c =
            self.beam_compliance_closed_form(material, width_m, contact_pressure_angle_rad)?;
        c.fillet_m_per_n =
            self.fillet_compliance_m_per_n(material, width_m, contact_pressure_angle_rad)?;
        Some(c)
    }

    /// Bending, shear and axial compliances in Tian's closed form, integrated over
    /// α ∈ [−α₁, α₂ − τ_start], plus the constant root segment when r_f < r_b. Fillet = 0.
    pub fn beam_compliance_closed_form(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
    ) -> Option<Compliance> {
        let tau_c = self.contact_tau(contact_pressure_angle_rad)?;
        let a2 = self.half_angle_base_rad;
        let a1 = tau_c - a2;
        let (e, nu, l) = (material.youngs_modulus_pa, material.poisson_ratio, width_m);
        let (s1, c1) = a1.sin_cos();
        let raw = integrate(-a1, a2 - self.tau_start(), 1, |a| {
            let (sa, ca) = a.sin_cos();
            let d = a2 - a;
            let den = sa + d * ca;
            let num = 1.0 + c1 * (d * sa - ca);
            BeamSums {
                bending: 3.0 * num * num * d * ca / (2.0 * e * l * den.powi(3)),
                shear: 1.2 * (1.0 + nu) * d * ca * c1 * c1 / (e * l * den),
                axial: d * ca * s1 * s1 / (2.0 * e * l * den),
            }
        });
        let mut c = Compliance {
            bending_m_per_n: raw.bending,
            shear_m_per_n: raw.shear,
            axial_m_per_n: raw.axial,
            fillet_m_per_n: 0.0,
        };
        if self.has_root_segment() {
            let rb = self.base_radius_m;
            let rf = self.root_radius_m;
            let a3 = (rb * a2.sin() / rf).asin();
            let d1 = rb * a2.cos() - rf * a3.cos();
            let sin2 = a2.sin();
            c.bending_m_per_n += ((1.0 - rf / rb * c1 * a3.cos()).powi(3)
                - (1.0 - c1 * a2.cos()).powi(3))
                / (2.0 * e * l * c1 * sin2.powi(3));
            c.shear_m_per_n += 1.2 * (1.0 + nu) * c1 * c1 * d1 / (e * l * rb * sin2);
            c.axial_m_per_n += s1 * s1 * d1 / (2.0 * e * l * rb * sin2);
        }
        Some(c)
    }

    /// Bending, shear and axial compliances in the general section form (M²/EI, 1.2/GA, 1/EA
    /// over the real involute section), optionally with a cracked section. Fillet = 0.
    /// Without a crack this equals [`ExternalTooth::beam_compliance_closed_form`].
    #[cfg(test)]
    pub fn beam_compliance_numerical(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
        crack: Option<CrackedSection>,
    ) -> Option<Compliance> {
        let prepared = crack.map(|c| self.prepare_crack(c));
        self.beam_compliance_numerical_panels(
            material,
            width_m,
            contact_pressure_angle_rad,
            prepared.as_ref(),
            1,
        )
    }

    /// As [`ExternalTooth::beam_compliance_numerical`] with the crack prepared beforehand
    /// ([`ExternalTooth::prepare_crack`]): the healthy closed form plus
    /// [`ExternalTooth::crack_added_compliance`].
    #[cfg(test)]
    pub fn beam_compliance_prepared(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
        crack: Option<&PreparedCrack>,
    ) -> Option<Compliance> {
        let mut comp =
            self.beam_compliance_closed_form(material, width_m, contact_pressure_angle_rad)?;
        if let Some(c) = crack {
            let added =
                self.crack_added_compliance(material, width_m, contact_pressure_angle_rad, c)?;
            comp.bending_m_per_n += added.bending_m_per_n;
            comp.shear_m_per_n += added.shear_m_per_n;
            comp.axial_m_per_n += added.axial_m_per_n;
        }
        Some(comp)
    }

    /// What a crack adds to the beam compliances (bending, shear, axial) for a contact: the
    /// cracked integrand differs from the healthy one only below min(τ_c, τ_crack), and there
    /// the bending sum is A² K₀ − 2 A c₁ K₁ + c₁² K₂ with contact-independent moments K (see
    /// [`PreparedCrack`]): precomputed for contacts above the cracked zone, one quadrature
    /// panel otherwise. The slices of a mesh table share the healthy part.
    pub fn crack_added_compliance(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
        crack: &PreparedCrack,
    ) -> Option<Compliance> {
        let tau_c = self.contact_tau(contact_pressure_angle_rad)?;
        let a1 = tau_c - self.half_angle_base_rad;
        let (s1, c1) = a1.sin_cos();
        let contact = self.section(tau_c);
        let big_a = c1 * contact.y - contact.h * s1;
        let [k0, k1, k2, l] = crack.moments_to(self, tau_c);
        let mut bending = big_a * big_a * k0 - 2.0 * big_a * c1 * k1 + c1 * c1 * k2;
        let mut shear = l;
        if let Some([yf, yb, w3, w1]) = crack.root {
            let arm = |y: f64| big_a - c1 * y;
            bending += integral_of_square_linear(arm(yf), arm(yb), yf, yb) * w3;
            shear += (yb - yf) * w1;
        }
        Some(beam_compliance(
            BeamSums {
                bending,
                shear,
                axial: shear,
            },
            a1,
            material,
            width_m,
        ))
    }

    /// The root section's load for a unit normal force at a contact of pressure angle α_k:
    /// the bending moment arm cos α₁ (y_c − y_root) − h_c sin α₁ (m) about the section where
    /// the cantilever starts (the root circle, or the base circle when the root is above it)
    /// and the compression sin α₁. `None` if the contact is not on the involute.
    pub fn root_moment_arm(&self, contact_pressure_angle_rad: f64) -> Option<(f64, f64)> {
        let tau_c = self.contact_tau(contact_pressure_angle_rad)?;
        let (s1, c1) = (tau_c - self.half_angle_base_rad).sin_cos();
        let contact = self.section(tau_c);
        Some((
            c1 * (contact.y - self.cantilever_root_y()) - contact.h * s1,
            s1,
        ))
    }

    /// y (along the centre-line, from the gear centre) where the cantilever starts: the root
    /// circle's chord √(r_f² − h_b²) when the root is below the base circle (the start of the
    /// root-to-base segment of half-thickness h_b), else the involute's start.
    fn cantilever_root_y(&self) -> f64 {
        if self.has_root_segment() {
            let hb = self.base_radius_m * self.half_angle_base_rad.sin();
            (self.root_radius_m.powi(2) - hb * hb).max(0.0).sqrt()
        } else {
            self.section(self.tau_start()).y
        }
    }

    /// Resolves a cracked section on this tooth: its reaches over the whole involute, up to
    /// the pointed tip (where h = 0 < h_q), found once.
    pub fn prepare_crack(&self, section: CrackedSection) -> PreparedCrack {
        let tau0 = self.tau_start();
        // Pointed tip: ψ = α₂ − (τ − atan τ) = 0, by Newton from above the root.
        let a2 = self.half_angle_base_rad;
        let mut tau = (3.0 * a2).cbrt().max(tau0 + 1e-6);
        for _ in 0..60 {
            let f = tau - tau.atan() - a2;
            let df = tau * tau / (1.0 + tau * tau);
            let next = tau - f / df.max(1e-12);
            if (next - tau).abs() <= 1e-15 * tau.abs() {
                tau = next;
                break;
            }
            tau = next.max(tau0);
        }
        let h_root = self.root_half_thickness_m();
        let h_q = section.remaining_half_thickness_m.min(h_root);
        let tau_root = self.crack_reach(h_root, tau0, tau);
        let tau_crack = self.crack_reach(h_q, tau0, tau);
        let root = self.has_root_segment().then(|| {
            let hb = self.base_radius_m * self.half_angle_base_rad.sin();
            let yb = self.section(0.0).y;
            let yf = self.cantilever_root_y();
            let tc = hb + cracked_side(hb, h_root, h_q);
            let th = 2.0 * hb;
            [
                yf,
                yb,
                1.0 / tc.powi(3) - 1.0 / th.powi(3),
                1.0 / tc - 1.0 / th,
            ]
        });
        let mut prepared = PreparedCrack {
            section,
            tau_root,
            tau_crack,
            moments: [0.0; 4],
            moments_bulge: [0.0; 4],
            root,
        };
        // The added integrands below τ_crack (above it the cracked side keeps h: no change),
        // in the two smooth pieces either side of the bulge's end.
        let f = |t: f64| prepared.added(self, t);
        let bulge = integrate_moments(tau0, tau_root, &f);
        let zone = integrate_moments(tau_root, tau_crack, &f);
        prepared.moments_bulge = bulge;
        prepared.moments = [0, 1, 2, 3].map(|k| bulge[k] + zone[k]);
        prepared
    }

    #[cfg(test)]
    fn beam_compliance_numerical_panels(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
        crack: Option<&PreparedCrack>,
        panels: usize,
    ) -> Option<Compliance> {
        let tau_c = self.contact_tau(contact_pressure_angle_rad)?;
        let tau0 = self.tau_start();
        let a1 = tau_c - self.half_angle_base_rad;
        let (s1, c1) = a1.sin_cos();
        let contact = self.section(tau_c);
        let arm = |y: f64| c1 * (contact.y - y) - contact.h * s1;
        let h_root = self.root_half_thickness_m();
        let h_q = crack.map(|c| c.section.remaining_half_thickness_m.min(h_root));
        let total_thickness = |h: f64| match h_q {
            Some(q) => h + cracked_side(h, h_root, q),
            None => 2.0 * h,
        };
        let sums = |tau: f64| {
            let s = self.section(tau);
            let t = total_thickness(s.h);
            let mm = arm(s.y);
            BeamSums {
                bending: mm * mm / t.powi(3) * s.dy,
                shear: s.dy / t,
                axial: s.dy / t,
            }
        };
        // Smooth pieces: [τ0, τ_b] (h ≥ h_root, the slight bulge above the base circle),
        // [τ_b, τ*] (h_q ≤ h < h_root), [τ*, τ_c] (healthy).
        let (tau_b, tau_q) = match crack {
            Some(c) => (c.tau_root.min(tau_c), c.tau_crack.min(tau_c)),
            None => (tau_c, tau_c),
        };
        let mut raw = integrate(tau0, tau_b, panels, sums);
        raw += integrate(tau_b, tau_q, panels, sums);
        raw += integrate(tau_q, tau_c, panels, sums);
        if self.has_root_segment() {
            let hb = self.base_radius_m * self.half_angle_base_rad.sin();
            let yb = self.section(0.0).y;
            let yf = self.cantilever_root_y();
            let t = total_thickness(hb);
            raw += BeamSums {
                bending: integral_of_square_linear(arm(yf), arm(yb), yf, yb) / t.powi(3),
                shear: (yb - yf) / t,
                axial: (yb - yf) / t,
            };
        }
        Some(beam_compliance(raw, a1, material, width_m))
    }

    /// The τ up to which sections are at least h_q thick (bisection; h rises slightly above the
    /// base circle then falls, so {h ≥ h_q} is one interval starting at `tau0`).
    fn crack_reach(&self, h_q: f64, tau0: f64, tau_c: f64) -> f64 {
        if self.section(tau_c).h >= h_q {
            return tau_c;
        }
        if self.section(tau0).h < h_q {
            return tau0;
        }
        let (mut lo, mut hi) = (tau0, tau_c);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.section(mid).h >= h_q {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 * hi.abs().max(1e-3) {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// Sainsot's h_fi = r_f / r_int.
    pub fn sainsot_h_fi(&self) -> f64 {
        self.root_radius_m / self.bore_radius_m
    }

    /// Whether h_fi and θ_f lie inside the range of Sainsot's fit (h_fi 1.4–7, θ_f 0.01–0.12).
    pub fn sainsot_in_range(&self) -> bool {
        (1.4..=7.0).contains(&self.sainsot_h_fi())
            && (0.01..=0.12).contains(&self.fillet_half_angle_rad)
    }

    /// Fillet-foundation compliance (Sainsot 2004):
    /// 1/k_f = cos²α₁/(E L) {L*(u_f/S_f)² + M*(u_f/S_f) + P*(1 + Q* tan²α₁)},
    /// u_f = y_c − h_c tan α₁ − r_f (where the load line crosses the centre-line, from the root
    /// circle), S_f = 2 r_f θ_f. `None` if the contact is not on the involute.
    pub fn fillet_compliance_m_per_n(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
    ) -> Option<f64> {
        let tau_c = self.contact_tau(contact_pressure_angle_rad)?;
        let a1 = tau_c - self.half_angle_base_rad;
        let c = self.section(tau_c);
        let rf = self.root_radius_m;
        let u = c.y - c.h * a1.tan() - rf;
        let sf = 2.0 * rf * self.fillet_half_angle_rad;
        let [l, m, p, q] = sainsot_coefficients(self.sainsot_h_fi(), self.fillet_half_angle_rad);
        let ratio = u / sf;
        Some(
            a1.cos().powi(2) / (material.youngs_modulus_pa * width_m)
                * (l * ratio * ratio + m * ratio + p * (1.0 + q * a1.tan().powi(2))),
        )
    }
}

impl InternalTooth {
    /// The ring tooth of the stage.
    pub fn from_gear(gear: &GearGeometry) -> InternalTooth {
        InternalTooth {
            teeth: gear.teeth,
            base_radius_m: gear.base_radius_m,
            root_radius_m: gear.root_radius_m,
            half_angle_base_rad: gear.half_tooth_angle_base_rad,
        }
    }

    /// α₁ = tan α_k + C_r for a contact of pressure angle α_k on the ring tooth: the angle
    /// between the force and the normal to the ring tooth's centre-line (positive: towards the
    /// root, compressive). Derived from the flank normal of the internal involute, whose tooth
    /// half-angle is ψ = C_r + inv α_r: α₁ = α_k + ψ(r_k).
    pub fn alpha1(&self, contact_pressure_angle_rad: f64) -> f64 {
        contact_pressure_angle_rad.tan() + self.half_angle_base_rad
    }

    /// Section at τ: r = r_b √(1+τ²), ψ = C_r + τ − atan τ, y = r cos ψ (from the ring centre,
    /// increasing towards the root), h = r sin ψ, dy/dτ = r_b τ cos(C_r + τ).
    fn section(&self, tau: f64) -> Section {
        let rb = self.base_radius_m;
        let cr = self.half_angle_base_rad;
        let r = rb * (1.0 + tau * tau).sqrt();
        let psi = cr + tau - tau.atan();
        let (s, c) = psi.sin_cos();
        Section {
            y: r * c,
            h: r * s,
            dy: rb * tau * (cr + tau).cos(),
        }
    }

    /// Compliance of the ring tooth for a contact of pressure angle α_k on it: general section
    /// form from the contact to the root circle; fillet foundation neglected (module docs).
    /// `None` if the contact is not between the base and root circles.
    pub fn compliance(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
    ) -> Option<Compliance> {
        self.compliance_panels(material, width_m, contact_pressure_angle_rad, 1)
    }

    fn compliance_panels(
        &self,
        material: &Material,
        width_m: f64,
        contact_pressure_angle_rad: f64,
        panels: usize,
    ) -> Option<Compliance> {
        let tau_c = contact_pressure_angle_rad.tan();
        let tau_f = ((self.root_radius_m / self.base_radius_m).powi(2) - 1.0)
            .max(0.0)
            .sqrt();
        if !(tau_c.is_finite() && contact_pressure_angle_rad >= 0.0 && tau_c <= tau_f) {
            return None;
        }
        let a1 = self.alpha1(contact_pressure_angle_rad);
        let (s1, c1) = a1.sin_cos();
        let contact = self.section(tau_c);
        let raw = integrate(tau_c, tau_f, panels, |tau| {
            let s = self.section(tau);
            let t = 2.0 * s.h;
            let mm = c1 * (s.y - contact.y) - contact.h * s1;
            BeamSums {
                bending: mm * mm / t.powi(3) * s.dy,
                shear: s.dy / t,
                axial: s.dy / t,
            }
        });
        Some(beam_compliance(raw, a1, material, width_m))
    }
}

#[cfg(test)]
mod tests {
    use super::super::geometry::{
        external_half_tooth_angle_base, fillet_half_angle, GearParams, StageGeometry,
    };
    use super::*;

    const STEEL: Material = Material {
        youngs_modulus_pa: 206e9,
        poisson_ratio: 0.3,
    };

    /// A standard rack-cut tooth (h_a* 1, c* 0.25, 20°), bore r_f/4.
    fn standard_tooth(z: usize, m: f64, x: f64) -> ExternalTooth {
        let a = 20f64.to_radians();
        let rf = m * (z as f64 / 2.0 - 1.25 + x);
        ExternalTooth {
            teeth: z,
            base_radius_m: m * z as f64 * a.cos() / 2.0,
            root_radius_m: rf,
            half_angle_base_rad: external_half_tooth_angle_base(z, x, a),
            fillet_half_angle_rad: fillet_half_angle(z, x, a, 1.0, 0.25),
            bore_radius_m: rf / 4.0,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        // Exact up to degree 2n − 1 on one panel.
        let n = GL_ORDER as i32;
        let r = integrate(-1.0, 2.0, 1, |x| BeamSums {
            bending: x.powi(2 * n - 1),
            shear: 1.0,
            axial: 0.0,
        });
        let exact = (2f64.powi(2 * n) - 1.0) / (2 * n) as f64;
        assert!(rel(r.bending, exact) < 1e-12);
        assert!(rel(r.shear, 3.0) < 1e-14);
        let (x, w) = gauss_legendre();
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        assert!(x.windows(2).all(|p| p[0] < p[1]));
    }

    #[test]
    fn closed_form_equals_general_numerical_form() {
        for (z, x) in [
            (13, 0.0),
            (13, 0.447),
            (24, 0.1),
            (19, 0.0),
            (48, 0.0),
            (80, 0.3),
        ] {
            let t = standard_tooth(z, 2.5e-3, x);
            let rb = t.base_radius_m;
            let ra = 2.5e-3 * (z as f64 / 2.0 + 1.0 + x);
            let start = t.tau_start();
            let end = (ra * ra / (rb * rb) - 1.0).sqrt();
            for i in 0..=10 {
                let tau = start + (end - start) * (0.02 + 0.98 * i as f64 / 10.0);
                let pa = tau.atan();
                let cf = t.beam_compliance_closed_form(&STEEL, 0.025, pa);
                let nf = t.beam_compliance_numerical(&STEEL, 0.025, pa, None);
                let (Some(cf), Some(nf)) = (cf, nf) else {
                    panic!("contact rejected: z {z} tau {tau}");
                };
                assert!(
                    rel(nf.bending_m_per_n, cf.bending_m_per_n) < 1e-9,
                    "{z} {tau}"
                );
                assert!(rel(nf.shear_m_per_n, cf.shear_m_per_n) < 1e-9, "{z} {tau}");
                let axial_scale = cf.axial_m_per_n.max(1e-6 * cf.shear_m_per_n);
                assert!((nf.axial_m_per_n - cf.axial_m_per_n).abs() / axial_scale < 1e-9);
            }
        }
    }

    #[test]
    fn moment_fast_path_equals_the_full_integration() {
        // Deep cracks (small fractions) reach past most contacts: the full path; shallow ones
        // stay below them: the fast path. Both must agree with 4-panel integration.
        let mut fast_used = 0;
        for t in [
            standard_tooth(24, 2.5e-3, 0.1),
            standard_tooth(13, 2.5e-3, 0.447),
        ] {
            for fraction in [0.1, 0.5, 0.9, 0.97] {
                let p = t.prepare_crack(CrackedSection {
                    remaining_half_thickness_m: fraction * t.root_half_thickness_m(),
                });
                for pa in [0.2f64, 0.3, 0.4, 0.5, 0.6] {
                    let Some(tau_c) = t.contact_tau(pa) else {
                        continue;
                    };
                    // Only contacts on the tooth (below its pointed tip).
                    if t.section(tau_c).h < 0.2 * t.root_half_thickness_m() {
                        continue;
                    }
                    let fast = t.beam_compliance_prepared(&STEEL, 0.025, pa, Some(&p));
                    let full = t.beam_compliance_numerical_panels(&STEEL, 0.025, pa, Some(&p), 4);
                    let (Some(a), Some(b)) = (fast, full) else {
                        panic!("rejected")
                    };
                    if tau_c >= p.tau_crack {
                        fast_used += 1;
                    }
                    assert!(
                        rel(a.beam_m_per_n(), b.beam_m_per_n()) < 1e-9,
                        "fraction {fraction}, pa {pa}: {} vs {}",
                        a.beam_m_per_n(),
                        b.beam_m_per_n()
                    );
                }
            }
        }
        assert!(
            fast_used >= 4,
            "the fast path was exercised {fast_used} times"
        );
    }

    #[test]
    fn prepared_reaches_equal_the_per_contact_search() {
        // The reach over the whole tooth, clamped to the contact, is the reach up to it.
        let t = standard_tooth(24, 2.5e-3, 0.1);
        let tau0 = t.tau_start();
        for fraction in [0.2, 0.6, 0.95] {
            let section = CrackedSection {
                remaining_half_thickness_m: fraction * t.root_half_thickness_m(),
            };
            let p = t.prepare_crack(section);
            for pa in [0.1f64, 0.3, 0.5, 0.7] {
                let Some(tau_c) = t.contact_tau(pa) else {
                    continue;
                };
                let h_q = section.remaining_half_thickness_m;
                let direct = t.crack_reach(h_q, tau0, tau_c);
                assert!(
                    (p.tau_crack.min(tau_c) - direct).abs() < 1e-12,
                    "{fraction} {pa}"
                );
                let direct = t.crack_reach(t.root_half_thickness_m(), tau0, tau_c);
                assert!((p.tau_root.min(tau_c) - direct).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn quadrature_is_converged() {
        let t = standard_tooth(13, 2.5e-3, 0.447);
        let it = InternalTooth {
            teeth: 62,
            base_radius_m: 0.0728,
            root_radius_m: 0.0809,
            half_angle_base_rad: 0.00926,
        };
        let crack = Some(CrackedSection {
            remaining_half_thickness_m: 0.6 * t.root_half_thickness_m(),
        });
        let prepared = crack.map(|c| t.prepare_crack(c));
        for pa in [0.15f64, 0.35, 0.6] {
            for c in [None, prepared.as_ref()] {
                let one = t.beam_compliance_numerical_panels(&STEEL, 0.025, pa, c, 1);
                let four = t.beam_compliance_numerical_panels(&STEEL, 0.025, pa, c, 4);
                let (Some(a), Some(b)) = (one, four) else {
                    panic!("rejected")
                };
                assert!(rel(a.beam_m_per_n(), b.beam_m_per_n()) < 1e-10);
            }
        }
        for pa in [0.27f64, 0.35, 0.42] {
            let (Some(a), Some(b)) = (
                it.compliance_panels(&STEEL, 0.025, pa, 1),
                it.compliance_panels(&STEEL, 0.025, pa, 4),
            ) else {
                panic!("rejected")
            };
            assert!(rel(a.beam_m_per_n(), b.beam_m_per_n()) < 1e-10);
        }
    }

    #[test]
    fn crack_softens_monotonically_and_zero_crack_is_healthy() {
        let t = standard_tooth(24, 2.5e-3, 0.0);
        let hr = t.root_half_thickness_m();
        let pa = 0.3;
        let Some(healthy) = t.beam_compliance_numerical(&STEEL, 0.025, pa, None) else {
            panic!()
        };
        let Some(same) = t.beam_compliance_numerical(
            &STEEL,
            0.025,
            pa,
            Some(CrackedSection {
                remaining_half_thickness_m: hr,
            }),
        ) else {
            panic!()
        };
        assert!(rel(same.beam_m_per_n(), healthy.beam_m_per_n()) < 1e-12);
        let mut last = healthy.beam_m_per_n();
        for f in [0.9, 0.7, 0.5, 0.3, 0.1] {
            let c = t
                .beam_compliance_numerical(
                    &STEEL,
                    0.025,
                    pa,
                    Some(CrackedSection {
                        remaining_half_thickness_m: f * hr,
                    }),
                )
                .map_or(f64::NAN, |c| c.beam_m_per_n());
            assert!(c > last, "{f}: {c} vs {last}");
            last = c;
        }
    }

    #[test]
    fn compliance_scales_with_width_and_modulus() {
        let t = standard_tooth(24, 2.5e-3, 0.1);
        let c1 = t
            .compliance(&STEEL, 0.025, 0.3)
            .map_or(f64::NAN, |c| c.total_m_per_n());
        let c2 = t
            .compliance(&STEEL, 0.0125, 0.3)
            .map_or(f64::NAN, |c| c.total_m_per_n());
        assert!(rel(c2, 2.0 * c1) < 1e-12);
        assert!(rel(hertz_compliance_m_per_n(&STEEL, 0.025), 1.0 / 4.4448e9) < 1e-3);
    }

    #[test]
    fn contacts_off_the_involute_are_rejected() {
        let t = standard_tooth(48, 3.2e-3, 0.0);
        // Root above the base circle for Z = 48: a contact at the base circle is below it.
        assert!(!t.has_root_segment());
        assert!(t.compliance(&STEEL, 0.016, 0.0).is_none());
        assert!(t.compliance(&STEEL, 0.016, f64::NAN).is_none());
        let g = StageGeometry::new(&GearParams::default()).unwrap_or_else(|e| panic!("{e}"));
        let ring = InternalTooth::from_gear(&g.ring);
        assert!(ring.compliance(&STEEL, 0.025, 1.2).is_none());
        assert!(ExternalTooth::from_gear(&g.ring).is_none());
        assert!(ExternalTooth::from_gear(&g.planet).is_some());
    }

    #[test]
    fn ring_tooth_is_stiffer_than_the_planet_tooth() {
        let g = StageGeometry::new(&GearParams::default()).unwrap_or_else(|e| panic!("{e}"));
        let ring = InternalTooth::from_gear(&g.ring);
        let Some(planet) = ExternalTooth::from_gear(&g.planet) else {
            panic!()
        };
        let pa = g.ring_planet.operating_pressure_angle_rad;
        let (Some(cr), Some(cp)) = (
            ring.compliance(&STEEL, 0.025, pa),
            planet.beam_compliance_closed_form(&STEEL, 0.025, pa.tan().atan()),
        ) else {
            panic!()
        };
        assert!(cr.beam_m_per_n() < cp.beam_m_per_n());
        assert!(cr.bending_m_per_n > 0.0 && cr.shear_m_per_n > 0.0 && cr.axial_m_per_n > 0.0);
        assert_eq!(cr.fillet_m_per_n, 0.0);
    }
}
