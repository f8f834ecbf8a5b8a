//! The induction motor as the torque source of the gear integrator (the co-simulation of
//! [`Drive`]): per output interval the gear runs with the motor torque held at its
//! extrapolated midpoint value, then the motor's electrical states advance over the same
//! interval with the rotor angle following the gear's motor-rotor rotation (cubic Hermite
//! between the interval's ends, from angle and speed), and the torque is updated.

use crate::gear::simulation::{Drive, SimulationError};
use crate::motor::induction_motor::{InductionMotor, MotorError, MotorScratch};

/// Recorded channels: i_a, i_b, i_c (line currents, A), torque_em (N m), motor_speed_hz.
pub const CHANNELS: usize = 5;

/// The motor with its states.
pub struct MotorDrive<'a> {
    motor: &'a InductionMotor,
    s: Vec<f64>,
    sc: MotorScratch,
    substeps: usize,
    /// Supply time at the run's t = 0 (the magnetising time).
    supply_offset_s: f64,
    torque: f64,
    previous_torque: f64,
    channels: [f64; CHANNELS],
}

impl<'a> MotorDrive<'a> {
    /// Magnetises the motor at constant speed `speed_rad_s` for `magnetise_s`, arriving at
    /// rotor angle `angle_rad` at the run's start, with electrical steps of `step_s` (the
    /// run's output interval).
    pub fn magnetised(
        motor: &'a InductionMotor,
        speed_rad_s: f64,
        angle_rad: f64,
        magnetise_s: f64,
        step_s: f64,
    ) -> Result<MotorDrive<'a>, MotorError> {
        let substeps = motor.substeps_for(step_s)?;
        let mut s = vec![0.0; motor.circuits()];
        let mut sc = motor.scratch();
        let steps = (magnetise_s / step_s).ceil() as usize;
        let total = steps as f64 * step_s;
        let theta = move |t: f64| angle_rad - speed_rad_s * (total - t);
        for k in 0..steps {
            motor.advance(&mut s, k as f64 * step_s, step_s, substeps, &theta, &mut sc);
        }
        if !s.iter().all(|x| x.is_finite()) {
            return Err(MotorError("the motor diverged while magnetising".into()));
        }
        let mut drive = MotorDrive {
            motor,
            s,
            sc,
            substeps,
            supply_offset_s: total,
            torque: 0.0,
            previous_torque: 0.0,
            channels: [0.0; CHANNELS],
        };
        drive.update(angle_rad, speed_rad_s);
        drive.previous_torque = drive.torque;
        Ok(drive)
    }

    fn update(&mut self, angle: f64, speed: f64) {
        self.motor.currents(angle, &self.s, &mut self.sc);
        self.previous_torque = self.torque;
        self.torque = self.motor.torque_of_last(&mut self.sc);
        let il = self.motor.line_currents(&self.sc);
        self.channels = [
            il[0],
            il[1],
            il[2],
            self.torque,
            speed / (2.0 * std::f64::consts::PI),
        ];
    }
}

impl Drive for MotorDrive<'_> {
    fn interval_torque(&self) -> f64 {
        1.5 * self.torque - 0.5 * self.previous_torque
    }

    fn advance(
        &mut self,
        t: f64,
        h: f64,
        start: (f64, f64),
        end: (f64, f64),
    ) -> Result<(), SimulationError> {
        let t0 = self.supply_offset_s + t;
        let ((a0, w0), (a1, w1)) = (start, end);
        let theta = move |tt: f64| {
            let x = ((tt - t0) / h).clamp(0.0, 1.0);
            let (x2, x3) = (x * x, x * x * x);
            (2.0 * x3 - 3.0 * x2 + 1.0) * a0
                + (x3 - 2.0 * x2 + x) * h * w0
                + (-2.0 * x3 + 3.0 * x2) * a1
                + (x3 - x2) * h * w1
        };
        self.motor
            .advance(&mut self.s, t0, h, self.substeps, &theta, &mut self.sc);
        if !self.s.iter().all(|x| x.is_finite()) {
            return Err(SimulationError::Diverged { time_s: t + h });
        }
        self.update(a1, w1);
        Ok(())
    }

    fn channels(&self) -> &[f64] {
        &self.channels
    }
}
