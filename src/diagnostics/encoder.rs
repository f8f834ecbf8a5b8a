//! Encoder signals to shaft angle: the angle of the encoder's shaft (rad) at every sample of
//! the vibration record, which the angular-synchronous average resamples against.
//!
//! Time is measured in *samples* of the vibration record (sample `n` is at time `n`), so the
//! same code serves records with and without a known sample rate. Supported encoders:
//! - a pulse waveform at the signal's rate (tachometer or incremental encoder, `ppr` pulses per
//!   revolution): rising edges found with hysteresis, sub-sample edge times by linear
//!   interpolation of the mid-level crossing; angle between pulses by a cubic spline;
//! - pulse times (from a separate file, already converted to sample units);
//! - an angle signal at the signal's rate (rad, wrapped or unwrapped);
//! - angle knots at their own rate (a separate file), interpolated by a cubic spline;
//! - a speed signal (Hz) at the signal's rate, integrated with the trapezoidal rule;
//! - a constant period (no encoder: nominal or estimated period in samples).

use std::f64::consts::TAU;

use super::spline::MonotoneCurve;

/// The encoder measurement, in the vibration record's sample units.
#[derive(Debug, Clone, Copy)]
pub enum EncoderInput<'a> {
    /// Pulse waveform sampled with the signal; `ppr` pulses per revolution.
    PulseWaveform {
        /// The waveform.
        samples: &'a [f64],
        /// Pulses per revolution.
        ppr: u32,
    },
    /// Pulse instants in sample units (strictly increasing), `ppr` pulses per revolution.
    PulseTimes {
        /// Instants (samples).
        times: &'a [f64],
        /// Pulses per revolution.
        ppr: u32,
    },
    /// Shaft angle (rad) at every signal sample, wrapped to ±π or [0, 2π) or unwrapped.
    AngleSamples(&'a [f64]),
    /// Shaft angle (rad) at instants of its own (sample units, strictly increasing).
    AngleKnots {
        /// Instants (samples).
        times: &'a [f64],
        /// Angles (rad), wrapped or unwrapped.
        angle: &'a [f64],
    },
    /// Shaft speed (Hz) at every signal sample; `fs` is the sample rate (Hz).
    SpeedSamples {
        /// Speed (revolutions per second).
        speed_hz: &'a [f64],
        /// Sample rate (Hz).
        fs: f64,
    },
    /// Constant speed: one revolution every `period` samples.
    Period(f64),
}

/// Why an encoder signal cannot give a usable angle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncoderError {
    /// The pulse waveform never changes level.
    #[error("the encoder waveform is constant (range {range:.3e}): no pulses to detect")]
    Constant {
        /// Range found (max − min).
        range: f64,
    },
    /// Too few pulses or knots to define an angle.
    #[error("the encoder gives only {found} pulses (or points); at least {needed} are needed: check the encoder column and its kind")]
    TooFewEdges {
        /// Found.
        found: usize,
        /// Required.
        needed: usize,
    },
    /// Knot instants that do not increase.
    #[error("encoder instants must strictly increase: entry {index} (at sample {value:.3} of the signal's clock) is not after the previous one (at sample {previous:.3})")]
    TimesNotIncreasing {
        /// 0-based index of the offending entry.
        index: usize,
        /// Its value (samples).
        value: f64,
        /// The previous entry's value (samples).
        previous: f64,
    },
    /// The shaft angle runs backwards.
    #[error("the encoder angle runs backwards at entry {index} (by {step:.3e} rad) after unwrapping; a shaft angle must be monotonic")]
    AngleNotMonotonic {
        /// 0-based index of the offending entry.
        index: usize,
        /// The negative step (rad).
        step: f64,
    },
    /// Wraps that are not 2π: an angle in degrees or another unit.
    #[error("the encoder angle jumps by {jump:.1} at entry {index}, a wrap that is not 2π: the angle must be in radians (degrees? multiply by π/180)")]
    NotRadians {
        /// 0-based index of the entry after the jump.
        index: usize,
        /// The jump.
        jump: f64,
    },
    /// A negative or non-finite speed.
    #[error("encoder speed must be ≥ 0 Hz, got {value} at entry {index}")]
    NegativeSpeed {
        /// 0-based sample index.
        index: usize,
        /// Value (Hz).
        value: f64,
    },
    /// Parameters that make no sense.
    #[error("{0}")]
    BadParameter(String),
    /// The encoder does not overlap the signal.
    #[error("the encoder covers no part of the signal (encoder span {start:.1}..{end:.1} samples, signal 0..{len} samples)")]
    NoOverlap {
        /// First instant.
        start: f64,
        /// Last instant.
        end: f64,
        /// Signal length.
        len: usize,
    },
}

