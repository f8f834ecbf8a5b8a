//! The three-phase supply: balanced sinusoidal voltages of any amplitude and frequency,
//! with constant-V/f scaling from the rating by default (the paper runs its motor from a
//! 30 Hz supply, section 4: 415 V · 30/50 = 249 V at the same flux).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use std::ops::Bound::{Excluded, Included};

use super::design::{Connection, MotorDesign};
use crate::field_error::{in_range, FieldError};

/// The supply of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Supply {
    /// Supply frequency f₁ (Hz).
    pub frequency_hz: f64,
    /// Line voltage (V rms); `None` = the rated voltage scaled by f₁/f_rated (constant V/f).
    pub line_voltage_v: Option<f64>,
}

impl Default for Supply {
    fn default() -> Self {
        Supply {
            frequency_hz: 30.0,
            line_voltage_v: None,
        }
    }
}

impl Supply {
    /// Line voltage (V rms) for a design.
    pub fn line_voltage(&self, design: &MotorDesign) -> f64 {
        self.line_voltage_v
            .unwrap_or(design.rated_voltage_v * self.frequency_hz / design.rated_frequency_hz)
    }

    /// Voltage across one phase winding (V rms) for the design's connection.
    pub fn phase_voltage(&self, design: &MotorDesign) -> f64 {
        design.connection.phase_voltage(self.line_voltage(design))
    }

    /// Checks the ranges, naming the member of the supply (`frequency_hz`).
    pub fn validate(&self, design: &MotorDesign) -> Result<(), FieldError> {
        in_range(
            "frequency_hz",
            self.frequency_hz,
            (Excluded(0.5), Included(400.0)),
            "(0.5, 400] Hz",
        )?;
        let v = self.line_voltage(design);
        if !(v.is_finite() && v > 0.0 && v <= 3.0 * design.rated_voltage_v) {
            return Err(FieldError::new(
                "line_voltage_v",
                format!(
                    "must be positive and at most three times the rated {} V, got {v}",
                    design.rated_voltage_v
                ),
            ));
        }
        Ok(())
    }
}

/// The voltages across the three phase windings at time t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseVoltages {
    amplitude: f64,
    omega: f64,
}

impl PhaseVoltages {
    /// For a design's connection: delta windings see the line voltage, star windings the
    /// line-to-neutral voltage (the isolated neutral is a constraint of the machine model).
    pub fn new(supply: &Supply, design: &MotorDesign) -> PhaseVoltages {
        PhaseVoltages {
            amplitude: 2f64.sqrt() * supply.phase_voltage(design),
            omega: 2.0 * PI * supply.frequency_hz,
        }
    }

    /// Writes v_a, v_b, v_c (V) at t (s): positive sequence, v_x = V̂ cos(ω t − 2π x/3).
    #[inline]
    pub fn at(&self, t: f64, out: &mut [f64; 3]) {
        let (s, c) = (self.omega * t).sin_cos();
        // cos(a − 2π/3) = c cos 120° + s sin 120°, cos(a + 2π/3) = c cos 120° − s sin 120°.
        let h = 0.5 * 3f64.sqrt();
        out[0] = self.amplitude * c;
        out[1] = self.amplitude * (-0.5 * c + h * s);
        out[2] = self.amplitude * (-0.5 * c - h * s);
    }
}

/// Line currents (A) from phase currents: delta i_A = i_a − i_c (phase a is connected
/// between lines A and B, c between C and A), star i_A = i_a.
#[inline]
pub fn line_currents(connection: Connection, phase: [f64; 3]) -> [f64; 3] {
    match connection {
        Connection::Delta => [
            phase[0] - phase[2],
            phase[1] - phase[0],
            phase[2] - phase[1],
        ],
        Connection::Star => phase,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v_over_f_and_balanced_voltages() {
        let d = MotorDesign::default();
        let s = Supply::default();
        assert!((s.line_voltage(&d) - 249.0).abs() < 1e-9);
        let v = PhaseVoltages::new(&s, &d);
        let mut out = [0.0; 3];
        for k in 0..50 {
            v.at(k as f64 * 1e-3, &mut out);
            assert!(out.iter().sum::<f64>().abs() < 1e-9);
        }
        // b lags a by a third of a period.
        v.at(0.0, &mut out);
        let a0 = out[0];
        v.at(1.0 / 90.0, &mut out);
        assert!((out[1] - a0).abs() < 1e-9);
        assert!(Supply {
            frequency_hz: 0.0,
            ..Supply::default()
        }
        .validate(&d)
        .is_err());
    }
}
