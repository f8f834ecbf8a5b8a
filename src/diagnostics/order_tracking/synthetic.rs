//! Synthetic planetary records with a known angle, and the tracker's accuracy on them.
//!
//! The record: the paper's stage seen on the sun (mesh order Z_s·Z_r/(Z_s+Z_r) = 10.7467,
//! carrier order 13/75, four planets), sampled at 10 kHz with the sun near 15 Hz (667 samples
//! per revolution), 4 s long. It holds the mesh and its second harmonic, amplitude-modulated
//! by the planets' passing (sidebands ±4 carrier orders), a sun line, a sun-synchronous
//! fault (a narrow bump once per sun revolution, which FM4 and M6A see), two
//! non-synchronous tones fixed in time, and white Gaussian noise.

use std::f64::consts::TAU;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::failure::TrackFailure;
use super::params::TrackParams;
use super::tracker::{track_angle, TrackedAngle};
use crate::diagnostics::asa::synchronous_average;
use crate::diagnostics::encoder::{angle_track, EncoderInput};
use crate::diagnostics::indicators::record_indicators;
use crate::diagnostics::residual::{decompose, OrderFilter};

const FS: f64 = 10_000.0;
const SUN_HZ: f64 = 15.0;
const LEN: usize = 40_000;
const MESH: f64 = 13.0 * 62.0 / 75.0;
const CARRIER: f64 = 13.0 / 75.0;

/// The stage's tracking parameters at the nominal speed.
pub fn paper_params() -> TrackParams {
    TrackParams {
        nominal_period: FS / SUN_HZ,
        order: MESH,
        speed_range: 0.2,
        sideband_spacing: CARRIER,
        pass_spacing: 4.0 * CARRIER,
    }
}

/// A record and its true sun angle (rad), for a speed `speed(t)` relative to nominal.
pub fn planetary(speed: impl Fn(f64) -> f64, noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let normal = Normal::new(0.0, noise.max(1e-300)).unwrap_or(Normal::new(0.0, 1.0).unwrap());
    let mut theta = Vec::with_capacity(LEN);
    let mut acc = 0.0;
    let mut prev = speed(0.0);
    for n in 0..LEN {
        let now = speed(n as f64 / FS);
        if n > 0 {
            acc += TAU * SUN_HZ / FS * 0.5 * (prev + now);
        }
        prev = now;
        theta.push(acc);
    }
    let x = theta
        .iter()
        .enumerate()
        .map(|(n, &th)| {
            let mesh = MESH * th;
            let pass = 1.0 + 0.2 * (4.0 * CARRIER * th).cos();
            let bump = (-((th.rem_euclid(TAU) - 2.0) / 0.05).powi(2)).exp();
            let t = n as f64 / FS;
            pass * (mesh.sin() + 0.4 * (2.0 * mesh + 0.3).cos())
                + 0.1 * (th + 1.0).sin()
                + bump
                + 0.5 * (TAU * 310.0 * t).sin()
                + 0.3 * (TAU * 41.0 * t + 0.7).sin()
                + if noise > 0.0 {
                    normal.sample(&mut rng)
                } else {
                    0.0
                }
        })
        .collect();
    (x, theta)
}

/// RMS of the tracked angle's error, in mesh periods, its mean (the arbitrary origin) removed.
pub fn rms_error_mesh_periods(tracked: &[f64], truth: &[f64]) -> f64 {
    let n = tracked.len() as f64;
    let mean = tracked.iter().zip(truth).map(|(a, b)| a - b).sum::<f64>() / n;
    let ms = tracked
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b - mean).powi(2))
        .sum::<f64>()
        / n;
    ms.sqrt() * MESH / TAU
}

/// FM4 and M6A of the sun average formed on `angle`.
pub fn fm4_m6a(x: &[f64], angle: &[f64]) -> (f64, f64) {
    let track = angle_track(EncoderInput::AngleSamples(angle), x.len()).unwrap();
    let avg = synchronous_average(&[x], &track, 1.0, None, &|| false).unwrap();
    let dec = decompose(&avg.averages[0], &OrderFilter::paper(MESH)).unwrap();
    let (ind, _) = record_indicators(x, &avg.averages[0], &dec);
    (ind.get("fm4").unwrap(), ind.get("m6a").unwrap())
}

/// One case: tracked angle error (mesh periods), and FM4, M6A on the tracked and the true
/// angle.
pub fn case(speed: impl Fn(f64) -> f64) -> (TrackedAngle, f64, (f64, f64), (f64, f64)) {
    let (x, truth) = planetary(speed, 0.3, 7);
    let t = track_angle(&[&x], &paper_params()).unwrap();
    let err = rms_error_mesh_periods(&t.angle, &truth);
    let tracked = fm4_m6a(&x, &t.angle);
    let exact = fm4_m6a(&x, &truth);
    (t, err, tracked, exact)
}

