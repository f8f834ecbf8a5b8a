//! Linear lateral-torsional model of one planetary stage in the frame rotating with the carrier
//! (paper section 2.2, eqs 4-5; Lin & Parker 1999, "Analytical characterization of the unique
//! properties of planetary gear free vibration", J. Vib. Acoust. 121(3):316-321, "LP99").
//!
//! The paper writes Newton's law for each body in the carrier frame: eq 4 is the planet
//! acceleration with its Coriolis (`2 θ̇_c ẏ`) and centripetal (`θ̇_c² x`) terms, eq 5 the
//! force and moment balance. At constant carrier speed `Ω_c` and mean mesh stiffness this is
//! the LP99 model
//!
//! ```text
//! M q'' + Ω_c G q' + [K_b + K_m − Ω_c² K_Ω] q = T
//! ```
//!
//! with `3(N+3)` degrees of freedom in the order
//! `q = [x_c y_c u_c | x_r y_r u_r | x_s y_s u_s | ζ_1 η_1 u_1 | … | ζ_N η_N u_N]`:
//! translations of the carrier (c), ring (r) and sun (s) in the carrier frame, `u_j = r_j θ_j`
//! (rotation times base radius; the planet-centre circle radius for the carrier), and for planet
//! `n` its radial `ζ_n` and tangential `η_n` translation along the planet position angle `ψ_n`.
//!
//! Inertias are given as `I/r²` in kg (the LP99 convention), `I` in kg m² over the square of the
//! radius that defines `u = r θ`. Torsional supports `k_ju = K_θ/r_j²` are in translational units (N/m).
//!
//! The mesh and planet-bearing stiffness `K_m` is assembled as a sum of rank-1 spring-direction
//! outer products, `K_m = Σ_n k_sn v_sn v_snᵀ + k_rn v_rn v_rnᵀ + k_p (w_xn w_xnᵀ + w_yn w_ynᵀ)`,
//! algebraically identical to the LP99 blocks `K_c1..3`, `K_s1..3`, `K_r1..3` (checked by a
//! unit test). The mesh deflections along the lines of action are `δ_sn = v_snᵀ q` and
//! `δ_rn = v_rnᵀ q`; the time-domain model uses the same vectors (see [`SpringDirections`]).
//!
//! Note on the published MATLAB assembly (`Lin_Parker_99.m`): it scales the carrier rows of the
//! carrier-planet bearing block by `diag(k_px, k_py, k_px)`, which is wrong for an anisotropic
//! bearing (the carrier rotation row belongs to the tangential spring `w_yn`, so it should carry
//! `k_py`). Here the planet bearing is isotropic (one `k_p`), and each direction vector carries
//! its own stiffness, so the question does not arise.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::field_error::{finite, non_negative, positive, FieldError};

/// Largest number of planets accepted (keeps the matrices small; real stages have 3-8).
pub const MAX_PLANETS: usize = 64;

/// Index of the carrier's first DOF (`x_c`) in `q`.
pub const CARRIER_DOF: usize = 0;
/// Index of the ring's first DOF (`x_r`) in `q`.
pub const RING_DOF: usize = 3;
/// Index of the sun's first DOF (`x_s`) in `q`.
pub const SUN_DOF: usize = 6;

/// Index of planet `n`'s first DOF (`ζ_n`, 0-based planet index) in `q`.
pub fn planet_dof(n: usize) -> usize {
    9 + 3 * n
}

/// Number of DOF, `3(N+3)`, for `n_planets` planets.
pub fn n_dof(n_planets: usize) -> usize {
    3 * (n_planets + 3)
}

fn check_positive(field: &str, v: f64) -> Result<(), FieldError> {
    positive(field.to_string(), v).map(|_| ())
}

fn check_non_negative(field: &str, v: f64) -> Result<(), FieldError> {
    non_negative(field.to_string(), v).map(|_| ())
}

fn check_finite(field: &str, v: f64) -> Result<(), FieldError> {
    finite(field.to_string(), v).map(|_| ())
}

fn check_len(field: &str, len: usize, n_planets: usize) -> Result<(), FieldError> {
    if len != n_planets {
        return Err(FieldError::new(
            field.to_string(),
            format!("has {len} entries, expected n_planets = {n_planets}"),
        ));
    }
    Ok(())
}

/// `I/r²` (kg) from a rotational inertia `I` (kg m²) and the radius `r` (m) that defines
/// `u = r θ` (base radius for gears, planet-centre circle radius for the carrier).
#[cfg(test)]
pub fn inertia_over_r2_kg(inertia_kg_m2: f64, radius_m: f64) -> Result<f64, FieldError> {
    check_positive("inertia_kg_m2", inertia_kg_m2)?;
    check_positive("radius_m", radius_m)?;
    Ok(inertia_kg_m2 / (radius_m * radius_m))
}

/// Planet angles `ψ_n = 2π n / N`, n = 0…N−1 (rad), equally spaced starting at 0.
#[cfg(test)]
pub fn equally_spaced_angles_rad(n_planets: usize) -> Vec<f64> {
    (0..n_planets)
        .map(|n| 2.0 * PI * n as f64 / n_planets as f64)
        .collect()
}

/// Inertial and support parameters of a central member (carrier, ring or sun).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CentralMember {
    /// Mass `m_j` (kg).
    pub mass_kg: f64,
    /// Rotational inertia as `I_j/r_j²` (kg, LP99 convention).
    pub inertia_over_r2_kg: f64,
    /// `r_j` (m): base radius of the ring or sun; planet-centre circle radius for the carrier.
    pub radius_m: f64,
    /// Translational bearing stiffness `k_j`, isotropic in x and y (N/m).
    pub bearing_n_per_m: f64,
    /// Torsional support `k_ju = K_θ/r_j²` in translational units (N/m).
    pub torsional_n_per_m: f64,
}

impl CentralMember {
    /// A central member whose rotational inertia is given in kg m².
    #[cfg(test)]
    pub fn with_inertia_kg_m2(
        mass_kg: f64,
        inertia_kg_m2: f64,
        radius_m: f64,
        bearing_n_per_m: f64,
        torsional_n_per_m: f64,
    ) -> Result<Self, FieldError> {
        Ok(CentralMember {
            mass_kg,
            inertia_over_r2_kg: inertia_over_r2_kg(inertia_kg_m2, radius_m)?,
            radius_m,
            bearing_n_per_m,
            torsional_n_per_m,
        })
    }

