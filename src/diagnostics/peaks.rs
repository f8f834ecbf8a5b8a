//! Peak picking and labelling on a [`Spectrum`].
//!
//! [`find_peaks`] finds the largest local maxima that stand out from the
//! spectrum's noise floor (its median), refining frequency and amplitude for
//! Hann-windowed spectra; [`label_peaks`] names each peak after the nearest
//! expected (candidate) frequency within a tolerance.
//!
//! Pure functions: no I/O, deterministic, no panics on any input.

use super::spectrum::Spectrum;

/// The window the spectrum was computed with, which decides peak refinement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeakWindow {
    /// Hann window (e.g. `amplitude_spectrum`): frequency and amplitude are
    /// refined by interpolation and scalloping correction.
    Hann,
    /// No window on exactly periodic data (e.g. `order_spectrum`): peaks are
    /// reported at the bin centre with the bin value, unrefined.
    Rectangular,
}

/// One spectral peak.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// Index of the maximum bin in the spectrum.
    pub bin: usize,
    /// Peak frequency in the spectrum's frequency unit (Hz or orders); refined
    /// for [`PeakWindow::Hann`], the bin centre otherwise.
    pub frequency: f64,
    /// Peak value in the spectrum's value unit; scalloping-corrected for
    /// [`PeakWindow::Hann`], the bin value otherwise.
    pub amplitude: f64,
    /// The candidate this peak was attributed to by [`label_peaks`], if any.
    pub label: Option<PeakLabel>,
}

/// The attribution of a peak to a candidate frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakLabel {
    /// The candidate's name.
    pub name: String,
    /// The candidate's frequency (same unit as the spectrum's frequency).
    pub frequency: f64,
    /// Peak frequency minus candidate frequency (same unit).
    pub offset: f64,
}

/// An expected spectral component, e.g. a gear-mesh frequency or a harmonic.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Name given to peaks attributed to this candidate.
    pub name: String,
    /// Expected frequency (same unit as the spectrum's frequency).
    pub frequency: f64,
}

/// Finds the `max_peaks` largest peaks of `spectrum.value`, sorted by
/// amplitude descending (ties: lower bin first).
///
/// A bin `k` is a peak when all of the following hold:
/// * its value is finite, positive and strictly greater than every other bin
///   within ±2 bins (non-finite neighbours are ignored; at the ends of the
///   spectrum only the existing bins are compared);
/// * its bin-centre frequency `spectrum.frequency[k]` is ≥ `min_frequency`
///   (pass `f64::NEG_INFINITY` for no limit; NaN matches nothing);
/// * its value is at least `min_prominence_db` dB above the noise floor, the
///   median of the finite values: `value ≥ median · 10^(min_prominence_db / 20)`.
///   Values are treated as amplitudes (20·log10); for a PSD, whose values are
///   powers, pass twice the wanted power-dB prominence.
///
/// [`PeakWindow::Hann`]: with `a, b, c` the values at `k−1, k, k+1`, the offset
/// `δ = ½ (ln a − ln c) / (ln a − 2 ln b + ln c)` in bins (quadratic
/// interpolation of ln amplitude, clamped to [−0.5, 0.5]) gives
/// `frequency = frequency[k] + δ · bin_width`, and the amplitude is corrected
/// for scalloping as `b / |sinc(δ) / (1 − δ²)|` (the Hann main-lobe response,
/// `sinc(x) = sin(πx)/(πx)`). At the first and last bins, or when a neighbour
/// is not finite and positive, no refinement is made (`δ = 0`).
/// [`PeakWindow::Rectangular`]: no refinement.
///
/// Only the first `min(frequency.len(), value.len())` bins are examined.
/// Returns an empty vector when there is nothing to report (empty spectrum,
/// `max_peaks == 0`, no finite values, NaN prominence). Labels are `None`.
pub fn find_peaks(
    spectrum: &Spectrum,
    window: PeakWindow,
    max_peaks: usize,
    min_frequency: f64,
    min_prominence_db: f64,
) -> Vec<Peak> {
    let n = spectrum.value.len().min(spectrum.frequency.len());
    if n == 0 || max_peaks == 0 {
        return Vec::new();
    }
    let values = &spectrum.value[..n];
    let freqs = &spectrum.frequency[..n];
    let Some(floor) = median_finite(values) else {
        return Vec::new();
    };
    let threshold = floor * 10f64.powf(min_prominence_db / 20.0);

    let mut peaks: Vec<Peak> = (0..n)
        .filter(|&k| {
            let v = values[k];
            v.is_finite()
                && v > 0.0
                && v >= threshold
                && freqs[k] >= min_frequency
                && is_local_max(values, k)
        })
        .map(|k| {
            let (delta, amplitude) = match window {
                PeakWindow::Hann => refine_hann(values, k),
                PeakWindow::Rectangular => (0.0, values[k]),
            };
            Peak {
                bin: k,
                frequency: freqs[k] + delta * spectrum.bin_width,
                amplitude,
                label: None,
            }
        })
        .collect();
    peaks.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude).then(a.bin.cmp(&b.bin)));
    peaks.truncate(max_peaks);
    peaks
}

