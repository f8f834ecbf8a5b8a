//! Single-sided spectra of sampled vibration signals.
//!
//! Three estimators share one [`Spectrum`] type:
//!
//! * [`amplitude_spectrum`]: Hann-windowed, amplitude-corrected, RMS-averaged
//!   over 50 %-overlapping segments (signal units, peak amplitude).
//! * [`welch_psd`]: Welch power spectral density, one-sided density scaling
//!   (signal units² / Hz), matching SciPy's
//!   `welch(window='hann', detrend='constant', scaling='density')`.
//! * [`order_spectrum`]: unwindowed peak amplitude per integer order of one
//!   revolution of a synchronous average.
//!
//! # Segmentation
//!
//! A segment has `L = min(segment_len, x.len())` samples; segments start at
//! sample 0 and advance by the hop `max(L / 2, 1)` (50 % overlap). Only full
//! segments are used: trailing samples that do not fill a whole segment are
//! dropped. [`segment_count`] reports how many segments are averaged.
//!
//! # Determinism and threads
//!
//! The real FFT is planned once per call and the segments are split across up
//! to `std::thread::available_parallelism()` scoped threads, each with its own
//! buffers. Segment powers are summed in fixed chunks whose boundaries depend
//! only on the number of segments, and the chunk sums are combined in chunk
//! order, so the result is bit-for-bit identical whatever the thread count.
//!
//! All functions are pure: no I/O, no global state, and no panics on any input
//! (invalid input returns a [`SpectrumError`]).

use std::ops::Range;

use realfft::{RealFftPlanner, RealToComplex};

/// One single-sided spectrum on a uniform frequency grid.
///
/// Bin `k` (for `k = 0..=L/2`, integer division) is centred on
/// `k * bin_width`. For even `L` the last bin is the Nyquist bin; for odd `L`
/// there is no Nyquist bin.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin centres `k * bin_width`, `k = 0..=L/2`: Hz when the sample rate is
    /// in Hz; orders (cycles per revolution) for [`order_spectrum`].
    pub frequency: Vec<f64>,
    /// One value per bin: peak amplitude in signal units
    /// ([`amplitude_spectrum`], [`order_spectrum`]) or power spectral density
    /// in signal units² / Hz ([`welch_psd`]).
    pub value: Vec<f64>,
    /// Bin spacing `fs / L` (Hz), or 1 order for [`order_spectrum`].
    pub bin_width: f64,
    /// Segment (FFT) length `L` in samples.
    pub segment_len: usize,
    /// Number of segments averaged (1 for [`order_spectrum`]).
    pub segments: usize,
}

/// Why a spectrum could not be computed.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SpectrumError {
    /// The signal has fewer samples than the estimator needs (at least 2).
    #[error("signal too short: {len} samples, at least {needed} needed")]
    TooShort {
        /// Number of samples given.
        len: usize,
        /// Minimum number of samples required.
        needed: usize,
    },
    /// The sample rate is not a finite positive number (Hz).
    #[error("sample rate must be finite and > 0, got {0}")]
    BadSampleRate(f64),
    /// The requested segment length is below 2 samples.
    #[error("segment length must be at least 2 samples, got {0}")]
    BadSegmentLength(usize),
    /// A sample is NaN or infinite; `index` is the first such sample.
    #[error("non-finite sample at index {index}")]
    NonFinite {
        /// Index of the first non-finite sample.
        index: usize,
    },
    /// The FFT library rejected a buffer (an internal error; not expected).
    #[error("FFT failed: {0}")]
    Fft(String),
}