    /// Rotational inertia `I_j` (kg m²).
    #[cfg(test)]
    pub fn inertia_kg_m2(&self) -> f64 {
        self.inertia_over_r2_kg * self.radius_m * self.radius_m
    }

    fn validate(&self, name: &str) -> Result<(), FieldError> {
        check_positive(&format!("{name}.mass_kg"), self.mass_kg)?;
        check_positive(
            &format!("{name}.inertia_over_r2_kg"),
            self.inertia_over_r2_kg,
        )?;
        check_positive(&format!("{name}.radius_m"), self.radius_m)?;
        check_non_negative(&format!("{name}.bearing_n_per_m"), self.bearing_n_per_m)?;
        check_non_negative(&format!("{name}.torsional_n_per_m"), self.torsional_n_per_m)?;
        Ok(())
    }
}

/// Inertial and bearing parameters of one planet (all planets identical).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Planet {
    /// Mass `m_p` (kg).
    pub mass_kg: f64,
    /// Rotational inertia as `I_p/r_p²` (kg, LP99 convention).
    pub inertia_over_r2_kg: f64,
    /// Base radius `r_p` (m).
    pub radius_m: f64,
    /// Planet bearing stiffness `k_p` on the carrier pin, isotropic (N/m).
    pub bearing_n_per_m: f64,
}

impl Planet {
    /// A planet whose rotational inertia is given in kg m².
    #[cfg(test)]
    pub fn with_inertia_kg_m2(
        mass_kg: f64,
        inertia_kg_m2: f64,
        radius_m: f64,
        bearing_n_per_m: f64,
    ) -> Result<Self, FieldError> {
        Ok(Planet {
            mass_kg,
            inertia_over_r2_kg: inertia_over_r2_kg(inertia_kg_m2, radius_m)?,
            radius_m,
            bearing_n_per_m,
        })
    }

    /// Rotational inertia `I_p` (kg m²).
    #[cfg(test)]
    pub fn inertia_kg_m2(&self) -> f64 {
        self.inertia_over_r2_kg * self.radius_m * self.radius_m
    }
}

/// One planetary stage at mean mesh stiffness, LP99 model (paper eqs 4-5 linearised).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    /// Number of planets `N` (1…[`MAX_PLANETS`]).
    pub n_planets: usize,
    /// Planet position angles `ψ_n` in the carrier frame (rad); any spacing.
    pub planet_angles_rad: Vec<f64>,
    /// Operating pressure angle of the sun-planet meshes `α_s` (rad).
    pub sun_pressure_angle_rad: f64,
    /// Operating pressure angle of the ring-planet meshes `α_r` (rad).
    pub ring_pressure_angle_rad: f64,
    /// Carrier (radius = planet-centre circle radius).
    pub carrier: CentralMember,
    /// Ring gear.
    pub ring: CentralMember,
    /// Sun gear.
    pub sun: CentralMember,
    /// Planets (identical).
    pub planet: Planet,
    /// Mean sun-planet mesh stiffness `k_sn`, one per planet (N/m).
    pub sun_mesh_n_per_m: Vec<f64>,
    /// Mean ring-planet mesh stiffness `k_rn`, one per planet (N/m).
    pub ring_mesh_n_per_m: Vec<f64>,
    /// Constant carrier speed `Ω_c` (rad/s); enters `G` and `K_Ω`.
    pub carrier_speed_rad_per_s: f64,
}

/// Damping coefficients of the same form as the stiffnesses (N s/m).
#[cfg(test)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    /// Sun-planet mesh damping `c_sn`, one per planet (N s/m).
    pub sun_mesh_n_s_per_m: Vec<f64>,
    /// Ring-planet mesh damping `c_rn`, one per planet (N s/m).
    pub ring_mesh_n_s_per_m: Vec<f64>,
    /// Planet bearing damping `c_p`, isotropic (N s/m).
    pub planet_bearing_n_s_per_m: f64,
    /// Translational bearing damping of carrier, ring, sun (N s/m).
    pub carrier_bearing_n_s_per_m: f64,
    /// See `carrier_bearing_n_s_per_m`.
    pub ring_bearing_n_s_per_m: f64,
    /// See `carrier_bearing_n_s_per_m`.
    pub sun_bearing_n_s_per_m: f64,
    /// Torsional support damping of carrier, ring, sun in translational units (N s/m).
    pub carrier_torsional_n_s_per_m: f64,
    /// See `carrier_torsional_n_s_per_m`.
    pub ring_torsional_n_s_per_m: f64,
    /// See `carrier_torsional_n_s_per_m`.
    pub sun_torsional_n_s_per_m: f64,
}

/// The matrices of `M q'' + Ω_c G q' + [K_b + K_m − Ω_c² K_Ω] q = T`, each `3(N+3)` square.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemMatrices {
    /// Mass `M = blkdiag(diag(m_j, m_j, I_j/r_j²))` (kg), diagonal.
    pub mass: DMatrix<f64>,
    /// Gyroscopic `G = blkdiag([[0, −2m_j, 0], [2m_j, 0, 0], [0, 0, 0]])` (kg), skew.
    pub gyroscopic: DMatrix<f64>,
    /// Centripetal softening `K_Ω = blkdiag(diag(m_j, m_j, 0))` (kg).
    pub centripetal: DMatrix<f64>,
    /// Bearing and torsional supports of the central members `K_b` (N/m), diagonal.
    pub bearing_stiffness: DMatrix<f64>,
    /// Mesh and planet-bearing stiffness `K_m` (N/m), sum of rank-1 terms.
    pub mesh_stiffness: DMatrix<f64>,
    /// Carrier speed `Ω_c` (rad/s) the effective stiffness was formed with.
    pub carrier_speed_rad_per_s: f64,
}

