//! A root crack as linear elastic fracture mechanics sees it: the local flexibility of an
//! edge crack at the tooth's root section (the `fracture` crack model).
//!
//! Why a second model: the section model of [`super::crack`] (Tian's cut section) ends where
//! the crack tip reaches the tooth's centre-line, and up to there it softens this stage's
//! stubby teeth little (17 % at most with a 75 % crack, `docs/validation.md`), because it only
//! thins the beam above the crack while the fillet foundation, the largest compliance of
//! these teeth, stays intact. A crack in the root fillet is a notch in exactly that
//! foundation. Fracture mechanics gives its flexibility without a section rule and for any
//! depth up to nearly through the root (Paris' displacement theorem, as in Dimarogonas &
//! Paipetis 1983 and Chondros, Dimarogonas & Yao 1998 for cracked beams):
//!
//! - Root section of thickness W = 2 h_root, crack depth a normal to the centre-line
//!   (a = q sin ν for a crack of length q at angle ν), α = a/W, slice width b.
//! - At the root section a unit normal force at the contact gives a bending moment of arm
//!   m (per unit force: m = cos α₁ (y_c − y_root) − h_c sin α₁, the same arm as the beam
//!   terms) and a compression sin α₁. Mode I: K_I = √(πa) [6 m F_b(α)/(b W²) −
//!   sin α₁ F_t(α)/(b W)], with Tada's geometry factors for a single edge crack in bending
//!   F_b and in tension F_t (Tada, Paris & Irwin, *The Stress Analysis of Cracks Handbook*,
//!   accurate to 0.5 % for any α). A closed crack (K_I < 0) adds nothing.
//! - Energy release G = K_I²/E' (plane strain, E' = E/(1 − ν²): the crack front runs along
//!   the face width, which is several times the root thickness), dU/da = G b, so the added
//!   compliance along the line of action is
//!   Δc = (2 b/E') ∫₀^a (K_I/F)² da = (2π/(E' b)) ∫₀^α α' [6 (m/W) F_b − sin α₁ F_t]² dα'.
//!
//! Δc enters eq 6 per slice of the face width, added to the cracked tooth's intact beam
//! terms (bending, shear, axial), with Hertz and the fillets in series as for the section
//! model ([`super::crack::sliced_beam_compliance_m_per_n`]).
//!
//! The crack sits at the root of the flank the sun mesh loads, so that mesh opens it; the
//! ring mesh loads the other flank, which puts the cracked fillet in compression: the crack
//! is closed there and the ring mesh sees a healthy tooth.

use super::tooth_compliance::{gauss_legendre, ExternalTooth, Material};

/// Deepest crack the model takes, as a/W (the crack then leaves a tenth of the root).
pub const MAX_DEPTH_FRACTION: f64 = 0.9;

/// Tada's factor F_b(α) for a single edge crack in a strip under pure bending:
/// √(tan(πα/2)/(πα/2)) [0.923 + 0.199 (1 − sin(πα/2))⁴] / cos(πα/2); 1.122 at α → 0.
pub fn bending_factor(alpha: f64) -> f64 {
    let t = 0.5 * std::f64::consts::PI * alpha;
    let (s, c) = t.sin_cos();
    tan_ratio_sqrt(t) * (0.923 + 0.199 * (1.0 - s).powi(4)) / c
}

/// Tada's factor F_t(α) for a single edge crack in a strip under tension:
/// √(tan(πα/2)/(πα/2)) [0.752 + 2.02 α + 0.37 (1 − sin(πα/2))³] / cos(πα/2); 1.122 at α → 0.
pub fn tension_factor(alpha: f64) -> f64 {
    let t = 0.5 * std::f64::consts::PI * alpha;
    let (s, c) = t.sin_cos();
    tan_ratio_sqrt(t) * (0.752 + 2.02 * alpha + 0.37 * (1.0 - s).powi(3)) / c
}

/// √(tan t / t), 1 at t = 0.
fn tan_ratio_sqrt(t: f64) -> f64 {
    if t < 1e-8 {
        1.0
    } else {
        (t.tan() / t).sqrt()
    }
}

/// Panels of the quadrature over [0, α]; the integrand is smooth (F_b, F_t grow steeply only
/// beyond α = 0.9), so 4 panels of the tooth integrals' Gauss–Legendre rule suffice.
const PANELS: usize = 4;

/// The geometry factors at the quadrature nodes of [0, α]: (α', weight, F_b, F_t), computed
/// once per crack slice, for every contact of a mesh table.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeCrack {
    /// a/W.
    pub depth_fraction: f64,
    nodes: Vec<[f64; 4]>,
}

impl EdgeCrack {
    /// An edge crack of depth fraction α = a/W (clamped to [0, [`MAX_DEPTH_FRACTION`]]).
    pub fn new(depth_fraction: f64) -> EdgeCrack {
        let alpha = depth_fraction.clamp(0.0, MAX_DEPTH_FRACTION);
        let (xs, ws) = gauss_legendre();
        let mut nodes = Vec::with_capacity(PANELS * xs.len());
        if alpha > 0.0 {
            let h = alpha / PANELS as f64;
            for p in 0..PANELS {
                let mid = (p as f64 + 0.5) * h;
                for (&x, &w) in xs.iter().zip(ws) {
                    let a = mid + 0.5 * h * x;
                    nodes.push([a, 0.5 * h * w, bending_factor(a), tension_factor(a)]);
                }
            }
        }
        EdgeCrack {
            depth_fraction: alpha,
            nodes,
        }
    }