/// Single-sided amplitude spectrum with a periodic Hann window.
///
/// * `x`: samples (signal units), uniformly sampled at `fs` (Hz, finite, > 0).
/// * `segment_len`: segment length `L` in samples (≥ 2). If it exceeds
///   `x.len()`, one segment of the whole signal is used (`L = x.len()`, which
///   need not be a power of two).
///
/// Amplitude-corrected so that a sine of amplitude `A` centred on a bin reads
/// `A`: `value_k = 2 |X_k| / sum(w)`, and `|X_k| / sum(w)` for the DC bin and
/// (even `L`) the Nyquist bin. No detrending: the DC bin reads the magnitude
/// of the mean, `|mean(x)|`. Segments overlap by 50 % (see the module docs;
/// trailing samples that do not fill a segment are dropped) and are
/// RMS-averaged (mean of `|X_k|²`, then square root), so a stationary sine
/// still reads `A`.
///
/// Errors: [`SpectrumError::TooShort`] for fewer than 2 samples,
/// [`SpectrumError::BadSampleRate`], [`SpectrumError::BadSegmentLength`] for
/// `segment_len < 2`, [`SpectrumError::NonFinite`] for NaN/∞ samples.
pub fn amplitude_spectrum(
    x: &[f64],
    fs: f64,
    segment_len: usize,
) -> Result<Spectrum, SpectrumError> {
    let est = Estimate::new(x, fs, segment_len, false)?;
    let power = est.mean_power(default_threads())?;
    let sum_w: f64 = est.window.iter().sum();
    let len = est.len;
    let value = power
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let scale = if is_edge_bin(k, len) { 1.0 } else { 2.0 };
            scale * p.sqrt() / sum_w
        })
        .collect();
    Ok(est.into_spectrum(fs, value))
}

/// Welch power spectral density with a periodic Hann window.
///
/// * `x`: samples (signal units), uniformly sampled at `fs` (Hz, finite, > 0).
/// * `segment_len`: segment length `L` in samples (≥ 2); if it exceeds
///   `x.len()`, one segment of the whole signal is used.
///
/// One-sided density scaling in signal units² / Hz, as SciPy
/// `welch(x, fs, window='hann', nperseg=L, noverlap=L//2, detrend='constant',
/// scaling='density')`: each segment's mean is removed before windowing, and
/// `psd_k = c |X_k|² / (fs * sum(w²))` averaged over segments, with `c = 2`
/// except `c = 1` for the DC bin and (even `L`) the Nyquist bin. Parseval:
/// `sum(psd) * bin_width` ≈ variance of `x`. Segmentation as in the module
/// docs (50 % overlap, trailing partial segment dropped).
///
/// Errors as for [`amplitude_spectrum`].
pub fn welch_psd(x: &[f64], fs: f64, segment_len: usize) -> Result<Spectrum, SpectrumError> {
    let est = Estimate::new(x, fs, segment_len, true)?;
    let power = est.mean_power(default_threads())?;
    let sum_w2: f64 = est.window.iter().map(|w| w * w).sum();
    let len = est.len;
    let value = power
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let scale = if is_edge_bin(k, len) { 1.0 } else { 2.0 };
            scale * p / (fs * sum_w2)
        })
        .collect();
    Ok(est.into_spectrum(fs, value))
}

/// Order spectrum of one synchronous average.
///
/// `asa` holds exactly one shaft revolution of `N = asa.len()` (≥ 2)
/// angle-uniform samples (signal units). No window is applied (the data are
/// periodic over the record). Returns the single-sided peak amplitude per
/// integer order: `2 |X_k| / N`, and `|X_k| / N` for order 0 (the magnitude
/// of the mean) and, for even `N`, the Nyquist order `N/2`. `frequency[k] = k`
/// (orders, cycles per revolution), `bin_width = 1`, `segment_len = N`,
/// `segments = 1`.
///
/// Errors: [`SpectrumError::TooShort`] for `N < 2`,
/// [`SpectrumError::NonFinite`] for NaN/∞ samples.
pub fn order_spectrum(asa: &[f64]) -> Result<Spectrum, SpectrumError> {
    let n = asa.len();
    if n < MIN_LEN {
        return Err(SpectrumError::TooShort {
            len: n,
            needed: MIN_LEN,
        });
    }
    check_finite(asa)?;
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = asa.to_vec();
    let mut output = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    fft.process_with_scratch(&mut input, &mut output, &mut scratch)
        .map_err(|e| SpectrumError::Fft(e.to_string()))?;
    let inv_n = 1.0 / n as f64;
    let value = output
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let scale = if is_edge_bin(k, n) { 1.0 } else { 2.0 };
            scale * c.norm() * inv_n
        })
        .collect();
    Ok(Spectrum {
        frequency: (0..output.len()).map(|k| k as f64).collect(),
        value,
        bin_width: 1.0,
        segment_len: n,
        segments: 1,
    })
}