/// Labels each peak with the candidate nearest to its frequency, if that
/// candidate is within `tolerance` (same unit as the frequencies;
/// `|peak.frequency − candidate.frequency| ≤ tolerance`).
///
/// Ties in distance go to the candidate listed first, so callers should list
/// simpler names (e.g. fundamentals before harmonics or sidebands) first.
/// Every peak's `label` is overwritten: peaks with no candidate within
/// tolerance (or a NaN/negative tolerance, or no candidates) get `None`.
/// Candidates with non-finite frequencies never match.
pub fn label_peaks(peaks: &mut [Peak], candidates: &[Candidate], tolerance: f64) {
    for peak in peaks.iter_mut() {
        let mut best: Option<(&Candidate, f64)> = None;
        for cand in candidates {
            let d = (peak.frequency - cand.frequency).abs();
            let within = d <= tolerance && cand.frequency.is_finite();
            if within && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((cand, d));
            }
        }
        peak.label = best.map(|(cand, _)| PeakLabel {
            name: cand.name.clone(),
            frequency: cand.frequency,
            offset: peak.frequency - cand.frequency,
        });
    }
}

/// Median of the finite values, or `None` if there are none.
fn median_finite(values: &[f64]) -> Option<f64> {
    let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return None;
    }
    finite.sort_by(f64::total_cmp);
    let mid = finite.len() / 2;
    Some(if finite.len() % 2 == 1 {
        finite[mid]
    } else {
        0.5 * (finite[mid - 1] + finite[mid])
    })
}

/// Strictly greater than every finite bin within ±2 bins.
fn is_local_max(values: &[f64], k: usize) -> bool {
    let v = values[k];
    let lo = k.saturating_sub(2);
    let hi = (k + 2).min(values.len() - 1);
    (lo..=hi)
        .filter(|&j| j != k)
        .all(|j| !values[j].is_finite() || values[j] < v)
}

/// Offset (bins) and scalloping-corrected amplitude of a Hann peak at bin `k`.
fn refine_hann(values: &[f64], k: usize) -> (f64, f64) {
    let b = values[k];
    if k == 0 || k + 1 >= values.len() {
        return (0.0, b);
    }
    let (a, c) = (values[k - 1], values[k + 1]);
    let usable = |v: f64| v.is_finite() && v > 0.0;
    if !(usable(a) && usable(c)) {
        return (0.0, b);
    }
    let (la, lb, lc) = (a.ln(), b.ln(), c.ln());
    let denom = la - 2.0 * lb + lc;
    if denom < 0.0 {
        let delta = (0.5 * (la - lc) / denom).clamp(-0.5, 0.5);
        (delta, b / hann_main_lobe(delta))
    } else {
        (0.0, b)
    }
}

/// Hann main-lobe amplitude response at an offset of `delta` bins
/// (|delta| ≤ 0.5): `|sinc(δ) / (1 − δ²)|`, 1 at δ = 0.
fn hann_main_lobe(delta: f64) -> f64 {
    let sinc = if delta == 0.0 {
        1.0
    } else {
        let x = std::f64::consts::PI * delta;
        x.sin() / x
    };
    (sinc / (1.0 - delta * delta)).abs()
}

#[cfg(test)]
mod tests {
    use super::super::spectrum::{amplitude_spectrum, order_spectrum};
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use std::f64::consts::TAU;