    /// ∫₀^α α' [max(0, 6 μ F_b(α') − σ F_t(α'))]² dα' for a moment arm μ = m/W and a
    /// compression σ = sin α₁ per unit force.
    pub fn energy_integral(&self, arm_over_thickness: f64, compression: f64) -> f64 {
        self.nodes
            .iter()
            .map(|[a, w, fb, ft]| {
                let k = (6.0 * arm_over_thickness * fb - compression * ft).max(0.0);
                w * a * k * k
            })
            .sum()
    }
}

/// Compliance (m/N) the crack adds along the line of action of a contact of pressure angle
/// α_k on `tooth`, for a slice of width `width_m`:
/// Δc = (2π/(E' b)) ∫₀^α α' [6 (m/W) F_b − sin α₁ F_t]² dα'. `None` if the contact is not
/// on the tooth's involute.
pub fn added_compliance_m_per_n(
    tooth: &ExternalTooth,
    material: &Material,
    width_m: f64,
    contact_pressure_angle_rad: f64,
    crack: &EdgeCrack,
) -> Option<f64> {
    let (arm, compression) = tooth.root_moment_arm(contact_pressure_angle_rad)?;
    let thickness = 2.0 * tooth.root_half_thickness_m();
    let e_prime = material.youngs_modulus_pa / (1.0 - material.poisson_ratio.powi(2));
    let integral = crack.energy_integral(arm / thickness, compression);
    Some(2.0 * std::f64::consts::PI / (e_prime * width_m) * integral)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_start_at_the_edge_crack_value_and_grow_without_bound() {
        // A shallow edge crack in a half-plane: F = 1.1215 in bending and tension alike.
        assert!((bending_factor(1e-9) - 1.122).abs() < 1e-6);
        assert!((tension_factor(1e-9) - 1.122).abs() < 1e-6);
        // Tada's table for pure bending (α = 0.1 … 0.6): 1.04, 1.05, 1.12, 1.26, 1.50, 1.99
        // within the formula's 0.5 % and the table's rounding.
        for (a, f) in [
            (0.1, 1.04),
            (0.2, 1.05),
            (0.3, 1.12),
            (0.4, 1.26),
            (0.5, 1.50),
            (0.6, 1.99),
        ] {
            let got = bending_factor(a);
            assert!((got / f - 1.0).abs() < 0.05, "F_b({a}) = {got}, table {f}");
        }
        assert!(bending_factor(0.9) > 10.0 && tension_factor(0.9) > bending_factor(0.9));
    }

    #[test]
    fn shallow_crack_integral_is_the_closed_form() {
        // For α → 0, F_b → 1.122: ∫₀^α α' (6 μ F_b)² dα' → 18 μ² 1.122² α².
        let alpha = 1e-4;
        let c = EdgeCrack::new(alpha);
        let want = 18.0 * 0.3f64.powi(2) * 1.122f64.powi(2) * alpha * alpha;
        let got = c.energy_integral(0.3, 0.0);
        assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
    }

    #[test]
    fn quadrature_matches_a_fine_midpoint_sum() {
        for alpha in [0.2, 0.5, 0.8, 0.9] {
            let c = EdgeCrack::new(alpha);
            let n = 200_000;
            let h = alpha / n as f64;
            let f = |a: f64| {
                let k: f64 = (6.0 * 0.4 * bending_factor(a) - 0.3 * tension_factor(a)).max(0.0);
                a * k * k
            };
            let fine: f64 = (0..n).map(|i| f((i as f64 + 0.5) * h) * h).sum();
            let got = c.energy_integral(0.4, 0.3);
            assert!(
                (got / fine - 1.0).abs() < 1e-6,
                "α {alpha}: {got} vs {fine}"
            );
        }
    }

    #[test]
    fn pure_bending_flexibility_is_near_dimarogonas_fit() {
        // Dimarogonas & Paipetis' cracked-beam flexibility, c = 5.346 W/(E I) f(α) with their
        // polynomial f, in the same units as 72π/(E' b W²) ∫ α F_b² dα: the two derivations
        // differ by their constants (plane strain, fit) by about a quarter for α ≤ 0.6.
        let f = |a: f64| {
            let c = [
                1.8624, -3.95, 16.375, -37.226, 76.81, -126.9, 172.0, -143.97, 66.56,
            ];
            c.iter()
                .enumerate()
                .map(|(i, ci)| ci * a.powi(i as i32 + 2))
                .sum::<f64>()
        };
        for alpha in [0.1, 0.3, 0.5, 0.6] {
            // Pure bending with μ = 1/6: the integral is ∫ α F_b².
            let ours =
                72.0 * std::f64::consts::PI * EdgeCrack::new(alpha).energy_integral(1.0 / 6.0, 0.0);
            let theirs = 5.346 * 12.0 * f(alpha);
            let ratio = ours / theirs;
            assert!((1.1..1.4).contains(&ratio), "α {alpha}: ratio {ratio}");
        }
    }

    #[test]
    fn closed_crack_adds_nothing_and_depth_is_capped() {
        let c = EdgeCrack::new(0.5);
        assert_eq!(c.energy_integral(0.0, 0.5), 0.0);
        assert_eq!(EdgeCrack::new(0.0).energy_integral(0.4, 0.0), 0.0);
        assert_eq!(EdgeCrack::new(1.5).depth_fraction, MAX_DEPTH_FRACTION);
        let deeper = [0.1, 0.3, 0.5, 0.7, 0.9].map(|a| EdgeCrack::new(a).energy_integral(0.4, 0.3));
        assert!(deeper.windows(2).all(|w| w[1] > w[0]), "{deeper:?}");
    }
}
