//! The squirrel cage as circuits: R rotor loops, each around one rotor tooth, formed by two
//! adjacent bars and the end-ring segments between them (paper eq 1), with broken and
//! partially broken bars.
//!
//! # Loop equations (eq 1)
//! Bar j lies between rotor teeth j−1 and j and carries i_j − i_{j−1}. Loop j's voltage
//! balance is
//!
//! dλ_j/dt = −r_b,j (i_j − i_{j−1}) − r_b,j+1 (i_j − i_{j+1}) − (r_fe,j + r_be,j) i_j,
//!
//! which is eq 1 with the front and back end-ring loop currents i_fe = i_be = 0. Those two
//! loops are dropped because, with uniform end rings, they are exactly decoupled: a common
//! current in every loop drives no air-gap flux (the uniform rotor MMF test in
//! `permeance_network`) and cancels in every bar, so nothing excites the ring circulation.
//!
//! # Faults
//! - A **partially broken** bar has its resistance multiplied by a factor ≥ 1 (a cracked or
//!   porous bar). Large factors make the bar's current mode fast (time constant ≈ slot
//!   leakage inductance / bar resistance); the integrator subdivides its step for it, and a
//!   factor so large that it would need more than [`MAX_SUBSTEPS`] substeps is refused with
//!   the advice to declare the bar broken.
//! - A **broken** (open) bar carries no current at all: i_j = i_{j−1}. This is a constraint,
//!   not a large resistance, so it costs nothing in step size: the two loops merge into one
//!   around two teeth, and the voltage across the break is its Lagrange multiplier (see
//!   `induction_motor`).

use serde::{Deserialize, Serialize};

use super::design::MotorDesign;
use crate::field_error::FieldError;

/// Largest number of electrical substeps per motor step the fault handling may ask for.
pub const MAX_SUBSTEPS: usize = 64;

/// One damaged bar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarFault {
    /// Bar index, 0 to R−1.
    pub bar: usize,
    /// Resistance multiplier of a partially broken bar (≥ 1); absent or null = broken
    /// (open circuit).
    #[serde(default)]
    pub resistance_factor: Option<f64>,
}

/// The cage's circuit data.
#[derive(Debug, Clone, PartialEq)]
pub struct Cage {
    /// Resistance of each bar (Ω); broken bars keep their healthy value (their current is
    /// constrained to zero, so it never matters).
    pub bar_resistance_ohm: Vec<f64>,
    /// Resistance of one end-ring segment (Ω).
    pub end_ring_segment_ohm: f64,
    /// Broken (open) bars, ascending.
    pub broken: Vec<usize>,
}

impl Cage {
    /// The cage of a validated design with the given faults; an error names the fault by
    /// its place in `bar_faults`.
    pub fn new(design: &MotorDesign, faults: &[BarFault]) -> Result<Cage, FieldError> {
        let nr = design.rotor_bars;
        let mut bar_resistance_ohm = vec![design.bar_resistance_ohm(); nr];
        let mut broken = Vec::new();
        let mut seen = vec![false; nr];
        for (i, f) in faults.iter().enumerate() {
            if f.bar >= nr {
                return Err(FieldError::new(
                    "bar",
                    format!("{} is not a bar of this rotor (0 to {})", f.bar, nr - 1),
                )
                .in_list("bar_faults", i));
            }
            if seen[f.bar] {
                return Err(
                    FieldError::new("bar", format!("bar {} is listed twice", f.bar))
                        .in_list("bar_faults", i),
                );
            }
            seen[f.bar] = true;
            match f.resistance_factor {
                None => broken.push(f.bar),
                Some(k) if k.is_finite() && k >= 1.0 => bar_resistance_ohm[f.bar] *= k,
                Some(k) => {
                    return Err(FieldError::new(
                        "resistance_factor",
                        format!("must be a finite number ≥ 1 (omit it for a broken bar), got {k}"),
                    )
                    .in_list("bar_faults", i))
                }
            }
        }
        if broken.len() + 1 >= nr {
            return Err(FieldError::new(
                "bar_faults",
                format!("{} of {nr} bars broken leaves no cage", broken.len()),
            ));
        }
        broken.sort_unstable();
        Ok(Cage {
            bar_resistance_ohm,
            end_ring_segment_ohm: design.end_ring_segment_resistance_ohm(),
            broken,
        })
    }

    /// Resistive voltage drop of every loop, written into `out` for loop currents `i`.
    #[inline]
    pub fn loop_drops(&self, i: &[f64], out: &mut [f64]) {
        let nr = i.len();
        let ring = 2.0 * self.end_ring_segment_ohm;
        for j in 0..nr {
            let prev = if j == 0 { nr - 1 } else { j - 1 };
            let next = if j + 1 == nr { 0 } else { j + 1 };
            out[j] = self.bar_resistance_ohm[j] * (i[j] - i[prev])
                + self.bar_resistance_ohm[next] * (i[j] - i[next])
                + ring * i[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_are_validated_and_a_common_current_meets_only_the_rings() {
        let d = MotorDesign::default();
        let c = Cage::new(&d, &[]).unwrap();
        let i = vec![3.0; d.rotor_bars];
        let mut out = vec![0.0; d.rotor_bars];
        c.loop_drops(&i, &mut out);
        for o in out {
            assert!((o - 6.0 * c.end_ring_segment_ohm).abs() < 1e-15);
        }
        let bad = |f: Vec<BarFault>| Cage::new(&d, &f).unwrap_err().path.to_string();
        assert!(
            bad(vec![BarFault {
                bar: 40,
                resistance_factor: None
            }]) == "bar_faults[0].bar"
        );
        assert!(
            bad(vec![BarFault {
                bar: 1,
                resistance_factor: Some(0.5)
            }]) == "bar_faults[0].resistance_factor"
        );
        let c = Cage::new(
            &d,
            &[
                BarFault {
                    bar: 5,
                    resistance_factor: None,
                },
                BarFault {
                    bar: 2,
                    resistance_factor: Some(4.0),
                },
            ],
        )
        .unwrap();
        assert_eq!(c.broken, vec![5]);
        assert!((c.bar_resistance_ohm[2] / d.bar_resistance_ohm() - 4.0).abs() < 1e-12);
    }
}
