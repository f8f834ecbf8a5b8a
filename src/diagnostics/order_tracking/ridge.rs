//! The first speed profile: the ridge of a short-time Fourier transform (STFT) in the band
//! where the tracked order can be, as MATLAB's `rpmtrack` extracts it from a time-frequency
//! map (Bonnardot et al. 2005, section 3.1, take the same first step).
//!
//! The band is the nominal frequency of the tracked order ± the speed range. The window (Hann,
//! a power of two, hop a quarter of it) is chosen to put about 16 bins across the band: fine
//! enough to tell a line from its neighbours, short enough to follow the speed. Each frame's
//! band power (summed over the channels) is divided by its median, and the ridge is the path
//! k_j through the frames that maximises Σ_j ln(P_j[k_j]/median_j) − λ Σ_j (k_j − k_{j−1})²,
//! jumps limited to a quarter of the band per hop (dynamic programming): continuity is
//! enforced, so a strong burst elsewhere in one frame cannot pull the ridge away. The
//! frequency is then refined between bins by the vertex of the parabola through the log power
//! of the ridge's bin and its two neighbours (exact for a Gaussian lobe, close for Hann's).
//!
//! Checks: the ridge must stand [`MIN_LINE_DB`] above the band's median (else there is no
//! line), must not run along the band's edge (the line is then outside the speed range), and
//! the best path that keeps more than a main lobe away from it must be at least
//! [`COMPETING_DB`] weaker (else two lines compete).

use realfft::RealFftPlanner;

use super::failure::TrackFailure;
use super::params::{TrackParams, COMPETING_DB, MIN_LINE_DB};
use crate::diagnostics::spectrum::hann_periodic;

/// The ridge of the tracked order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ridge {
    /// Centre (sample position) of each frame.
    pub centres: Vec<f64>,
    /// Frequency of the tracked order (cycles per sample) at each centre.
    pub frequency: Vec<f64>,
    /// Median ratio of the ridge's power to its frame's median band power (dB).
    pub line_db: f64,
    /// STFT window length (samples).
    pub window: usize,
}

/// Penalty (log-power units) of a jump of one bin between frames, squared in the jump.
const JUMP_PENALTY: f64 = 0.5;

/// Score of a bin masked out for the second ridge.
const MASKED: f64 = -30.0;

/// The band's power, frame by frame: `powers[j][i]` for bin `k_lo + i`, with one guard bin
/// on each side for the parabola.
struct BandMap {
    powers: Vec<Vec<f64>>,
    k_lo: usize,
    bins: usize,
    window: usize,
    hop: usize,
}

/// Finds the tracked order's ridge in `channels` (see the module's docs).
pub fn find_ridge(channels: &[&[f64]], p: &TrackParams) -> Result<Ridge, TrackFailure> {
    let map = band_map(channels, p)?;
    let score = log_ratios(&map);
    let first = best_path(&score, map.bins);
    let line_db = median_db(&score, &first);
    let at_edge = first
        .iter()
        .filter(|&&k| k == 0 || k + 1 == map.bins)
        .count();
    if line_db < MIN_LINE_DB || at_edge * 5 > first.len() {
        let edge = if at_edge * 5 > first.len() {
            format!("; the strongest path runs along the band's edge in {at_edge} of {} frames, so the line is outside the speed range", first.len())
        } else {
            String::new()
        };
        return Err(TrackFailure::NoLine {
            order: p.order,
            line_db: line_db.min(MIN_LINE_DB),
            threshold_db: MIN_LINE_DB,
            edge,
        });
    }
    // The second-best path, kept a main lobe (±2 bins for Hann) and a bin of smear away.
    let exclusion = 3usize;
    let masked: Vec<Vec<f64>> = score
        .iter()
        .zip(&first)
        .map(|(row, &k)| {
            row.iter()
                .enumerate()
                .map(|(i, &s)| {
                    if i.abs_diff(k) <= exclusion {
                        MASKED
                    } else {
                        s
                    }
                })
                .collect()
        })
        .collect();
    let second = best_path(&masked, map.bins);
    let second_db = median_db(&masked, &second);
    if line_db - second_db < COMPETING_DB {
        let offset: f64 = first
            .iter()
            .zip(&second)
            .map(|(&a, &b)| (b as f64 - a as f64).abs() / (map.k_lo + a) as f64)
            .sum::<f64>()
            / first.len() as f64;
        return Err(TrackFailure::CompetingLines {
            order: p.order,
            separation_percent: 100.0 * offset,
            difference_db: line_db - second_db,
        });
    }
    let frequency = first
        .iter()
        .enumerate()
        .map(|(j, &i)| {
            (map.k_lo as f64 + i as f64 + vertex(&map.powers[j], i + 1)) / map.window as f64
        })
        .collect();
    let centres = (0..first.len())
        .map(|j| (j * map.hop) as f64 + 0.5 * (map.window as f64 - 1.0))
        .collect();
    Ok(Ridge {
        centres,
        frequency,
        line_db,
        window: map.window,
    })
}

