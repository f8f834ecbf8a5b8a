//! The regular signal of a gearbox whose kinematics are unknown, found in the data: the
//! dominant synchronous orders of the average's order spectrum.
//!
//! Without tooth counts there is no mesh order to remove, but the regular meshing of any
//! gear set shows in the synchronous average as a few discrete orders (the mesh harmonics,
//! their strongest sidebands, the shaft's own low orders) standing far above the rest of
//! the order spectrum. That rest is the non-synchronous content averaged down (a smooth
//! floor) and, for a localized fault, the broadband comb of one short event per
//! revolution, whose neighbouring orders have nearly equal amplitudes (Randall, *Vibration-
//! based Condition Monitoring*, 2011, §5.3: the difference signal keeps what is not the
//! regular meshing). A line is therefore an order whose amplitude stands more than
//! [`THRESHOLD_DB`] above the **median of the order spectrum over ±[`FLOOR_HALF_WIDTH`]
//! orders** around it: the median ignores up to half the window in lines, follows a
//! coloured floor, and sits on a fault's comb, so the comb is never taken for lines.
//!
//! The threshold: for a floor of averaged-down Gaussian noise each order's amplitude is
//! Rayleigh distributed, with median σ√(2 ln 2), so the chance that one order stands x times
//! above the median is exp(−x² ln 2) = 2^(−x²). At 12 dB (x = 3.98) that is 1.7·10⁻⁵ per
//! order: 0.03 false lines in the 2048 orders of a 4096-point average, while real mesh lines
//! stand 20 to 60 dB above the floor. At most [`MAX_LINES`] lines (and never more than a
//! quarter of the orders) are taken, the ones standing highest above their floor, so that a
//! spectrum without a clear floor cannot have everything called regular.

use super::spectrum::{order_spectrum, SpectrumError};

/// Half-width (orders) of the running median that is the floor of the order spectrum.
pub const FLOOR_HALF_WIDTH: usize = 25;
/// How far (dB) a line must stand above its floor.
pub const THRESHOLD_DB: f64 = 12.0;
/// Most lines taken as the regular signal.
pub const MAX_LINES: usize = 64;
/// Lines are never looked for below this fraction of the strongest order (−120 dB), so that
/// an average without any noise (a synthetic one) has a floor above its rounding errors.
const MIN_RELATIVE_FLOOR: f64 = 1e-6;

/// One dominant order of the average.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegularLine {
    /// Shaft order (cycles per revolution).
    pub order: usize,
    /// Peak amplitude (signal units).
    pub amplitude: f64,
    /// The floor there: the local median of the order spectrum (signal units).
    pub floor: f64,
}

/// The dominant orders found and how.
#[derive(Debug, Clone, PartialEq)]
pub struct RegularLines {
    /// The lines, by ascending order.
    pub lines: Vec<RegularLine>,
    /// Orders that stood above the threshold before the cap.
    pub candidates: usize,
    /// The threshold above the floor (dB).
    pub threshold_db: f64,
    /// The floor's half-width (orders).
    pub floor_half_width: usize,
    /// The cap on the number of lines.
    pub max_lines: usize,
}

impl RegularLines {
    /// The orders of the lines.
    pub fn orders(&self) -> Vec<usize> {
        self.lines.iter().map(|l| l.order).collect()
    }
}

/// The running median of `values[1..]` over ±`half` bins (the window shifted, not
/// shortened, at the ends); index 0 (the mean) is left at 0.
fn running_median(values: &[f64], half: usize) -> Vec<f64> {
    let n = values.len();
    let mut floor = vec![0.0; n];
    if n < 2 {
        return floor;
    }
    let width = (2 * half + 1).min(n - 1);
    let mut window = Vec::with_capacity(width);
    for (k, f) in floor.iter_mut().enumerate().skip(1) {
        let lo = k.saturating_sub(half).max(1).min(n - width);
        window.clear();
        window.extend_from_slice(&values[lo..lo + width]);
        let mid = width / 2;
        let (_, m, _) = window.select_nth_unstable_by(mid, f64::total_cmp);
        *f = *m;
    }
    floor
}