impl SystemMatrices {
    /// Effective stiffness `K_b + K_m − Ω_c² K_Ω` (N/m).
    #[cfg(test)]
    pub fn stiffness(&self) -> DMatrix<f64> {
        let w2 = self.carrier_speed_rad_per_s * self.carrier_speed_rad_per_s;
        &self.bearing_stiffness + &self.mesh_stiffness - &self.centripetal * w2
    }

    /// Static stiffness `K_b + K_m` (N/m), i.e. the effective stiffness at `Ω_c = 0`.
    pub fn static_stiffness(&self) -> DMatrix<f64> {
        &self.bearing_stiffness + &self.mesh_stiffness
    }

    /// Velocity matrix `Ω_c G` (N s/m).
    #[cfg(test)]
    pub fn gyroscopic_scaled(&self) -> DMatrix<f64> {
        &self.gyroscopic * self.carrier_speed_rad_per_s
    }
}

/// A spring direction restricted to the two bodies it connects: coefficients on the central
/// member's `(x, y, u)` and on the planet's `(ζ, η, u)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalDirection {
    /// Coefficients on the central member's `(x, y, u)`.
    pub central: [f64; 3],
    /// Coefficients on the planet's `(ζ, η, u)`.
    pub planet: [f64; 3],
}

impl LocalDirection {
    /// The full-length vector (length `n_dof`) with the central member's block at
    /// `central_dof` and the planet's at `planet_dof`.
    fn scatter(&self, central_dof: usize, planet_dof: usize, n_dof: usize) -> DVector<f64> {
        let mut v = DVector::zeros(n_dof);
        for k in 0..3 {
            v[central_dof + k] += self.central[k];
            v[planet_dof + k] += self.planet[k];
        }
        v
    }

    /// The deflection `vᵀ q` of this spring given the central member's `(x, y, u)` and the
    /// planet's `(ζ, η, u)`.
    #[cfg(test)]
    pub fn deflection_m(&self, central: [f64; 3], planet: [f64; 3]) -> f64 {
        (0..3)
            .map(|k| self.central[k] * central[k] + self.planet[k] * planet[k])
            .sum()
    }
}

/// Sun-planet mesh direction `v_sn` (LP99): with `ψ_sn = ψ_n − α_s`, sun `(−sin ψ_sn,
/// cos ψ_sn, 1)`, planet `(−sin α_s, −cos α_s, 1)`. `v_snᵀ q` is the mesh compression along the
/// line of action.
pub fn sun_planet_direction(psi_n_rad: f64, sun_pressure_angle_rad: f64) -> LocalDirection {
    let psi_sn = psi_n_rad - sun_pressure_angle_rad;
    let (sa, ca) = sun_pressure_angle_rad.sin_cos();
    LocalDirection {
        central: [-psi_sn.sin(), psi_sn.cos(), 1.0],
        planet: [-sa, -ca, 1.0],
    }
}

/// Ring-planet mesh direction `v_rn` (LP99): with `ψ_rn = ψ_n + α_r`, ring `(−sin ψ_rn,
/// cos ψ_rn, 1)`, planet `(sin α_r, −cos α_r, −1)`.
pub fn ring_planet_direction(psi_n_rad: f64, ring_pressure_angle_rad: f64) -> LocalDirection {
    let psi_rn = psi_n_rad + ring_pressure_angle_rad;
    let (sa, ca) = ring_pressure_angle_rad.sin_cos();
    LocalDirection {
        central: [-psi_rn.sin(), psi_rn.cos(), 1.0],
        planet: [sa, -ca, -1.0],
    }
}

/// Radial carrier-planet bearing direction `w_xn`: carrier `(cos ψ_n, sin ψ_n, 0)`, planet
/// `(−1, 0, 0)`.
pub fn bearing_radial_direction(psi_n_rad: f64) -> LocalDirection {
    let (s, c) = psi_n_rad.sin_cos();
    LocalDirection {
        central: [c, s, 0.0],
        planet: [-1.0, 0.0, 0.0],
    }
}

/// Tangential carrier-planet bearing direction `w_yn`: carrier `(−sin ψ_n, cos ψ_n, 1)`, planet
/// `(0, −1, 0)`.
pub fn bearing_tangential_direction(psi_n_rad: f64) -> LocalDirection {
    let (s, c) = psi_n_rad.sin_cos();
    LocalDirection {
        central: [-s, c, 1.0],
        planet: [0.0, -1.0, 0.0],
    }
}

/// The rank-1 spring-direction vectors of all planets, full length `3(N+3)` each.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringDirections {
    /// `v_sn`, sun-planet mesh, one per planet.
    pub sun_mesh: Vec<DVector<f64>>,
    /// `v_rn`, ring-planet mesh, one per planet.
    pub ring_mesh: Vec<DVector<f64>>,
    /// `w_xn`, radial carrier-planet bearing, one per planet.
    pub bearing_radial: Vec<DVector<f64>>,
    /// `w_yn`, tangential carrier-planet bearing, one per planet.
    pub bearing_tangential: Vec<DVector<f64>>,
}

/// Adds `k v vᵀ` to `m`, touching only the non-zero entries of `v`.
fn add_rank1(m: &mut DMatrix<f64>, k: f64, v: &DVector<f64>) {
    let nz: Vec<usize> = (0..v.len()).filter(|&i| v[i] != 0.0).collect();
    // Upper triangle computed once and mirrored, so the sum is exactly symmetric.
    for (a, &i) in nz.iter().enumerate() {
        for &j in &nz[a..] {
            let x = k * v[i] * v[j];
            m[(i, j)] += x;
            if i != j {
                m[(j, i)] += x;
            }
        }
    }
}