/// The STFT's power in the band, summed over the channels.
fn band_map(channels: &[&[f64]], p: &TrackParams) -> Result<BandMap, TrackFailure> {
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let nominal = p.order / p.nominal_period;
    let (lo, hi) = (
        nominal * (1.0 - p.speed_range),
        nominal * (1.0 + p.speed_range),
    );
    let wanted = (16.0 / (hi - lo)).log2().round().clamp(6.0, 15.0) as u32;
    let mut window = 1usize << wanted;
    while window > 64 && window * 4 > len {
        window /= 2;
    }
    let hop = window / 4;
    let k_lo = ((lo * window as f64).floor() as usize).max(1);
    let k_hi = ((hi * window as f64).ceil() as usize).min(window / 2 - 2);
    if channels.is_empty() || window * 4 > len || k_hi < k_lo + 4 {
        return Err(TrackFailure::TooShort {
            len,
            needed: 4 * (16.0 / (hi - lo)).max(64.0) as usize,
        });
    }
    let frames = (len - window) / hop + 1;
    let bins = k_hi - k_lo + 1;
    let taper = hann_periodic(window);
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(window);
    let mut input = plan.make_input_vec();
    let mut output = plan.make_output_vec();
    let mut powers = vec![vec![0.0; bins + 2]; frames];
    for (j, row) in powers.iter_mut().enumerate() {
        for x in channels {
            let seg = &x[j * hop..j * hop + window];
            let mean = seg.iter().sum::<f64>() / window as f64;
            for ((v, s), w) in input.iter_mut().zip(seg).zip(&taper) {
                *v = (s - mean) * w;
            }
            if plan.process(&mut input, &mut output).is_err() {
                continue;
            }
            for (i, r) in row.iter_mut().enumerate() {
                *r += output[k_lo + i - 1].norm_sqr();
            }
        }
    }
    Ok(BandMap {
        powers,
        k_lo,
        bins,
        window,
        hop,
    })
}

/// ln(P/median) of every band bin of every frame (without the guard bins).
fn log_ratios(map: &BandMap) -> Vec<Vec<f64>> {
    map.powers
        .iter()
        .map(|row| {
            let band = &row[1..=map.bins];
            let mut sorted = band.to_vec();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[sorted.len() / 2].max(f64::MIN_POSITIVE);
            band.iter()
                .map(|&v| (v.max(f64::MIN_POSITIVE) / median).ln())
                .collect()
        })
        .collect()
}