/// Number of segments that [`amplitude_spectrum`] / [`welch_psd`] average for a
/// signal of `len` samples and a requested `segment_len`.
///
/// With `L = min(segment_len, len)` and hop `max(L / 2, 1)`, this is
/// `(len - L) / hop + 1` (full segments only). Returns 0 for inputs those
/// functions reject (`len < 2` or `segment_len < 2`).
pub fn segment_count(len: usize, segment_len: usize) -> usize {
    if len < MIN_LEN || segment_len < MIN_LEN {
        return 0;
    }
    let l = segment_len.min(len);
    (len - l) / hop_for(l) + 1
}

/// Minimum number of samples of a signal and of a segment.
const MIN_LEN: usize = 2;
/// Upper bound on the number of independently summed chunks of segments (and
/// so on the number of worker threads).
const MAX_CHUNKS: usize = 8;
/// Below this many samples processed (segments × L) the work stays on the
/// calling thread.
const PARALLEL_MIN_WORK: usize = 1 << 17;

fn hop_for(l: usize) -> usize {
    (l / 2).max(1)
}

/// True for the DC bin and, for even `len`, the Nyquist bin.
fn is_edge_bin(k: usize, len: usize) -> bool {
    k == 0 || (len & 1 == 0 && k == len / 2)
}

fn check_finite(x: &[f64]) -> Result<(), SpectrumError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SpectrumError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Periodic Hann window of `len` samples: `w[i] = 0.5 - 0.5 cos(2π i / len)`.
/// The periodic Hann window w[n] = 0.5 − 0.5·cos(2πn/len), n = 0 … len − 1.
pub(crate) fn hann_periodic(len: usize) -> Vec<f64> {
    let step = std::f64::consts::TAU / len as f64;
    (0..len)
        .map(|i| 0.5 - 0.5 * (step * i as f64).cos())
        .collect()
}

fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Validated inputs and the shared read-only state of one segmented estimate.
struct Estimate<'a> {
    x: &'a [f64],
    window: Vec<f64>,
    fft: std::sync::Arc<dyn RealToComplex<f64>>,
    len: usize,
    hop: usize,
    segments: usize,
    detrend: bool,
}

impl<'a> Estimate<'a> {
    fn new(
        x: &'a [f64],
        fs: f64,
        segment_len: usize,
        detrend: bool,
    ) -> Result<Self, SpectrumError> {
        if x.len() < MIN_LEN {
            return Err(SpectrumError::TooShort {
                len: x.len(),
                needed: MIN_LEN,
            });
        }
        if !(fs.is_finite() && fs > 0.0) {
            return Err(SpectrumError::BadSampleRate(fs));
        }
        if segment_len < MIN_LEN {
            return Err(SpectrumError::BadSegmentLength(segment_len));
        }
        check_finite(x)?;
        let len = segment_len.min(x.len());
        Ok(Self {
            x,
            window: hann_periodic(len),
            fft: RealFftPlanner::<f64>::new().plan_fft_forward(len),
            len,
            hop: hop_for(len),
            segments: segment_count(x.len(), segment_len),
            detrend,
        })
    }

    /// Mean over segments of `|X_k|²` (windowed, optionally detrended), for
    /// `k = 0..=L/2`, using up to `threads` threads. The result does not
    /// depend on `threads`.
    fn mean_power(&self, threads: usize) -> Result<Vec<f64>, SpectrumError> {
        let m = self.segments;
        let n_chunks = m.clamp(1, MAX_CHUNKS);
        let chunks: Vec<Range<usize>> = (0..n_chunks)
            .map(|j| (j * m / n_chunks)..((j + 1) * m / n_chunks))
            .collect();
        let work = m.saturating_mul(self.len);
        let threads = if work < PARALLEL_MIN_WORK {
            1
        } else {
            threads.clamp(1, n_chunks)
        };
        let groups: Vec<&[Range<usize>]> = (0..threads)
            .map(|t| &chunks[(t * n_chunks / threads)..((t + 1) * n_chunks / threads)])
            .collect();

        let results: Vec<Result<Vec<Vec<f64>>, SpectrumError>> = if threads == 1 {
            groups.iter().map(|g| self.group_power(g)).collect()
        } else {
            std::thread::scope(|s| {
                let handles: Vec<_> = groups[1..]
                    .iter()
                    .map(|&g| {
                        std::thread::Builder::new()
                            .spawn_scoped(s, move || self.group_power(g))
                            .ok()
                    })
                    .collect();
                let mut results = vec![self.group_power(groups[0])];
                for (handle, &g) in handles.into_iter().zip(&groups[1..]) {
                    results.push(match handle {
                        Some(h) => h.join().unwrap_or_else(|_| {
                            Err(SpectrumError::Fft("worker thread panicked".to_string()))
                        }),
                        // The thread could not be spawned: do its share here.
                        None => self.group_power(g),
                    });
                }
                results
            })
        };

        let bins = self.len / 2 + 1;
        let mut total = vec![0.0; bins];
        for group in results {
            for chunk in group? {
                for (t, c) in total.iter_mut().zip(&chunk) {
                    *t += c;
                }
            }
        }
        let inv_m = 1.0 / m as f64;
        for t in &mut total {
            *t *= inv_m;
        }
        Ok(total)
    }

