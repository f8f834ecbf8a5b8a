//! The record on a uniform grid of the shaft's angle (computed order tracking), and
//! functions of the angle brought back to the record's samples.
//!
//! For every grid angle the fractional sample position is found by inverting the sampled
//! angle linearly between neighbouring samples, and the signal is read there with the
//! band-limited interpolator the synchronous average uses ([`SincInterpolator`]).

use std::f64::consts::TAU;

use crate::diagnostics::interpolation::SincInterpolator;

/// Channels resampled at `per_rev` points per revolution, from the angle `start` (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleDomain {
    /// One resampled signal per channel.
    pub values: Vec<Vec<f64>>,
    /// Grid points per revolution.
    pub per_rev: usize,
    /// Angle (rad) of the first grid point: the angle at sample 0.
    pub start: f64,
}

/// Resamples `channels` at uniform steps of `angle` (rad at every sample, increasing).
pub fn resample(channels: &[&[f64]], angle: &[f64], per_rev: usize) -> AngleDomain {
    let len = channels
        .iter()
        .map(|c| c.len())
        .min()
        .unwrap_or(0)
        .min(angle.len());
    let start = angle.first().copied().unwrap_or(0.0);
    if len < 2 {
        return AngleDomain {
            values: vec![Vec::new(); channels.len()],
            per_rev,
            start,
        };
    }
    let step = TAU / per_rev as f64;
    let count = ((angle[len - 1] - start) / step).floor() as usize + 1;
    let interp = SincInterpolator::shared();
    let mut values = vec![Vec::with_capacity(count); channels.len()];
    let mut cursor = 0usize;
    for j in 0..count {
        let phi = start + step * j as f64;
        while cursor + 2 < len && angle[cursor + 1] <= phi {
            cursor += 1;
        }
        let (a, b) = (angle[cursor], angle[cursor + 1]);
        let frac = if b > a {
            ((phi - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for (out, x) in values.iter_mut().zip(channels) {
            out.push(interp.at(x, cursor, frac));
        }
    }
    AngleDomain {
        values,
        per_rev,
        start,
    }
}

/// The function `on_grid` (one value per grid point of a domain starting at `start` with
/// `per_rev` points per revolution) at the angle of every sample, linearly interpolated and
/// held constant beyond the grid's ends.
pub fn at_samples(on_grid: &[f64], start: f64, per_rev: usize, angle: &[f64]) -> Vec<f64> {
    let Some(&last) = on_grid.last() else {
        return vec![0.0; angle.len()];
    };
    let top = (on_grid.len() - 1) as f64;
    angle
        .iter()
        .map(|&a| {
            let u = (a - start) * per_rev as f64 / TAU;
            if u <= 0.0 {
                on_grid[0]
            } else if u >= top {
                last
            } else {
                let i = u.floor() as usize;
                let f = u - i as f64;
                on_grid[i] * (1.0 - f) + on_grid[i + 1] * f
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chirp_becomes_a_fixed_order() {
        // Angle θ(n) = 2π(n/400 + n²/4e7): order 7 of it, read on the angle grid, is a sine of
        // exactly 7 cycles per revolution.
        let n = 20_000;
        let angle: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64;
                TAU * (t / 400.0 + t * t / 4e7)
            })
            .collect();
        let x: Vec<f64> = angle.iter().map(|a| (7.0 * a).sin()).collect();
        let d = resample(&[&x], &angle, 256);
        assert!(d.values[0].len() > 256 * 50);
        for (j, v) in d.values[0].iter().enumerate().skip(20).take(10_000) {
            let expect = (7.0 * TAU * j as f64 / 256.0).sin();
            assert!((v - expect).abs() < 5e-3, "{j}: {v} vs {expect}");
        }
        // Back to the samples: a grid function linear in the angle comes back exactly.
        let grid: Vec<f64> = (0..d.values[0].len()).map(|j| 0.5 * j as f64).collect();
        let back = at_samples(&grid, d.start, 256, &angle);
        for i in (0..n - 400).step_by(997) {
            let expect = 0.5 * angle[i] * 256.0 / TAU;
            assert!((back[i] - expect).abs() < 1e-9, "{i}");
        }
    }
}
