//! Shared helpers of the integration tests: synthetic rig records with known content and a
//! runner for the `motorgear` binary.

#![allow(dead_code)]

pub mod browser;
pub mod openapi_docs;
pub mod pg;
pub mod records;
pub mod server;
pub mod short_records;
pub mod spec;

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Output of one run of the binary.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `motorgear` with `args`.
pub fn motorgear(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(args)
        .output()
        .expect("the binary runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test file");
    p
}

/// The repository's copy of a real rig record.
pub fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A synthetic planetary-gear record: sun shaft at `sun_hz` with ±`fluct` speed fluctuation,
/// a 60-pulse sun encoder, and a vibration made of the planet mesh (order 24 of the planet
/// spin relative to the carrier), a planet-periodic impulse of height `impulse` (a tooth
/// fault), and a little noise. Columns `time,vib,enc`.
pub struct Synthetic {
    pub fs: f64,
    pub seconds: f64,
    pub sun_hz: f64,
    pub fluct: f64,
    pub impulse: f64,
    pub seed: u64,
}

impl Synthetic {
    /// The sun angle (rad) at time t.
    pub fn sun_angle(&self, t: f64) -> f64 {
        let fm = 0.7;
        TAU * self.sun_hz * t + self.sun_hz * self.fluct / fm * (1.0 - (TAU * fm * t).cos())
    }

    /// The vibration as a function of the planet's angle relative to the carrier.
    pub fn planet_waveform(&self, th: f64) -> f64 {
        let local = th.rem_euclid(TAU);
        (24.0 * th).sin()
            + 0.4 * (48.0 * th + 0.5).sin()
            + 0.3 * th.cos()
            + self.impulse * (-((local - 3.0) / 0.02).powi(2)).exp()
    }

    /// CSV text of the record.
    pub fn csv(&self) -> String {
        let ratio = 13.0 * 62.0 / (24.0 * 75.0);
        let n = (self.fs * self.seconds) as usize;
        let mut s = String::with_capacity(n * 32);
        s.push_str("time,vib,enc\n");
        let mut state = self.seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        for i in 0..n {
            let t = i as f64 / self.fs;
            let a = self.sun_angle(t);
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.05;
            let v = self.planet_waveform(ratio * a) + noise;
            let enc = if (a / TAU * 60.0).fract() < 0.5 { 1 } else { 0 };
            let _ = writeln!(s, "{t:.7},{v:.6},{enc}");
        }
        s
    }
}