/// The dominant synchronous orders of a one-revolution average (see the module's docs).
pub fn find_regular_lines(average: &[f64]) -> Result<RegularLines, SpectrumError> {
    let spec = order_spectrum(average)?;
    let amp = &spec.value;
    let floor = running_median(amp, FLOOR_HALF_WIDTH);
    let strongest = amp.iter().skip(1).copied().fold(0.0, f64::max);
    let ratio = 10f64.powf(THRESHOLD_DB / 20.0);
    let mut found: Vec<RegularLine> = (1..amp.len())
        .map(|k| RegularLine {
            order: k,
            amplitude: amp[k],
            floor: floor[k].max(MIN_RELATIVE_FLOOR * strongest),
        })
        .filter(|l| l.amplitude > 0.0 && l.amplitude > ratio * l.floor)
        .collect();
    let candidates = found.len();
    let cap = MAX_LINES.min(amp.len().saturating_sub(1) / 4);
    found.sort_by(|a, b| (b.amplitude / b.floor).total_cmp(&(a.amplitude / a.floor)));
    found.truncate(cap);
    found.sort_by_key(|l| l.order);
    Ok(RegularLines {
        lines: found,
        candidates,
        threshold_db: THRESHOLD_DB,
        floor_half_width: FLOOR_HALF_WIDTH,
        max_lines: cap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::indicators::central_moments;
    use crate::diagnostics::residual::decompose_lines;
    use std::f64::consts::TAU;

    /// Uniform pseudo-random numbers in (−0.5, 0.5) (a fixed LCG, for reproducible noise).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    /// One short impulse per revolution: a raised-cosine pulse of 5 points at 1000.
    fn impulse(n: usize, height: f64) -> Vec<f64> {
        (0..n)
            .map(|i| match i {
                998..=1002 => height * 0.5 * (1.0 + (TAU * (i as f64 - 1000.0) / 6.0).cos()),
                _ => 0.0,
            })
            .collect()
    }

    fn fm4(x: &[f64]) -> f64 {
        let m = central_moments(x);
        m.m4 / (m.m2 * m.m2)
    }

    const HARMONICS: [(usize, f64); 4] = [(37, 1.0), (74, 0.6), (111, 0.3), (3, 0.2)];

    fn harmonics(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = TAU * i as f64 / n as f64;
                HARMONICS
                    .iter()
                    .map(|&(k, a)| a * (k as f64 * t + 0.1 * k as f64).cos())
                    .sum()
            })
            .collect()
    }

    /// A few strong harmonics, one short impulse per revolution and a little noise: the
    /// harmonics are the lines, the impulse's comb survives in the difference signal, whose
    /// FM4 is that of the impulse (and noise) alone within 2 %.
    #[test]
    fn strong_harmonics_are_found_and_an_impulse_survives() {
        let n = 4096;
        let pulse = impulse(n, 2.0);
        let floor = noise(n, 7);
        let alone: Vec<f64> = pulse
            .iter()
            .zip(&floor)
            .map(|(p, e)| p + 0.01 * e)
            .collect();
        let x: Vec<f64> = harmonics(n)
            .iter()
            .zip(&alone)
            .map(|(h, a)| h + a)
            .collect();
        let found = find_regular_lines(&x).unwrap();
        let mut expect: Vec<usize> = HARMONICS.iter().map(|h| h.0).collect();
        expect.sort_unstable();
        assert_eq!(found.orders(), expect);
        for (line, (k, a)) in found
            .lines
            .iter()
            .zip([(3, 0.2), (37, 1.0), (74, 0.6), (111, 0.3)])
        {
            assert_eq!(line.order, k);
            assert!((line.amplitude - a).abs() < 0.01, "{line:?}");
        }
        let dec = decompose_lines(&x, &found.orders(), 0, 0).unwrap();
        let (with, without) = (fm4(&dec.difference), fm4(&alone));
        assert!(without > 50.0, "the impulse is impulsive: {without}");
        assert!((with / without - 1.0).abs() < 0.02, "{with} vs {without}");
        // The harmonics themselves are gone from the difference signal.
        let spec = order_spectrum(&dec.difference).unwrap();
        for (k, _) in HARMONICS {
            assert!(spec.value[k] < 1e-12, "order {k}");
        }
        // Without the removal the harmonics swamp the impulse.
        let whole = decompose_lines(&x, &[], 0, 0).unwrap();
        assert!(fm4(&whole.difference) < 0.1 * without);
    }

    /// White noise alone: no line at 12 dB above the median (2^-15.9 per order).
    #[test]
    fn noise_has_no_lines_and_a_comb_is_not_lines() {
        let n = 4096;
        let x = noise(n, 11);
        let found = find_regular_lines(&x).unwrap();
        assert!(found.lines.len() <= 1, "{:?}", found.lines);
        let found = find_regular_lines(&impulse(n, 1.0)).unwrap();
        assert!(found.lines.is_empty(), "{:?}", found.lines);
    }

    /// More lines than the cap: only the cap's worth are kept, all of them lines, and never
    /// more than a quarter of the orders.
    #[test]
    fn the_cap_keeps_the_strongest() {
        let n = 2048;
        let mut x = noise(n, 3).iter().map(|e| 1e-3 * e).collect::<Vec<_>>();
        for k in 1..=100usize {
            let a = 1.0 + k as f64 / 100.0;
            for (i, v) in x.iter_mut().enumerate() {
                *v += a * (TAU * (7 * k) as f64 * i as f64 / n as f64).cos();
            }
        }
        let found = find_regular_lines(&x[..]).unwrap();
        assert_eq!(found.candidates, 100);
        assert_eq!(found.lines.len(), MAX_LINES);
        assert!(found.lines.iter().all(|l| l.order % 7 == 0));
        let short = find_regular_lines(&x[..64]).unwrap();
        assert!(short.lines.len() <= 8);
    }
}