    fn tone(n: usize, fs: f64, parts: &[(f64, f64)]) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                parts
                    .iter()
                    .map(|&(f, a)| a * (TAU * f * t + 0.2).sin())
                    .sum()
            })
            .collect()
    }

    fn peak(frequency: f64) -> Peak {
        Peak {
            bin: 0,
            frequency,
            amplitude: 1.0,
            label: None,
        }
    }

    fn cand(name: &str, frequency: f64) -> Candidate {
        Candidate {
            name: name.to_string(),
            frequency,
        }
    }

    #[test]
    fn hann_refines_off_bin_sine() {
        let (fs, l, a) = (1000.0, 4096usize, 1.7);
        let bw = fs / l as f64;
        for (bin, frac) in [
            (300.0, 0.3),
            (300.0, -0.3),
            (517.0, 0.5),
            (777.0, 0.0),
            (100.0, 0.1),
        ] {
            let f = (bin + frac) * bw;
            for n in [l, 8 * l] {
                let s = amplitude_spectrum(&tone(n, fs, &[(f, a)]), fs, l).expect("spectrum");
                let p = find_peaks(&s, PeakWindow::Hann, 5, 0.0, 20.0);
                // Off-bin: one peak. Exactly on a bin the rest of the spectrum
                // is rounding noise, whose local maxima may pass the floor.
                assert!(
                    !p.is_empty() && p[1..].iter().all(|q| q.amplitude < 1e-9 * a),
                    "{p:?}"
                );
                assert!(frac == 0.0 || p.len() == 1, "{bin}+{frac}: {p:?}");
                assert!(
                    ((p[0].frequency - f) / bw).abs() < 0.05,
                    "{bin}+{frac}: {p:?}"
                );
                assert!(
                    ((p[0].amplitude - a) / a).abs() < 0.01,
                    "{bin}+{frac}: {p:?}"
                );
            }
        }
    }

    #[test]
    fn two_sines_in_amplitude_order() {
        let (fs, l) = (2000.0, 2048usize);
        let bw = fs / l as f64;
        let (f1, f2) = (150.3 * bw, 611.8 * bw);
        let x = tone(4 * l, fs, &[(f1, 0.4), (f2, 1.2)]);
        let s = amplitude_spectrum(&x, fs, l).expect("spectrum");
        let p = find_peaks(&s, PeakWindow::Hann, 10, 0.0, 20.0);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!((p[0].frequency - f2).abs() < 0.05 * bw);
        assert!((p[1].frequency - f1).abs() < 0.05 * bw);
        assert!((p[0].amplitude / 1.2 - 1.0).abs() < 0.01);
        assert!((p[1].amplitude / 0.4 - 1.0).abs() < 0.01);
        // max_peaks and min_frequency.
        assert_eq!(find_peaks(&s, PeakWindow::Hann, 1, 0.0, 20.0).len(), 1);
        let high = find_peaks(&s, PeakWindow::Hann, 10, 400.0, 20.0);
        assert_eq!(high.len(), 1);
        assert_eq!(high[0].bin, 612);
        assert!(find_peaks(&s, PeakWindow::Hann, 0, 0.0, 20.0).is_empty());
    }

    #[test]
    fn noise_only_has_no_prominent_peak() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let dist = Normal::new(0.0, 1.0).expect("valid sigma");
        let x: Vec<f64> = (0..1 << 16).map(|_| dist.sample(&mut rng)).collect();
        for l in [1usize << 16, 4096] {
            let s = amplitude_spectrum(&x, 1000.0, l).expect("spectrum");
            assert!(find_peaks(&s, PeakWindow::Hann, 10, 0.0, 20.0).is_empty());
            // With no prominence requirement the local maxima are found.
            assert_eq!(find_peaks(&s, PeakWindow::Hann, 10, 0.0, 0.0).len(), 10);
        }
    }

    #[test]
    fn rectangular_on_order_spectrum_is_exact() {
        let n = 512;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let th = TAU * i as f64 / n as f64;
                0.5 + 2.0 * (7.0 * th).cos() + 0.3 * (21.0 * th).sin()
            })
            .collect();
        let s = order_spectrum(&x).expect("order spectrum");
        let p = find_peaks(&s, PeakWindow::Rectangular, 10, 1.0, 20.0);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!((p[0].bin, p[0].frequency), (7, 7.0));
        assert!((p[0].amplitude - 2.0).abs() < 1e-12);
        assert_eq!((p[1].bin, p[1].frequency), (21, 21.0));
        assert!((p[1].amplitude - 0.3).abs() < 1e-12);
    }

    #[test]
    fn local_max_rule_and_degenerate_spectra() {
        let mk = |value: Vec<f64>| Spectrum {
            frequency: (0..value.len()).map(|k| k as f64).collect(),
            value,
            bin_width: 1.0,
            segment_len: 0,
            segments: 1,
        };
        // Bin 3 is not greater than bin 5 (within ±2) ... bin 5 is the peak;
        // a plateau (equal values) is not a peak.
        let s = mk(vec![
            0.1, 0.1, 0.1, 2.0, 0.1, 3.0, 0.1, 0.1, 1.0, 1.0, 0.1, 0.1, 0.1,
        ]);
        let p = find_peaks(&s, PeakWindow::Rectangular, 10, 0.0, 6.0);
        assert_eq!(p.iter().map(|p| p.bin).collect::<Vec<_>>(), vec![5]);
        // Edge bins can be peaks (no refinement there).
        let s = mk(vec![5.0, 0.1, 0.1, 0.1, 0.1, 0.1, 4.0]);
        let p = find_peaks(&s, PeakWindow::Hann, 10, f64::NEG_INFINITY, 6.0);
        assert_eq!(
            p.iter().map(|p| (p.bin, p.amplitude)).collect::<Vec<_>>(),
            vec![(0, 5.0), (6, 4.0)]
        );
        // Degenerate inputs give no peaks and no panic.
        assert!(find_peaks(&mk(vec![]), PeakWindow::Hann, 10, 0.0, 0.0).is_empty());
        assert!(find_peaks(&mk(vec![f64::NAN; 5]), PeakWindow::Hann, 10, 0.0, 0.0).is_empty());
        assert!(find_peaks(&mk(vec![0.0; 5]), PeakWindow::Hann, 10, 0.0, 0.0).is_empty());
        assert!(find_peaks(
            &mk(vec![1.0, 3.0, 1.0]),
            PeakWindow::Hann,
            10,
            0.0,
            f64::NAN
        )
        .is_empty());
        assert!(find_peaks(
            &mk(vec![1.0, 3.0, 1.0]),
            PeakWindow::Hann,
            10,
            f64::NAN,
            0.0
        )
        .is_empty());
        // A single bin is its own floor: a peak at 0 dB, not at 1 dB.
        assert_eq!(
            find_peaks(&mk(vec![1.0]), PeakWindow::Hann, 10, 0.0, 0.0).len(),
            1
        );
        assert!(find_peaks(&mk(vec![1.0]), PeakWindow::Hann, 10, 0.0, 1.0).is_empty());
        let p = find_peaks(
            &mk(vec![0.1, 1.0, f64::NAN, 0.1, 0.1]),
            PeakWindow::Hann,
            10,
            0.0,
            0.0,
        );
        assert_eq!(p.len(), 1);
        assert_eq!((p[0].bin, p[0].amplitude), (1, 1.0));
    }

    #[test]
    fn labelling_nearest_tolerance_and_ties() {
        let cands = [
            cand("1x", 10.0),
            cand("gmf", 50.0),
            cand("gmf+1x", 60.0),
            cand("2x", 20.0),
        ];
        let mut peaks = vec![
            peak(50.4),
            peak(19.0),
            peak(35.0),
            peak(55.0),
            peak(f64::NAN),
        ];
        label_peaks(&mut peaks, &cands, 5.0);
        let l0 = peaks[0].label.as_ref().expect("labelled");
        assert_eq!(l0.name, "gmf");
        assert_eq!(l0.frequency, 50.0);
        assert!((l0.offset - 0.4).abs() < 1e-12);
        let l1 = peaks[1].label.as_ref().expect("labelled");
        assert_eq!((l1.name.as_str(), l1.offset), ("2x", -1.0));
        assert_eq!(peaks[2].label, None);
        // 55 is equidistant from 50 and 60: the earlier candidate wins.
        assert_eq!(
            peaks[3].label.as_ref().map(|l| l.name.as_str()),
            Some("gmf")
        );
        assert_eq!(peaks[4].label, None);
        // Tolerance is inclusive, and labels are recomputed on each call.
        label_peaks(&mut peaks, &cands, 1.0);
        assert_eq!(peaks[1].label.as_ref().map(|l| l.name.as_str()), Some("2x"));
        assert_eq!(
            peaks[0].label.as_ref().map(|l| l.name.as_str()),
            Some("gmf")
        );
        assert_eq!(peaks[3].label, None);
        label_peaks(&mut peaks, &cands, 0.1);
        assert!(peaks.iter().all(|p| p.label.is_none()));
        label_peaks(&mut peaks, &[], 100.0);
        assert!(peaks.iter().all(|p| p.label.is_none()));
        label_peaks(&mut peaks, &cands, f64::NAN);
        assert!(peaks.iter().all(|p| p.label.is_none()));
    }
}
