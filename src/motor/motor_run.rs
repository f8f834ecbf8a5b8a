//! The motor alone: at a prescribed speed (for the torque-speed curve and current spectra)
//! or with its rotor inertia against a load torque (speed settles where torques balance).
//!
//! Electrical and mechanical states advance together in one classical Runge-Kutta step per
//! sample interval (subdivided as the electrical stiffness requires, see
//! `induction_motor`). The electrical states start from zero (an unmagnetised machine
//! switched on at full voltage). Switched on at speed with a free rotor, that machine
//! rings for seconds (the direct-on-line transient: the stator flux's DC offset brakes and
//! drives the rotor in turn); `hold_speed_s` keeps the speed at its initial value while the
//! flux builds up, as the coupled simulation does, and `settle_s` (which includes it) lets
//! the rest decay before recording.

use super::induction_motor::{InductionMotor, MotorError};

/// The motor's mechanical side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mechanics {
    /// The rotor turns at exactly this speed (Hz).
    PrescribedSpeed(f64),
    /// J ω̇ = T_e − T_load − c ω, starting at `initial_speed_hz`.
    Load {
        /// Rotor plus load inertia (kg m²).
        inertia_kg_m2: f64,
        /// Constant load torque (N m).
        load_torque_n_m: f64,
        /// Viscous load (N m s/rad).
        damping_n_m_s: f64,
        /// Speed at t = 0 (Hz).
        initial_speed_hz: f64,
    },
}

/// How long and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorRunSettings {
    /// Mechanical side.
    pub mechanics: Mechanics,
    /// Time simulated before recording (s).
    pub settle_s: f64,
    /// Time at the start during which a loaded rotor is held at its initial speed (s).
    pub hold_speed_s: f64,
    /// Recorded time (s).
    pub duration_s: f64,
    /// Sample rate (Hz); one Runge-Kutta step (or more, see above) per sample.
    pub sample_rate_hz: f64,
}

/// Recorded series of a motor run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotorRecord {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Line currents i_a, i_b, i_c (A).
    pub line_current_a: [Vec<f64>; 3],
    /// Electromagnetic torque (N m).
    pub torque_n_m: Vec<f64>,
    /// Rotor speed (Hz).
    pub speed_hz: Vec<f64>,
}

/// Runs the motor alone.
pub fn run_motor(
    motor: &InductionMotor,
    settings: &MotorRunSettings,
) -> Result<MotorRecord, MotorError> {
    let fs = settings.sample_rate_hz;
    if !(fs.is_finite() && (100.0..=1e6).contains(&fs)) {
        return Err(MotorError(format!(
            "sample_rate_hz: must be in [100, 1e6] Hz, got {fs}"
        )));
    }
    for (name, v) in [
        ("settle_s", settings.settle_s),
        ("duration_s", settings.duration_s),
    ] {
        if !(v.is_finite() && (0.0..=600.0).contains(&v)) {
            return Err(MotorError(format!(
                "{name}: must be in [0, 600] s, got {v}"
            )));
        }
    }
    let h = 1.0 / fs;
    let sub = motor.substeps_for(h)?;
    let dt = h / sub as f64;
    let n = motor.circuits();
    let mut s = vec![0.0; n];
    let mut theta = 0.0;
    let (inertia, load, damping, prescribed, mut omega) = match settings.mechanics {
        Mechanics::PrescribedSpeed(f) => (1.0, 0.0, 0.0, true, 2.0 * std::f64::consts::PI * f),
        Mechanics::Load {
            inertia_kg_m2,
            load_torque_n_m,
            damping_n_m_s,
            initial_speed_hz,
        } => {
            if !(inertia_kg_m2.is_finite() && inertia_kg_m2 > 0.0) {
                return Err(MotorError(format!(
                    "inertia_kg_m2: must be positive, got {inertia_kg_m2}"
                )));
            }
            (
                inertia_kg_m2,
                load_torque_n_m,
                damping_n_m_s,
                false,
                2.0 * std::f64::consts::PI * initial_speed_hz,
            )
        }
    };
    let settle = (settings.settle_s * fs).round() as usize;
    let record = (settings.duration_s * fs).round() as usize;
    let mut out = MotorRecord {
        sample_rate_hz: fs,
        ..MotorRecord::default()
    };
    let mut sc = motor.scratch();
    let mut ks = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut tmp = vec![0.0; n];
    let mut t = 0.0;
    // State derivative: (ds, θ̇, ω̇); leaves currents and torque of that point.
    let hold_until = settings.hold_speed_s;
    let eval = |t: f64,
                th: f64,
                om: f64,
                s: &[f64],
                ds: &mut [f64],
                sc: &mut super::induction_motor::MotorScratch|
     -> (f64, f64) {
        motor.derivative(t, th, s, ds, sc);
        let te = motor.torque_of_last(sc);
        let acc = if prescribed || t < hold_until {
            0.0
        } else {
            (te - load - damping * om) / inertia
        };
        (om, acc)
    };
    for sample in 0..settle + record {
        if sample >= settle {
            motor.currents(theta, &s, &mut sc);
            let te = motor.torque_of_last(&mut sc);
            let il = motor.line_currents(&sc);
            for (x, v) in out.line_current_a.iter_mut().zip(il) {
                x.push(v);
            }
            out.torque_n_m.push(te);
            out.speed_hz.push(omega / (2.0 * std::f64::consts::PI));
        }
        for _ in 0..sub {
            let (d1, a1) = eval(t, theta, omega, &s, &mut ks[0], &mut sc);
            for i in 0..n {
                tmp[i] = s[i] + 0.5 * dt * ks[0][i];
            }
            let (th2, om2) = (theta + 0.5 * dt * d1, omega + 0.5 * dt * a1);
            let (d2, a2) = eval(t + 0.5 * dt, th2, om2, &tmp, &mut ks[1], &mut sc);
            for i in 0..n {
                tmp[i] = s[i] + 0.5 * dt * ks[1][i];
            }
            let (th3, om3) = (theta + 0.5 * dt * d2, omega + 0.5 * dt * a2);
            let (d3, a3) = eval(t + 0.5 * dt, th3, om3, &tmp, &mut ks[2], &mut sc);
            for i in 0..n {
                tmp[i] = s[i] + dt * ks[2][i];
            }
            let (th4, om4) = (theta + dt * d3, omega + dt * a3);
            let (d4, a4) = eval(t + dt, th4, om4, &tmp, &mut ks[3], &mut sc);
            for i in 0..n {
                s[i] += dt / 6.0 * (ks[0][i] + 2.0 * ks[1][i] + 2.0 * ks[2][i] + ks[3][i]);
            }
            theta += dt / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
            omega += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            t += dt;
        }
        if !s.iter().all(|x| x.is_finite()) || !omega.is_finite() {
            return Err(MotorError(format!(
                "the motor integration diverged at t = {t:.6} s"
            )));
        }
    }
    Ok(out)
}