impl LinearModel {
    /// LP99 Table 1 (Lin thesis Table C.1) example with `n_planets` equally spaced planets:
    /// m_s = 0.4, m_r = 2.35, m_c = 5.43, m_p = 0.66 kg; I/r² = 0.39, 3.0, 6.29, 0.61 kg;
    /// diameters 77.4 (sun base), 275.0 (ring base), 176.8 (carrier), 100.3 (planet base) mm;
    /// k_sp = k_rp = 5e8, k_s = k_r = k_c = k_p = 1e8, k_ru = 1e9, k_su = k_cu = 0 N/m;
    /// α_s = α_r = 24.6°; Ω_c = 0.
    #[cfg(test)]
    pub fn lin_parker_1999(n_planets: usize) -> Self {
        let alpha = 24.6_f64.to_radians();
        LinearModel {
            n_planets,
            planet_angles_rad: equally_spaced_angles_rad(n_planets),
            sun_pressure_angle_rad: alpha,
            ring_pressure_angle_rad: alpha,
            carrier: CentralMember {
                mass_kg: 5.43,
                inertia_over_r2_kg: 6.29,
                radius_m: 176.8e-3 / 2.0,
                bearing_n_per_m: 1e8,
                torsional_n_per_m: 0.0,
            },
            ring: CentralMember {
                mass_kg: 2.35,
                inertia_over_r2_kg: 3.0,
                radius_m: 275.0e-3 / 2.0,
                bearing_n_per_m: 1e8,
                torsional_n_per_m: 1e9,
            },
            sun: CentralMember {
                mass_kg: 0.4,
                inertia_over_r2_kg: 0.39,
                radius_m: 77.4e-3 / 2.0,
                bearing_n_per_m: 1e8,
                torsional_n_per_m: 0.0,
            },
            planet: Planet {
                mass_kg: 0.66,
                inertia_over_r2_kg: 0.61,
                radius_m: 100.3e-3 / 2.0,
                bearing_n_per_m: 1e8,
            },
            sun_mesh_n_per_m: vec![5e8; n_planets],
            ring_mesh_n_per_m: vec![5e8; n_planets],
            carrier_speed_rad_per_s: 0.0,
        }
    }

    /// Cooley & Parker 2012 (J. Vib. Acoust. 134(6)) Table 1 example with `n_planets` equally
    /// spaced planets: m_s = 3.0, m_r = 7.64, m_c = 12.0, m_p = 1.86 kg; I/r² = 1.75 (sun),
    /// 8.09 (ring), 6.80 (carrier), 1.25 (planet) kg; diameters 55.75 (sun), 109.7 (ring),
    /// 88.6 (carrier), 27.0 (planet) mm; k_sp = k_rp = 1e8, k_s = 2e7, k_r = 1e8, k_c = 5e7,
    /// k_p = 1e7, k_su = 2e7, k_ru = k_cu = 1e8 N/m; α = 20°; Ω_c = 0.
    #[cfg(test)]
    pub fn cooley_parker_2012(n_planets: usize) -> Self {
        let alpha = 20.0_f64.to_radians();
        LinearModel {
            n_planets,
            planet_angles_rad: equally_spaced_angles_rad(n_planets),
            sun_pressure_angle_rad: alpha,
            ring_pressure_angle_rad: alpha,
            carrier: CentralMember {
                mass_kg: 12.0,
                inertia_over_r2_kg: 6.80,
                radius_m: 88.6e-3 / 2.0,
                bearing_n_per_m: 5e7,
                torsional_n_per_m: 1e8,
            },
            ring: CentralMember {
                mass_kg: 7.64,
                inertia_over_r2_kg: 8.09,
                radius_m: 109.7e-3 / 2.0,
                bearing_n_per_m: 1e8,
                torsional_n_per_m: 1e8,
            },
            sun: CentralMember {
                mass_kg: 3.0,
                inertia_over_r2_kg: 1.75,
                radius_m: 55.75e-3 / 2.0,
                bearing_n_per_m: 2e7,
                torsional_n_per_m: 2e7,
            },
            planet: Planet {
                mass_kg: 1.86,
                inertia_over_r2_kg: 1.25,
                radius_m: 27.0e-3 / 2.0,
                bearing_n_per_m: 1e7,
            },
            sun_mesh_n_per_m: vec![1e8; n_planets],
            ring_mesh_n_per_m: vec![1e8; n_planets],
            carrier_speed_rad_per_s: 0.0,
        }
    }

    /// Number of DOF, `3(N+3)`.
    pub fn n_dof(&self) -> usize {
        n_dof(self.n_planets)
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), FieldError> {
        let n = self.n_planets;
        if n == 0 || n > MAX_PLANETS {
            return Err(FieldError::new(
                "n_planets",
                format!("{n} must be in 1..={MAX_PLANETS}"),
            ));
        }
        check_len("planet_angles_rad", self.planet_angles_rad.len(), n)?;
        for (i, &a) in self.planet_angles_rad.iter().enumerate() {
            check_finite(&format!("planet_angles_rad[{i}]"), a)?;
        }
        for (field, a) in [
            ("sun_pressure_angle_rad", self.sun_pressure_angle_rad),
            ("ring_pressure_angle_rad", self.ring_pressure_angle_rad),
        ] {
            check_finite(field, a)?;
            if !(0.0..PI / 2.0).contains(&a) {
                return Err(FieldError::new(
                    field,
                    format!("{a} rad must be in [0, π/2)"),
                ));
            }
        }
        self.carrier.validate("carrier")?;
        self.ring.validate("ring")?;
        self.sun.validate("sun")?;
        check_positive("planet.mass_kg", self.planet.mass_kg)?;
        check_positive("planet.inertia_over_r2_kg", self.planet.inertia_over_r2_kg)?;
        check_positive("planet.radius_m", self.planet.radius_m)?;
        check_non_negative("planet.bearing_n_per_m", self.planet.bearing_n_per_m)?;
        check_len("sun_mesh_n_per_m", self.sun_mesh_n_per_m.len(), n)?;
        for (i, &k) in self.sun_mesh_n_per_m.iter().enumerate() {
            check_non_negative(&format!("sun_mesh_n_per_m[{i}]"), k)?;
        }
        check_len("ring_mesh_n_per_m", self.ring_mesh_n_per_m.len(), n)?;
        for (i, &k) in self.ring_mesh_n_per_m.iter().enumerate() {
            check_non_negative(&format!("ring_mesh_n_per_m[{i}]"), k)?;
        }
        check_finite("carrier_speed_rad_per_s", self.carrier_speed_rad_per_s)?;
        Ok(())
    }