/// Shaft angle at each sample of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleTrack {
    /// Angle (rad) of the encoder's shaft at samples `first..first + angle.len()`.
    pub angle: Vec<f64>,
    /// Index of the first sample with a defined angle.
    pub first: usize,
    /// Number of pulses found (pulse encoders), else 0.
    pub pulses: usize,
    /// Remarks for the user (e.g. suspected missing pulses, spline fallback).
    pub warnings: Vec<String>,
}

impl AngleTrack {
    /// One past the last sample with a defined angle.
    pub fn end(&self) -> usize {
        self.first + self.angle.len()
    }
}

/// Builds the angle track of a record of `len` samples.
pub fn angle_track(input: EncoderInput<'_>, len: usize) -> Result<AngleTrack, EncoderError> {
    match input {
        EncoderInput::PulseWaveform { samples, ppr } => {
            check_ppr(ppr)?;
            let edges = detect_rising_edges(samples)?;
            let mut track = from_pulse_times(&edges, ppr, len)?;
            track.pulses = edges.len();
            Ok(track)
        }
        EncoderInput::PulseTimes { times, ppr } => {
            check_ppr(ppr)?;
            let mut track = from_pulse_times(times, ppr, len)?;
            track.pulses = times.len();
            Ok(track)
        }
        EncoderInput::AngleSamples(a) => {
            let angle = unwrap_monotonic(a)?;
            Ok(AngleTrack {
                angle,
                first: 0,
                pulses: 0,
                warnings: vec![],
            })
        }
        EncoderInput::AngleKnots { times, angle } => {
            if times.len() != angle.len() {
                return Err(EncoderError::BadParameter(format!(
                    "encoder has {} instants but {} angles",
                    times.len(),
                    angle.len()
                )));
            }
            check_increasing(times)?;
            let unwrapped = unwrap_monotonic(angle)?;
            from_knots(times, &unwrapped, len, vec![])
        }
        EncoderInput::SpeedSamples { speed_hz, fs } => {
            if !(fs.is_finite() && fs > 0.0) {
                return Err(EncoderError::BadParameter(format!(
                    "a speed encoder needs a positive sample rate, got {fs}"
                )));
            }
            let mut angle = Vec::with_capacity(speed_hz.len());
            let mut acc = 0.0;
            for (i, &v) in speed_hz.iter().enumerate() {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(EncoderError::NegativeSpeed { index: i, value: v });
                }
                if i > 0 {
                    acc += TAU * 0.5 * (speed_hz[i - 1] + v) / fs;
                }
                angle.push(acc);
            }
            Ok(AngleTrack {
                angle,
                first: 0,
                pulses: 0,
                warnings: vec![],
            })
        }
        EncoderInput::Period(p) => {
            if !(p.is_finite() && p > 1.0) {
                return Err(EncoderError::BadParameter(format!(
                    "the period must be more than one sample, got {p} samples"
                )));
            }
            Ok(AngleTrack {
                angle: (0..len).map(|n| TAU * n as f64 / p).collect(),
                first: 0,
                pulses: 0,
                warnings: vec![],
            })
        }
    }
}

fn check_ppr(ppr: u32) -> Result<(), EncoderError> {
    if ppr == 0 {
        return Err(EncoderError::BadParameter(
            "ppr (pulses per revolution) must be at least 1".into(),
        ));
    }
    Ok(())
}