    /// Sums of `|X_k|²` over the segments of each chunk, with one set of FFT
    /// buffers reused for all of them.
    fn group_power(&self, chunks: &[Range<usize>]) -> Result<Vec<Vec<f64>>, SpectrumError> {
        let mut input = self.fft.make_input_vec();
        let mut output = self.fft.make_output_vec();
        let mut scratch = self.fft.make_scratch_vec();
        let mut sums = Vec::with_capacity(chunks.len());
        for chunk in chunks {
            let mut acc = vec![0.0; output.len()];
            for seg in chunk.clone() {
                let start = seg * self.hop;
                let samples = self
                    .x
                    .get(start..start + self.len)
                    .ok_or_else(|| SpectrumError::Fft("segment out of range".to_string()))?;
                let mean = if self.detrend {
                    samples.iter().sum::<f64>() / self.len as f64
                } else {
                    0.0
                };
                for ((dst, &s), &w) in input.iter_mut().zip(samples).zip(&self.window) {
                    *dst = (s - mean) * w;
                }
                self.fft
                    .process_with_scratch(&mut input, &mut output, &mut scratch)
                    .map_err(|e| SpectrumError::Fft(e.to_string()))?;
                for (a, c) in acc.iter_mut().zip(&output) {
                    *a += c.norm_sqr();
                }
            }
            sums.push(acc);
        }
        Ok(sums)
    }

    fn into_spectrum(self, fs: f64, value: Vec<f64>) -> Spectrum {
        let bin_width = fs / self.len as f64;
        Spectrum {
            frequency: (0..value.len()).map(|k| k as f64 * bin_width).collect(),
            value,
            bin_width,
            segment_len: self.len,
            segments: self.segments,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use std::f64::consts::TAU;

    fn sine(n: usize, fs: f64, f: f64, a: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| a * (TAU * f * i as f64 / fs + phase).sin())
            .collect()
    }

    fn noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let dist = Normal::new(0.0, sigma).expect("valid sigma");
        (0..n).map(|_| dist.sample(&mut rng)).collect()
    }