    /// Diagonal of `M`: `(m_j, m_j, I_j/r_j²)` per body in DOF order (kg).
    fn mass_diagonal(&self) -> Vec<f64> {
        let mut d = Vec::with_capacity(self.n_dof());
        for b in [&self.carrier, &self.ring, &self.sun] {
            d.extend([b.mass_kg, b.mass_kg, b.inertia_over_r2_kg]);
        }
        for _ in 0..self.n_planets {
            d.extend([
                self.planet.mass_kg,
                self.planet.mass_kg,
                self.planet.inertia_over_r2_kg,
            ]);
        }
        d
    }

    /// Diagonal of the mass matrix `M` (kg), in DOF order. `M` is diagonal in this model.
    #[cfg(test)]
    pub fn mass_diagonal_kg(&self) -> Result<Vec<f64>, FieldError> {
        self.validate()?;
        Ok(self.mass_diagonal())
    }

    /// The local spring directions of planet `n` (0-based): `(v_sn, v_rn, w_xn, w_yn)`.
    #[cfg(test)]
    pub fn local_directions(&self, n: usize) -> Result<[LocalDirection; 4], FieldError> {
        self.validate()?;
        let psi = *self.planet_angles_rad.get(n).ok_or_else(|| {
            FieldError::new(
                "planet index",
                format!("{n} out of range for n_planets = {}", self.n_planets),
            )
        })?;
        Ok(self.local_directions_unchecked(psi))
    }

    fn local_directions_unchecked(&self, psi: f64) -> [LocalDirection; 4] {
        [
            sun_planet_direction(psi, self.sun_pressure_angle_rad),
            ring_planet_direction(psi, self.ring_pressure_angle_rad),
            bearing_radial_direction(psi),
            bearing_tangential_direction(psi),
        ]
    }

    /// The full-length spring-direction vectors `v_sn`, `v_rn`, `w_xn`, `w_yn` of every planet.
    #[cfg(test)]
    pub fn spring_directions(&self) -> Result<SpringDirections, FieldError> {
        self.validate()?;
        Ok(self.spring_directions_unchecked())
    }

    fn spring_directions_unchecked(&self) -> SpringDirections {
        let nd = self.n_dof();
        let mut d = SpringDirections {
            sun_mesh: Vec::with_capacity(self.n_planets),
            ring_mesh: Vec::with_capacity(self.n_planets),
            bearing_radial: Vec::with_capacity(self.n_planets),
            bearing_tangential: Vec::with_capacity(self.n_planets),
        };
        for (n, &psi) in self.planet_angles_rad.iter().enumerate() {
            let p = planet_dof(n);
            let [vs, vr, wx, wy] = self.local_directions_unchecked(psi);
            d.sun_mesh.push(vs.scatter(SUN_DOF, p, nd));
            d.ring_mesh.push(vr.scatter(RING_DOF, p, nd));
            d.bearing_radial.push(wx.scatter(CARRIER_DOF, p, nd));
            d.bearing_tangential.push(wy.scatter(CARRIER_DOF, p, nd));
        }
        d
    }

    /// `Σ_n c_sn v v ᵀ + c_rn v vᵀ + c_p (w_x w_xᵀ + w_y w_yᵀ)` for given per-planet mesh
    /// coefficients and planet-bearing coefficient (unchecked lengths: caller validated).
    fn rank1_sum(&self, sun: &[f64], ring: &[f64], bearing: f64) -> DMatrix<f64> {
        let nd = self.n_dof();
        let dirs = self.spring_directions_unchecked();
        let mut k = DMatrix::zeros(nd, nd);
        for n in 0..self.n_planets {
            add_rank1(&mut k, sun[n], &dirs.sun_mesh[n]);
            add_rank1(&mut k, ring[n], &dirs.ring_mesh[n]);
            add_rank1(&mut k, bearing, &dirs.bearing_radial[n]);
            add_rank1(&mut k, bearing, &dirs.bearing_tangential[n]);
        }
        k
    }

    /// Assembles `M`, `G`, `K_Ω`, `K_b`, `K_m` (LP99).
    pub fn matrices(&self) -> Result<SystemMatrices, FieldError> {
        self.validate()?;
        let nd = self.n_dof();
        let md = self.mass_diagonal();
        let mass = DMatrix::from_diagonal(&DVector::from_vec(md.clone()));
        let mut gyroscopic = DMatrix::zeros(nd, nd);
        let mut centripetal = DMatrix::zeros(nd, nd);
        for b in 0..nd / 3 {
            let i = 3 * b;
            let m = md[i];
            gyroscopic[(i, i + 1)] = -2.0 * m;
            gyroscopic[(i + 1, i)] = 2.0 * m;
            centripetal[(i, i)] = m;
            centripetal[(i + 1, i + 1)] = m;
        }
        let mut kb = DVector::zeros(nd);
        for (off, b) in [
            (CARRIER_DOF, &self.carrier),
            (RING_DOF, &self.ring),
            (SUN_DOF, &self.sun),
        ] {
            kb[off] = b.bearing_n_per_m;
            kb[off + 1] = b.bearing_n_per_m;
            kb[off + 2] = b.torsional_n_per_m;
        }
        let mesh_stiffness = self.rank1_sum(
            &self.sun_mesh_n_per_m,
            &self.ring_mesh_n_per_m,
            self.planet.bearing_n_per_m,
        );
        Ok(SystemMatrices {
            mass,
            gyroscopic,
            centripetal,
            bearing_stiffness: DMatrix::from_diagonal(&kb),
            mesh_stiffness,
            carrier_speed_rad_per_s: self.carrier_speed_rad_per_s,
        })
    }

    #[cfg(test)]
    fn validate_damping(&self, d: &Damping) -> Result<(), FieldError> {
        self.validate()?;
        let n = self.n_planets;
        check_len("sun_mesh_n_s_per_m", d.sun_mesh_n_s_per_m.len(), n)?;
        for (i, &c) in d.sun_mesh_n_s_per_m.iter().enumerate() {
            check_non_negative(&format!("sun_mesh_n_s_per_m[{i}]"), c)?;
        }
        check_len("ring_mesh_n_s_per_m", d.ring_mesh_n_s_per_m.len(), n)?;
        for (i, &c) in d.ring_mesh_n_s_per_m.iter().enumerate() {
            check_non_negative(&format!("ring_mesh_n_s_per_m[{i}]"), c)?;
        }
        for (field, c) in [
            ("planet_bearing_n_s_per_m", d.planet_bearing_n_s_per_m),
            ("carrier_bearing_n_s_per_m", d.carrier_bearing_n_s_per_m),
            ("ring_bearing_n_s_per_m", d.ring_bearing_n_s_per_m),
            ("sun_bearing_n_s_per_m", d.sun_bearing_n_s_per_m),
            ("carrier_torsional_n_s_per_m", d.carrier_torsional_n_s_per_m),
            ("ring_torsional_n_s_per_m", d.ring_torsional_n_s_per_m),
            ("sun_torsional_n_s_per_m", d.sun_torsional_n_s_per_m),
        ] {
            check_non_negative(field, c)?;
        }
        Ok(())
    }