/// A speed relative to nominal as a function of time (s).
pub type SpeedProfile = fn(f64) -> f64;

/// The speed profiles of the accuracy table: ±1 % slow drift, ±6 % wobble at 0.5 Hz, a
/// ramp from −15 % to +15 %, and a 0.3 % ripple at 3 Hz (2·s·f₁ of a 50 Hz motor at 3 % slip).
pub fn profiles() -> [(&'static str, SpeedProfile); 4] {
    [
        ("±1 % drift", |t| 1.0 + 0.01 * (TAU * 0.25 * t).sin()),
        ("±6 % wobble", |t| 1.0 + 0.06 * (TAU * 0.5 * t).sin()),
        ("±15 % ramp", |t| 0.85 + 0.3 * t / 4.0),
        ("2sf1 ripple", |t| 1.0 + 0.003 * (TAU * 3.0 * t).sin()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn tracked_angles_are_within_a_fiftieth_of_a_mesh_period() {
        for (name, speed) in profiles() {
            let (t, err, tracked, exact) = case(speed);
            let (x, truth) = planetary(speed, 0.3, 7);
            let period = truth.len() as f64 * TAU / truth[truth.len() - 1];
            let constant: Vec<f64> = (0..x.len()).map(|n| TAU * n as f64 / period).collect();
            eprintln!(
                "| {name} | {err:.4} | {:.2} / {:.2} | {:.0} / {:.0} | {:.2} | {:.1} | {:.3} | {} |",
                tracked.0, exact.0, tracked.1, exact.1, fm4_m6a(&x, &constant).0, t.band_snr_db, t.jitter_rad, t.iterations
            );
            assert!(err < 0.02, "{name}: {err} mesh periods, {t:?}");
            let rel = |a: f64, b: f64| (a - b).abs() / b;
            assert!(
                rel(tracked.0, exact.0) < 0.03 && rel(tracked.1, exact.1) < 0.05,
                "{name}: FM4, M6A {tracked:?} against {exact:?}"
            );
            assert!(t.band_snr_db > 20.0 && t.jitter_rad < 0.2, "{name}: {t:?}");
        }
    }

    #[test]
    fn a_constant_period_fails_where_the_track_holds() {
        // The ±6 % wobble averaged over one constant period loses the fault.
        let (x, truth) = planetary(profiles()[1].1, 0.3, 7);
        let period = truth.len() as f64 * TAU / truth[truth.len() - 1];
        let constant: Vec<f64> = (0..x.len()).map(|n| TAU * n as f64 / period).collect();
        let (fm4_constant, _) = fm4_m6a(&x, &constant);
        let (fm4_true, _) = fm4_m6a(&x, &truth);
        assert!(fm4_constant < 0.5 * fm4_true, "{fm4_constant} {fm4_true}");
    }

    #[test]
    fn failures_are_typed() {
        let p = paper_params();
        let (x, _) = planetary(|_| 1.0, 0.3, 3);
        // No line at order 7.3.
        let none = TrackParams {
            order: 7.3,
            speed_range: 0.05,
            ..p
        };
        assert!(matches!(
            track_angle(&[&x], &none),
            Err(TrackFailure::NoLine { .. })
        ));
        // Two equal lines 15 % apart.
        let two: Vec<f64> = (0..LEN)
            .map(|n| {
                let th = TAU * n as f64 * SUN_HZ / FS;
                (MESH * th).sin() + (1.15 * MESH * th + 0.5).sin()
            })
            .collect();
        assert!(matches!(
            track_angle(&[&two], &p),
            Err(TrackFailure::CompetingLines { .. })
        ));
        // White noise.
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        let noise: Vec<f64> = (0..LEN).map(|_| rng.gen::<f64>() - 0.5).collect();
        assert!(matches!(
            track_angle(&[&noise], &p),
            Err(TrackFailure::NoLine { .. } | TrackFailure::TooLittleSnr { .. })
        ));
        // Nonsense parameters.
        assert!(matches!(
            track_angle(
                &[&noise],
                &TrackParams {
                    speed_range: 0.0,
                    ..p
                }
            ),
            Err(TrackFailure::BadParameter(_))
        ));
        assert!(matches!(
            track_angle(&[&noise[..500]], &p),
            Err(TrackFailure::TooShort { .. })
        ));
    }
}