    fn variance(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn sine_at_exact_bin_reads_amplitude_one_segment() {
        let (fs, a, k) = (1000.0, 2.5, 37);
        for n in [4096usize, 1000] {
            let f = k as f64 * fs / n as f64;
            let x = sine(n, fs, f, a, 0.4);
            let s = amplitude_spectrum(&x, fs, n + 10).expect("spectrum");
            assert_eq!(s.segments, 1);
            assert_eq!(s.segment_len, n);
            assert_eq!(s.value.len(), n / 2 + 1);
            assert!((s.bin_width - fs / n as f64).abs() < 1e-12);
            assert!((s.frequency[k] - f).abs() < 1e-9);
            assert!(rel(s.value[k], a) < 1e-9, "n={n}: {}", s.value[k]);
        }
    }

    #[test]
    fn sine_at_exact_bin_reads_amplitude_many_segments() {
        let (fs, a, l, k) = (2048.0, 0.7, 256usize, 19);
        let f = k as f64 * fs / l as f64;
        let x = sine(10_000, fs, f, a, 1.1);
        let s = amplitude_spectrum(&x, fs, l).expect("spectrum");
        assert_eq!(s.segments, segment_count(10_000, l));
        assert_eq!(s.segments, (10_000 - 256) / 128 + 1);
        assert!(rel(s.value[k], a) < 1e-9, "{}", s.value[k]);
        // Hann main lobe: the next-but-one bins carry nothing.
        assert!(s.value[k + 2] < 1e-9 * a);
    }

    #[test]
    fn dc_offset_reads_its_value() {
        let (fs, l) = (500.0, 512usize);
        let x: Vec<f64> = sine(5000, fs, 40.0 * fs / l as f64, 1.0, 0.0)
            .iter()
            .map(|v| v + 3.25)
            .collect();
        let s = amplitude_spectrum(&x, fs, l).expect("spectrum");
        assert!(rel(s.value[0], 3.25) < 1e-9, "{}", s.value[0]);
        assert!(rel(s.value[40], 1.0) < 1e-9);
    }

    #[test]
    fn nyquist_bin_scaling() {
        // x[i] = A cos(π i), a cosine at Nyquist: X_{L/2} = A sum(w), read as A.
        let a = 1.5;
        let x: Vec<f64> = (0..64).map(|i| if i % 2 == 0 { a } else { -a }).collect();
        let s = amplitude_spectrum(&x, 10.0, 64).expect("spectrum");
        assert!(rel(s.value[32], a) < 1e-12, "{}", s.value[32]);
        assert!((s.frequency[32] - 5.0).abs() < 1e-12);
    }

    #[test]
    fn thread_count_does_not_change_result() {
        let x = noise(300_000, 1.0, 7);
        let est = Estimate::new(&x, 1.0, 4096, true).expect("valid");
        let one = est.mean_power(1).expect("power");
        let two = est.mean_power(2).expect("power");
        let eight = est.mean_power(8).expect("power");
        assert_eq!(one, two);
        assert_eq!(one, eight);
    }

    #[test]
    fn welch_white_noise_integrates_to_variance() {
        let (fs, sigma) = (1000.0, 0.8);
        let x = noise(1 << 18, sigma, 42);
        let s = welch_psd(&x, fs, 1024).expect("psd");
        let integral: f64 = s.value.iter().sum::<f64>() * s.bin_width;
        let var = variance(&x);
        assert!(rel(integral, var) < 0.02, "{integral} vs {var}");
        // Flat: the mean level is σ² / (fs / 2).
        let level = s.value[1..s.value.len() - 1].iter().sum::<f64>() / (s.value.len() - 2) as f64;
        assert!(rel(level, sigma * sigma / (fs / 2.0)) < 0.02);
    }

    #[test]
    fn welch_sine_peak_integrates_to_half_square_amplitude() {
        let (fs, l, a) = (1000.0, 1024usize, 2.0);
        // Exact bin, no noise: the main lobe (±1 bin) holds exactly A²/2.
        let k = 100;
        let x = sine(20_000, fs, k as f64 * fs / l as f64, a, 0.3);
        let s = welch_psd(&x, fs, l).expect("psd");
        let lobe: f64 = s.value[k - 1..=k + 1].iter().sum::<f64>() * s.bin_width;
        assert!(rel(lobe, a * a / 2.0) < 1e-9, "{lobe}");

        // Off-bin sine in weak noise: sum over ±3 bins around the maximum.
        let f = 123.37 * fs / l as f64;
        let n = noise(50_000, 0.01, 3);
        let x: Vec<f64> = sine(50_000, fs, f, a, 0.0)
            .iter()
            .zip(&n)
            .map(|(s, e)| s + e)
            .collect();
        let s = welch_psd(&x, fs, l).expect("psd");
        let peak = 123;
        let lobe: f64 = s.value[peak - 3..=peak + 3].iter().sum::<f64>() * s.bin_width;
        assert!(rel(lobe, a * a / 2.0) < 0.01, "{lobe}");
    }

    #[test]
    fn welch_removes_segment_mean() {
        let x: Vec<f64> = noise(8192, 1.0, 5).iter().map(|v| v + 100.0).collect();
        let s = welch_psd(&x, 1.0, 256).expect("psd");
        assert!(s.value[0] < 1.0, "{}", s.value[0]);
    }

    #[test]
    fn order_spectrum_recovers_exact_amplitudes() {
        let n = 1024;
        let (a0, a3, phi, a10) = (0.75, 1.3, 0.9, 0.45);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let th = TAU * i as f64 / n as f64;
                a0 + a3 * (3.0 * th + phi).cos() + a10 * (10.0 * th).sin()
            })
            .collect();
        let s = order_spectrum(&x).expect("order spectrum");
        assert_eq!(s.value.len(), n / 2 + 1);
        assert_eq!(s.bin_width, 1.0);
        assert_eq!(s.segments, 1);
        assert_eq!(s.segment_len, n);
        assert_eq!(s.frequency[10], 10.0);
        for (k, v) in s.value.iter().enumerate() {
            let want = match k {
                0 => a0,
                3 => a3,
                10 => a10,
                _ => 0.0,
            };
            assert!((v - want).abs() < 1e-12, "order {k}: {v} vs {want}");
        }
        // Nyquist order of an even-length record.
        let alt: Vec<f64> = (0..8)
            .map(|i| if i % 2 == 0 { 2.0 } else { -2.0 })
            .collect();
        let s = order_spectrum(&alt).expect("order spectrum");
        assert!((s.value[4] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn segment_count_drops_trailing_partial_segment() {
        assert_eq!(segment_count(1000, 100), 19);
        assert_eq!(segment_count(1049, 100), 19);
        assert_eq!(segment_count(1050, 100), 20);
        assert_eq!(segment_count(10, 100), 1);
        assert_eq!(segment_count(10, 10), 1);
        assert_eq!(segment_count(3, 2), 2);
        assert_eq!(segment_count(1, 100), 0);
        assert_eq!(segment_count(100, 1), 0);
        assert_eq!(segment_count(100, 0), 0);
        assert_eq!(segment_count(10_000_000, 262_144), 75);
    }

    #[test]
    fn error_cases() {
        let ok = [1.0, 2.0, 3.0, 4.0];
        for f in [amplitude_spectrum, welch_psd] {
            assert_eq!(
                f(&[], 1.0, 4),
                Err(SpectrumError::TooShort { len: 0, needed: 2 })
            );
            assert_eq!(
                f(&[1.0], 1.0, 4),
                Err(SpectrumError::TooShort { len: 1, needed: 2 })
            );
            assert_eq!(f(&ok, 0.0, 4), Err(SpectrumError::BadSampleRate(0.0)));
            assert_eq!(f(&ok, -5.0, 4), Err(SpectrumError::BadSampleRate(-5.0)));
            assert_eq!(
                f(&ok, f64::INFINITY, 4),
                Err(SpectrumError::BadSampleRate(f64::INFINITY))
            );
            assert!(
                matches!(f(&ok, f64::NAN, 4), Err(SpectrumError::BadSampleRate(v)) if v.is_nan())
            );
            assert_eq!(f(&ok, 1.0, 0), Err(SpectrumError::BadSegmentLength(0)));
            assert_eq!(f(&ok, 1.0, 1), Err(SpectrumError::BadSegmentLength(1)));
            assert_eq!(
                f(&[1.0, f64::NAN, 2.0], 1.0, 4),
                Err(SpectrumError::NonFinite { index: 1 })
            );
            assert_eq!(
                f(&[1.0, 2.0, f64::NEG_INFINITY], 1.0, 2),
                Err(SpectrumError::NonFinite { index: 2 })
            );
            // Smallest valid input.
            let s = f(&[1.0, 2.0], 1.0, 2).expect("two samples");
            assert_eq!(s.value.len(), 2);
            assert!(s.value.iter().all(|v| v.is_finite()));
        }
        assert_eq!(
            order_spectrum(&[]),
            Err(SpectrumError::TooShort { len: 0, needed: 2 })
        );
        assert_eq!(
            order_spectrum(&[1.0]),
            Err(SpectrumError::TooShort { len: 1, needed: 2 })
        );
        assert_eq!(
            order_spectrum(&[0.0, f64::NAN]),
            Err(SpectrumError::NonFinite { index: 1 })
        );
        let s = order_spectrum(&[1.0, 3.0, 2.0]).expect("odd length");
        assert_eq!(s.value.len(), 2);
        assert!((s.value[0] - 2.0).abs() < 1e-12);
    }
}