    /// Mesh and planet-bearing damping `C_m = Σ_n c_sn v_sn v_snᵀ + c_rn v_rn v_rnᵀ +
    /// c_p (w_xn w_xnᵀ + w_yn w_ynᵀ)` (N s/m), the same rank-1 form as `K_m`.
    #[cfg(test)]
    pub fn mesh_damping_matrix(&self, damping: &Damping) -> Result<DMatrix<f64>, FieldError> {
        self.validate_damping(damping)?;
        Ok(self.rank1_sum(
            &damping.sun_mesh_n_s_per_m,
            &damping.ring_mesh_n_s_per_m,
            damping.planet_bearing_n_s_per_m,
        ))
    }

    /// Central-member bearing and torsional support damping `C_b` (N s/m), diagonal like `K_b`.
    #[cfg(test)]
    pub fn bearing_damping_matrix(&self, damping: &Damping) -> Result<DMatrix<f64>, FieldError> {
        self.validate_damping(damping)?;
        let mut c = DVector::zeros(self.n_dof());
        for (off, t, r) in [
            (
                CARRIER_DOF,
                damping.carrier_bearing_n_s_per_m,
                damping.carrier_torsional_n_s_per_m,
            ),
            (
                RING_DOF,
                damping.ring_bearing_n_s_per_m,
                damping.ring_torsional_n_s_per_m,
            ),
            (
                SUN_DOF,
                damping.sun_bearing_n_s_per_m,
                damping.sun_torsional_n_s_per_m,
            ),
        ] {
            c[off] = t;
            c[off + 1] = t;
            c[off + 2] = r;
        }
        Ok(DMatrix::from_diagonal(&c))
    }

    /// Total damping `C_m + C_b` (N s/m).
    #[cfg(test)]
    pub fn damping_matrix(&self, damping: &Damping) -> Result<DMatrix<f64>, FieldError> {
        Ok(self.mesh_damping_matrix(damping)? + self.bearing_damping_matrix(damping)?)
    }

    /// Load vector `T = [0, 0, T_c/r_c, 0, 0, T_r/r_r, 0, 0, T_s/r_s, 0, …]` (N) from external
    /// torques on carrier, ring and sun (N m).
    #[cfg(test)]
    pub fn load_vector(
        &self,
        carrier_torque_n_m: f64,
        ring_torque_n_m: f64,
        sun_torque_n_m: f64,
    ) -> Result<DVector<f64>, FieldError> {
        self.validate()?;
        check_finite("carrier_torque_n_m", carrier_torque_n_m)?;
        check_finite("ring_torque_n_m", ring_torque_n_m)?;
        check_finite("sun_torque_n_m", sun_torque_n_m)?;
        let mut t = DVector::zeros(self.n_dof());
        t[CARRIER_DOF + 2] = carrier_torque_n_m / self.carrier.radius_m;
        t[RING_DOF + 2] = ring_torque_n_m / self.ring.radius_m;
        t[SUN_DOF + 2] = sun_torque_n_m / self.sun.radius_m;
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(m: &DMatrix<f64>, r: usize, c: usize) -> DMatrix<f64> {
        m.view((r, c), (3, 3)).into_owned()
    }

    fn m3(rows: [[f64; 3]; 3]) -> DMatrix<f64> {
        DMatrix::from_fn(3, 3, |i, j| rows[i][j])
    }

    fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
        let d = (a - b).abs().max();
        assert!(d <= tol, "{what}: max diff {d}\n{a}\n{b}");
    }

    /// An unequal, non-symmetric test model: 1 or more planets at arbitrary angles, unequal
    /// meshes and pressure angles.
    fn odd_model(angles_deg: &[f64]) -> LinearModel {
        let n = angles_deg.len();
        let mut m = LinearModel::lin_parker_1999(n);
        m.planet_angles_rad = angles_deg.iter().map(|a| a.to_radians()).collect();
        m.sun_pressure_angle_rad = 22.0_f64.to_radians();
        m.ring_pressure_angle_rad = 18.5_f64.to_radians();
        m.sun_mesh_n_per_m = (0..n).map(|i| 4e8 + 1e7 * i as f64).collect();
        m.ring_mesh_n_per_m = (0..n).map(|i| 6e8 - 2e7 * i as f64).collect();
        m.planet.bearing_n_per_m = 1.3e8;
        m
    }