fn check_increasing(times: &[f64]) -> Result<(), EncoderError> {
    for (i, w) in times.windows(2).enumerate() {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(EncoderError::TimesNotIncreasing {
                index: i + 1,
                value: w[1],
                previous: w[0],
            });
        }
    }
    Ok(())
}

/// Rising edges of a pulse waveform in sample units. Levels come from the 0.1st and 99.9th
/// percentiles (robust to a few spikes, yet short enough for a 1 %-duty once-per-revolution
/// keyphasor), or from the minimum and maximum when those coincide (very rare pulses); the
/// Schmitt trigger arms below 30 % and fires above 70 % of that range, and the edge instant is
/// where the waveform crosses 50 %, interpolated linearly between the two samples that
/// straddle it.
pub fn detect_rising_edges(x: &[f64]) -> Result<Vec<f64>, EncoderError> {
    if x.len() < 3 {
        return Err(EncoderError::TooFewEdges {
            found: 0,
            needed: 3,
        });
    }
    let (mut lo_p, mut hi_p) = robust_range(x);
    if hi_p - lo_p <= 0.0 {
        lo_p = x.iter().copied().fold(f64::INFINITY, f64::min);
        hi_p = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    let range = hi_p - lo_p;
    if range.is_nan() || range <= 1e-12 * lo_p.abs().max(hi_p.abs()).max(1e-300) {
        return Err(EncoderError::Constant { range });
    }
    let lo = lo_p + 0.3 * range;
    let hi = lo_p + 0.7 * range;
    let mid = lo_p + 0.5 * range;
    let mut edges = Vec::new();
    let mut armed = x[0] < lo;
    let mut last_below_mid: Option<usize> = if x[0] <= mid { Some(0) } else { None };
    for (i, &v) in x.iter().enumerate().skip(1) {
        if v <= mid {
            last_below_mid = Some(i);
        }
        if armed {
            if v > hi {
                if let Some(j) = last_below_mid {
                    if j + 1 < x.len() {
                        let (a, b) = (x[j], x[j + 1]);
                        let frac = if b > a { (mid - a) / (b - a) } else { 0.5 };
                        edges.push(j as f64 + frac.clamp(0.0, 1.0));
                    }
                }
                armed = false;
            }
        } else if v < lo {
            armed = true;
        }
    }
    Ok(edges)
}

fn robust_range(x: &[f64]) -> (f64, f64) {
    const MAX: usize = 200_000;
    let stride = x.len().div_ceil(MAX).max(1);
    let mut sub: Vec<f64> = x.iter().step_by(stride).copied().collect();
    sub.sort_by(f64::total_cmp);
    let at = |q: f64| sub[((sub.len() - 1) as f64 * q).round() as usize];
    (at(0.001), at(0.999))
}

fn from_pulse_times(times: &[f64], ppr: u32, len: usize) -> Result<AngleTrack, EncoderError> {
    if times.len() < 4 {
        return Err(EncoderError::TooFewEdges {
            found: times.len(),
            needed: 4,
        });
    }
    check_increasing(times)?;
    let step = TAU / f64::from(ppr);
    let angle: Vec<f64> = (0..times.len()).map(|k| k as f64 * step).collect();
    let mut warnings = Vec::new();
    let mut intervals: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    intervals.sort_by(f64::total_cmp);
    let median = intervals[intervals.len() / 2];
    let long = times
        .windows(2)
        .filter(|w| w[1] - w[0] > 1.6 * median)
        .count();
    if long > 0 {
        warnings.push(format!(
            "{long} pulse intervals are over 1.6 times the median interval: missing pulses or strong speed changes; check ppr and the encoder signal"
        ));
    }
    from_knots(times, &angle, len, warnings)
}

fn from_knots(
    times: &[f64],
    angle: &[f64],
    len: usize,
    mut warnings: Vec<String>,
) -> Result<AngleTrack, EncoderError> {
    if times.len() < 4 {
        return Err(EncoderError::TooFewEdges {
            found: times.len(),
            needed: 4,
        });
    }
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let first = t0.max(0.0).ceil() as usize;
    let last_f = t1.min(len as f64 - 1.0).floor();
    if len == 0 || last_f < first as f64 {
        return Err(EncoderError::NoOverlap {
            start: t0,
            end: t1,
            len,
        });
    }
    let last = last_f as usize;
    let curve = MonotoneCurve::new(times, angle);
    if curve.used_fallback() {
        warnings.push(
            "the cubic spline through the encoder points was not monotonic; used a monotone (PCHIP) interpolation instead".into(),
        );
    }
    let angle = curve.sample_integers(first, last + 1);
    Ok(AngleTrack {
        angle,
        first,
        pulses: 0,
        warnings,
    })
}

/// Unwraps an angle series (jumps beyond ±π are wraps), makes it increase (a shaft turning
/// the other way is the same shaft), and checks it never runs backwards by more than
/// rounding noise.
pub fn unwrap_monotonic(a: &[f64]) -> Result<Vec<f64>, EncoderError> {
    if a.len() < 2 {
        return Err(EncoderError::TooFewEdges {
            found: a.len(),
            needed: 2,
        });
    }
    let mut out = Vec::with_capacity(a.len());
    let mut offset = 0.0;
    out.push(a[0]);
    for i in 1..a.len() {
        let d = a[i] - a[i - 1];
        if d.abs() > 1.5 * TAU {
            return Err(EncoderError::NotRadians { index: i, jump: d });
        }
        if d > std::f64::consts::PI {
            offset -= TAU;
        } else if d < -std::f64::consts::PI {
            offset += TAU;
        }
        out.push(a[i] + offset);
    }
    if out[out.len() - 1] < out[0] {
        for v in &mut out {
            *v = -*v;
        }
    }
    for i in 1..out.len() {
        let step = out[i] - out[i - 1];
        let noise = 1e-9 * out[i].abs().max(1.0);
        if step < -noise {
            return Err(EncoderError::AngleNotMonotonic { index: i, step });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse_wave(len: usize, period: f64, duty: f64) -> Vec<f64> {
        (0..len)
            .map(|n| {
                let ph = (n as f64 / period).fract();
                if ph < duty {
                    5.0
                } else {
                    0.0
                }
            })
            .collect()
    }

    #[test]
    fn edges_of_a_square_wave_are_at_its_rising_instants() {
        let x = pulse_wave(1000, 50.0, 0.5);
        let e = detect_rising_edges(&x).unwrap();
        // Rising from sample 49 (0 V) to 50 (5 V): mid crossing at 49.5, etc.
        assert_eq!(e.len(), 19);
        for (k, t) in e.iter().enumerate() {
            assert!((t - (49.5 + 50.0 * k as f64)).abs() < 1e-9, "{k} {t}");
        }
    }

    #[test]
    fn sub_sample_edges_of_a_sampled_ramp() {
        // A sine tach crossing its mid level at t = 10.25 + 20k.
        let x: Vec<f64> = (0..400)
            .map(|n| (TAU * (n as f64 - 10.25) / 20.0).sin())
            .collect();
        let e = detect_rising_edges(&x).unwrap();
        for (k, t) in e.iter().enumerate() {
            let expect = 10.25 + 20.0 * k as f64;
            assert!((t - expect).abs() < 0.02, "{t} vs {expect}");
        }
    }

    #[test]
    fn constant_and_short_waveforms_are_errors() {
        assert!(matches!(
            detect_rising_edges(&[1.0; 100]),
            Err(EncoderError::Constant { .. })
        ));
        let few = pulse_wave(120, 50.0, 0.5);
        assert!(matches!(
            angle_track(
                EncoderInput::PulseWaveform {
                    samples: &few,
                    ppr: 1
                },
                120
            ),
            Err(EncoderError::TooFewEdges { found: 2, .. })
        ));
    }

    #[test]
    fn narrow_keyphasor_pulses_and_spikes() {
        // Once per revolution, 1 % duty, with baseline noise: the percentile levels still see
        // the pulses and the hysteresis gives one edge per pulse.
        let mut x = pulse_wave(100_000, 1000.0, 0.01);
        for (k, v) in x.iter_mut().enumerate() {
            *v += 0.05 * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
        }
        let e = detect_rising_edges(&x).unwrap();
        assert_eq!(e.len(), 99);
        for (k, t) in e.iter().enumerate() {
            assert!((t - (999.5 + 1000.0 * k as f64)).abs() < 0.1, "{k} {t}");
        }
    }

    #[test]
    fn pulse_track_is_exact_at_constant_speed() {
        let x = pulse_wave(5000, 25.0, 0.3);
        let t = angle_track(
            EncoderInput::PulseWaveform {
                samples: &x,
                ppr: 4,
            },
            5000,
        )
        .unwrap();
        // First edge at 24.5, so angle(n) = (n − 24.5)/25 · 2π/4.
        assert_eq!(t.first, 25);
        for (i, a) in t.angle.iter().enumerate() {
            let n = (t.first + i) as f64;
            let expect = (n - 24.5) / 25.0 * TAU / 4.0;
            assert!((a - expect).abs() < 1e-9, "{n}: {a} vs {expect}");
        }
        assert!(t.warnings.is_empty());
    }

    #[test]
    fn missing_pulse_is_reported() {
        let mut times: Vec<f64> = (0..50).map(|k| 10.0 + 20.0 * k as f64).collect();
        times.remove(20);
        let t = angle_track(
            EncoderInput::PulseTimes {
                times: &times,
                ppr: 10,
            },
            1100,
        )
        .unwrap();
        assert!(t.warnings[0].contains("missing pulses"));
    }

    #[test]
    fn wrapped_angle_unwraps_and_reverse_rotation_is_made_positive() {
        let raw: Vec<f64> = (0..200)
            .map(|n| {
                let a = -0.1 * n as f64;
                (a + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
            })
            .collect();
        let u = unwrap_monotonic(&raw).unwrap();
        for (n, v) in u.iter().enumerate() {
            assert!((v - 0.1 * n as f64).abs() < 1e-9);
        }
        let degrees: Vec<f64> = (0..2000).map(|n| (n as f64).rem_euclid(360.0)).collect();
        assert!(matches!(
            unwrap_monotonic(&degrees),
            Err(EncoderError::NotRadians { index: 360, .. })
        ));
        let mut back: Vec<f64> = (0..50).map(|n| 0.1 * n as f64).collect();
        back[30] = 2.0;
        assert!(matches!(
            unwrap_monotonic(&back),
            Err(EncoderError::AngleNotMonotonic { index: 30, .. })
        ));
    }

    #[test]
    fn speed_integrates_to_angle() {
        let fs = 1000.0;
        let speed: Vec<f64> = (0..1001).map(|n| 2.0 + n as f64 / fs).collect();
        let t = angle_track(
            EncoderInput::SpeedSamples {
                speed_hz: &speed,
                fs,
            },
            1001,
        )
        .unwrap();
        // ∫0^1 (2 + t) dt = 2.5 revolutions; the trapezoid rule is exact for a linear speed.
        assert!((t.angle[1000] - 2.5 * TAU).abs() < 1e-9);
        assert!(matches!(
            angle_track(
                EncoderInput::SpeedSamples {
                    speed_hz: &[1.0, -1.0],
                    fs
                },
                2
            ),
            Err(EncoderError::NegativeSpeed { index: 1, .. })
        ));
    }

    #[test]
    fn knots_outside_the_record_do_not_overlap() {
        let times = [2000.0, 2010.0, 2020.0, 2030.0];
        let angle = [0.0, 1.0, 2.0, 3.0];
        assert!(matches!(
            angle_track(
                EncoderInput::AngleKnots {
                    times: &times,
                    angle: &angle
                },
                1000
            ),
            Err(EncoderError::NoOverlap { .. })
        ));
    }
}