/// The path (one bin per frame) maximising the score minus the jump penalty.
fn best_path(score: &[Vec<f64>], bins: usize) -> Vec<usize> {
    let max_jump = (bins / 4).max(2);
    let frames = score.len();
    let mut total = score[0].clone();
    let mut from = vec![vec![0usize; bins]; frames];
    for j in 1..frames {
        let mut next = vec![f64::NEG_INFINITY; bins];
        for (k, slot) in next.iter_mut().enumerate() {
            let lo = k.saturating_sub(max_jump);
            let hi = (k + max_jump).min(bins - 1);
            let (mut best, mut arg) = (f64::NEG_INFINITY, k);
            for (m, &t) in total.iter().enumerate().take(hi + 1).skip(lo) {
                let d = m as f64 - k as f64;
                let v = t - JUMP_PENALTY * d * d;
                if v > best {
                    (best, arg) = (v, m);
                }
            }
            *slot = best + score[j][k];
            from[j][k] = arg;
        }
        total = next;
    }
    let mut k = (0..bins)
        .max_by(|&a, &b| total[a].total_cmp(&total[b]))
        .unwrap_or(0);
    let mut path = vec![0usize; frames];
    for j in (0..frames).rev() {
        path[j] = k;
        k = from[j][k];
    }
    path
}

/// The median over frames of the path's score, in dB.
fn median_db(score: &[Vec<f64>], path: &[usize]) -> f64 {
    let mut v: Vec<f64> = score.iter().zip(path).map(|(row, &k)| row[k]).collect();
    v.sort_by(f64::total_cmp);
    10.0 / std::f64::consts::LN_10 * v[v.len() / 2]
}

/// The vertex offset (bins, within ±0.5) of the parabola through the log power at `i − 1`,
/// `i`, `i + 1`.
fn vertex(row: &[f64], i: usize) -> f64 {
    let ln = |v: f64| v.max(f64::MIN_POSITIVE).ln();
    let (a, b, c) = (ln(row[i - 1]), ln(row[i]), ln(row[i + 1]));
    crate::diagnostics::parabola::vertex_offset(a, b, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::TAU;

    fn params(order: f64) -> TrackParams {
        TrackParams {
            nominal_period: 500.0,
            order,
            speed_range: 0.2,
            sideband_spacing: 0.17,
            pass_spacing: 0.69,
        }
    }

    #[test]
    fn follows_a_sweeping_line_between_bins() {
        // Order 10 of a shaft sweeping from 0.9 to 1.1 of nominal over 60 000 samples.
        let n = 60_000;
        let f = |i: f64| 10.0 / 500.0 * (0.9 + 0.2 * i / n as f64);
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64;
                let phase = TAU * 10.0 / 500.0 * (0.9 * t + 0.1 * t * t / n as f64);
                phase.sin() + 0.5 * (rng.gen::<f64>() - 0.5)
            })
            .collect();
        let r = find_ridge(&[&x], &params(10.0)).unwrap();
        assert!(r.line_db > 20.0, "{}", r.line_db);
        let worst = r
            .centres
            .iter()
            .zip(&r.frequency)
            .map(|(&c, &v)| ((v - f(c)) / f(c)).abs())
            .fold(0.0, f64::max);
        // A tenth of a bin (bins are 1/window = 1/8 of the band's half-width here).
        assert!(worst < 0.1 / (r.window as f64 * f(0.0)), "{worst}");
    }

    #[test]
    fn refuses_noise_and_competing_lines() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let noise: Vec<f64> = (0..40_000).map(|_| rng.gen::<f64>() - 0.5).collect();
        assert!(matches!(
            find_ridge(&[&noise], &params(10.0)),
            Err(TrackFailure::NoLine { .. })
        ));
        let two: Vec<f64> = (0..40_000)
            .map(|i| {
                let t = i as f64 / 500.0;
                (TAU * 10.0 * t).sin() + (TAU * 11.0 * t + 1.0).sin()
            })
            .collect();
        assert!(matches!(
            find_ridge(&[&two], &params(10.0)),
            Err(TrackFailure::CompetingLines { .. })
        ));
        // A line outside the range: the ridge hugs the band's edge, or there is none.
        let outside: Vec<f64> = (0..40_000)
            .map(|i| (TAU * 13.0 * i as f64 / 500.0).sin() + 0.01 * (rng.gen::<f64>() - 0.5))
            .collect();
        assert!(matches!(
            find_ridge(&[&outside], &params(10.0)),
            Err(TrackFailure::NoLine { .. })
        ));
        assert!(matches!(
            find_ridge(&[&noise[..100]], &params(10.0)),
            Err(TrackFailure::TooShort { .. })
        ));
    }
}