    /// LP99 blocks written out explicitly, not as outer products.
    #[test]
    fn rank1_assembly_equals_lp99_blocks() {
        let model = odd_model(&[37.0]);
        let k = model.matrices().unwrap().mesh_stiffness;
        let psi = model.planet_angles_rad[0];
        let (a_s, a_r) = (model.sun_pressure_angle_rad, model.ring_pressure_angle_rad);
        let (ksn, krn, kp) = (
            model.sun_mesh_n_per_m[0],
            model.ring_mesh_n_per_m[0],
            model.planet.bearing_n_per_m,
        );
        let (sp, cp) = psi.sin_cos();
        let (ss, cs) = (psi - a_s).sin_cos();
        let (sr, cr) = (psi + a_r).sin_cos();
        let (sas, cas) = a_s.sin_cos();
        let (sar, car) = a_r.sin_cos();

        let kc1 = m3([[1.0, 0.0, -sp], [0.0, 1.0, cp], [-sp, cp, 1.0]]) * kp;
        let kc2 = m3([[-cp, sp, 0.0], [-sp, -cp, 0.0], [0.0, -1.0, 0.0]]) * kp;
        let kc3 = m3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]) * kp;
        let ks1 = m3([
            [ss * ss, -ss * cs, -ss],
            [-ss * cs, cs * cs, cs],
            [-ss, cs, 1.0],
        ]) * ksn;
        let ks2 = m3([
            [ss * sas, ss * cas, -ss],
            [-cs * sas, -cs * cas, cs],
            [-sas, -cas, 1.0],
        ]) * ksn;
        let ks3 = m3([
            [sas * sas, sas * cas, -sas],
            [sas * cas, cas * cas, -cas],
            [-sas, -cas, 1.0],
        ]) * ksn;
        let kr1 = m3([
            [sr * sr, -sr * cr, -sr],
            [-sr * cr, cr * cr, cr],
            [-sr, cr, 1.0],
        ]) * krn;
        let kr2 = m3([
            [-sr * sar, sr * car, sr],
            [cr * sar, -cr * car, -cr],
            [sar, -car, -1.0],
        ]) * krn;
        let kr3 = m3([
            [sar * sar, -sar * car, -sar],
            [-sar * car, car * car, car],
            [-sar, car, 1.0],
        ]) * krn;

        let tol = 1e-6; // N/m, on entries of order 1e8
        let p = planet_dof(0);
        assert_close(&block(&k, CARRIER_DOF, CARRIER_DOF), &kc1, tol, "Kc1");
        assert_close(&block(&k, CARRIER_DOF, p), &kc2, tol, "Kc2");
        assert_close(&block(&k, p, CARRIER_DOF), &kc2.transpose(), tol, "Kc2ᵀ");
        assert_close(&block(&k, SUN_DOF, SUN_DOF), &ks1, tol, "Ks1");
        assert_close(&block(&k, SUN_DOF, p), &ks2, tol, "Ks2");
        assert_close(&block(&k, RING_DOF, RING_DOF), &kr1, tol, "Kr1");
        assert_close(&block(&k, RING_DOF, p), &kr2, tol, "Kr2");
        assert_close(&block(&k, p, p), &(kc3 + ks3 + kr3), tol, "Kc3+Ks3+Kr3");
        let zero = DMatrix::zeros(3, 3);
        for (a, b) in [
            (CARRIER_DOF, RING_DOF),
            (CARRIER_DOF, SUN_DOF),
            (RING_DOF, SUN_DOF),
        ] {
            assert_close(&block(&k, a, b), &zero, 0.0, "central-central coupling");
        }
    }

    /// Several planets: the central diagonal blocks are the sums over planets, planet-planet
    /// blocks vanish.
    #[test]
    fn multi_planet_structure() {
        let model = odd_model(&[0.0, 91.2, 182.4, 268.8]);
        let k = model.matrices().unwrap().mesh_stiffness;
        let mut sum_c = DMatrix::zeros(3, 3);
        for n in 0..4 {
            let mut one = model.clone();
            one.n_planets = 1;
            one.planet_angles_rad = vec![model.planet_angles_rad[n]];
            one.sun_mesh_n_per_m = vec![model.sun_mesh_n_per_m[n]];
            one.ring_mesh_n_per_m = vec![model.ring_mesh_n_per_m[n]];
            let k1 = one.matrices().unwrap().mesh_stiffness;
            sum_c += block(&k1, SUN_DOF, SUN_DOF);
            assert_close(
                &block(&k, SUN_DOF, planet_dof(n)),
                &block(&k1, SUN_DOF, planet_dof(0)),
                1e-6,
                "sun-planet block",
            );
            assert_close(
                &block(&k, planet_dof(n), planet_dof(n)),
                &block(&k1, planet_dof(0), planet_dof(0)),
                1e-6,
                "planet block",
            );
            for m in 0..4 {
                if m != n {
                    let b = block(&k, planet_dof(n), planet_dof(m));
                    assert_eq!(b.abs().max(), 0.0);
                }
            }
        }
        assert_close(&block(&k, SUN_DOF, SUN_DOF), &sum_c, 1e-6, "Σ Ks1");
    }

    #[test]
    fn matrices_symmetric_skew_and_psd() {
        let mut model = odd_model(&[0.0, 91.2, 182.4, 268.8]);
        model.carrier_speed_rad_per_s = 300.0;
        let s = model.matrices().unwrap();
        let k = s.stiffness();
        assert_close(&k, &k.transpose(), 0.0, "K symmetric");
        assert_close(&s.gyroscopic, &-s.gyroscopic.transpose(), 0.0, "G skew");
        // M^-1/2 K M^-1/2 is similar to M^-1 K; its eigenvalues must be >= 0.
        let ms = s.mass.diagonal().map(|m| 1.0 / m.sqrt());
        let kt = DMatrix::from_fn(k.nrows(), k.ncols(), |i, j| {
            ms[i] * s.static_stiffness()[(i, j)] * ms[j]
        });
        let ev = kt.symmetric_eigenvalues();
        let max = ev.max();
        assert!(ev.min() >= -1e-12 * max, "min eigenvalue {}", ev.min());
        assert_eq!(s.mass.nrows(), 21);
    }

    #[test]
    fn deflections_match_vectors_and_rigid_rotation() {
        let model = odd_model(&[10.0, 130.0, 250.0]);
        let dirs = model.spring_directions().unwrap();
        // With the ring fixed, turning the carrier (u_c = 1) with the planets riding on their
        // pins (η_n = 1) and rolling (u_n = −cos α_r), and the sun at u_s = cos α_s + cos α_r,
        // deforms no spring: the gear-train mechanism.
        let nd = model.n_dof();
        let mut q = DVector::zeros(nd);
        q[CARRIER_DOF + 2] = 1.0;
        for n in 0..3 {
            let p = planet_dof(n);
            q[p + 1] = 1.0; // η_n = u_c (tangential bearing undeformed)
        }
        let (ca_s, ca_r) = (
            model.sun_pressure_angle_rad.cos(),
            model.ring_pressure_angle_rad.cos(),
        );
        for n in 0..3 {
            q[planet_dof(n) + 2] = -ca_r;
        }
        q[SUN_DOF + 2] = ca_s + ca_r;
        for n in 0..3 {
            for v in [
                &dirs.sun_mesh[n],
                &dirs.ring_mesh[n],
                &dirs.bearing_radial[n],
                &dirs.bearing_tangential[n],
            ] {
                assert!(v.dot(&q).abs() < 1e-12);
            }
        }
        let k = model.matrices().unwrap().mesh_stiffness;
        assert!((k * &q).norm() < 1e-3);
        // Local form agrees with the full vector.
        let [vs, ..] = model.local_directions(1).unwrap();
        let c = [0.3, -0.2, 0.7];
        let p = [0.1, 0.5, -0.4];
        let mut qf = DVector::zeros(nd);
        for k in 0..3 {
            qf[SUN_DOF + k] = c[k];
            qf[planet_dof(1) + k] = p[k];
        }
        assert!((vs.deflection_m(c, p) - dirs.sun_mesh[1].dot(&qf)).abs() < 1e-15);
    }

    #[test]
    fn damping_matrices() {
        let model = odd_model(&[0.0, 120.0, 240.0]);
        let d = Damping {
            sun_mesh_n_s_per_m: vec![500.0, 600.0, 700.0],
            ring_mesh_n_s_per_m: vec![800.0; 3],
            planet_bearing_n_s_per_m: 100.0,
            carrier_bearing_n_s_per_m: 10.0,
            ring_bearing_n_s_per_m: 20.0,
            sun_bearing_n_s_per_m: 30.0,
            carrier_torsional_n_s_per_m: 1.0,
            ring_torsional_n_s_per_m: 2.0,
            sun_torsional_n_s_per_m: 3.0,
        };
        // Same form as K_m: replacing the stiffnesses by the coefficients gives C_m.
        let mut as_k = model.clone();
        as_k.sun_mesh_n_per_m = d.sun_mesh_n_s_per_m.clone();
        as_k.ring_mesh_n_per_m = d.ring_mesh_n_s_per_m.clone();
        as_k.planet.bearing_n_per_m = d.planet_bearing_n_s_per_m;
        let cm = model.mesh_damping_matrix(&d).unwrap();
        assert_close(&cm, &as_k.matrices().unwrap().mesh_stiffness, 0.0, "C_m");
        let c = model.damping_matrix(&d).unwrap();
        assert_eq!(c[(RING_DOF, RING_DOF)] - cm[(RING_DOF, RING_DOF)], 20.0);
        assert_eq!(
            c[(SUN_DOF + 2, SUN_DOF + 2)] - cm[(SUN_DOF + 2, SUN_DOF + 2)],
            3.0
        );
        let mut bad = d.clone();
        bad.ring_mesh_n_s_per_m.pop();
        let e = model.damping_matrix(&bad).unwrap_err();
        assert_eq!(e.path.to_string(), "ring_mesh_n_s_per_m");
    }

    #[test]
    fn inertia_conversion_and_load() {
        let c = CentralMember::with_inertia_kg_m2(5.0, 0.02, 0.1, 1e8, 0.0).unwrap();
        assert!((c.inertia_over_r2_kg - 2.0).abs() < 1e-12);
        assert!((c.inertia_kg_m2() - 0.02).abs() < 1e-15);
        let p = Planet::with_inertia_kg_m2(0.5, 2.5e-4, 0.025, 1e8).unwrap();
        assert!((p.inertia_over_r2_kg - 0.4).abs() < 1e-12);
        assert!(inertia_over_r2_kg(1.0, 0.0).is_err());
        let m = LinearModel::lin_parker_1999(3);
        let t = m.load_vector(0.0, 0.0, 10.0).unwrap();
        assert!((t[SUN_DOF + 2] - 10.0 / 0.0387).abs() < 1e-9);
    }

    fn field_of(e: FieldError) -> String {
        e.path.to_string()
    }

    #[test]
    fn errors_name_the_field() {
        let good = LinearModel::lin_parker_1999(4);
        good.validate().unwrap();
        type Mutation = Box<dyn Fn(&mut LinearModel)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (Box::new(|m| m.sun.mass_kg = 0.0), "sun.mass_kg"),
            (Box::new(|m| m.carrier.mass_kg = -1.0), "carrier.mass_kg"),
            (Box::new(|m| m.planet.mass_kg = f64::NAN), "planet.mass_kg"),
            (
                Box::new(|m| m.ring.inertia_over_r2_kg = f64::NAN),
                "ring.inertia_over_r2_kg",
            ),
            (
                Box::new(|m| m.planet.inertia_over_r2_kg = 0.0),
                "planet.inertia_over_r2_kg",
            ),
            (
                Box::new(|m| m.sun_mesh_n_per_m.push(1e8)),
                "sun_mesh_n_per_m",
            ),
            (
                Box::new(|m| m.ring_mesh_n_per_m[2] = f64::INFINITY),
                "ring_mesh_n_per_m[2]",
            ),
            (
                Box::new(|m| m.planet_angles_rad.truncate(3)),
                "planet_angles_rad",
            ),
            (
                Box::new(|m| m.planet_angles_rad[1] = f64::NAN),
                "planet_angles_rad[1]",
            ),
            (
                Box::new(|m| m.ring.bearing_n_per_m = -5.0),
                "ring.bearing_n_per_m",
            ),
            (
                Box::new(|m| m.sun_pressure_angle_rad = 2.0),
                "sun_pressure_angle_rad",
            ),
            (
                Box::new(|m| m.carrier_speed_rad_per_s = f64::NAN),
                "carrier_speed_rad_per_s",
            ),
            (Box::new(|m| m.n_planets = 0), "n_planets"),
        ];
        for (mutate, field) in cases {
            let mut m = good.clone();
            mutate(&mut m);
            assert_eq!(field_of(m.validate().unwrap_err()), field);
            assert_eq!(field_of(m.matrices().unwrap_err()), field);
        }
        assert_eq!(
            field_of(good.local_directions(4).unwrap_err()),
            "planet index"
        );
    }

    #[test]
    fn serde_round_trip() {
        let m = LinearModel::cooley_parker_2012(3);
        let s = serde_json::to_string(&m).unwrap();
        let back: LinearModel = serde_json::from_str(&s).unwrap();
        assert_eq!(m, back);
    }
}
