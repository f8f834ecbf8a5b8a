//! The JSON output contract of `motorgear analyze --json` (documented field by field in
//! `docs/cli.md`) and of the service's analysis results.

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::diagnostics::baseline::BaselineStats;
use crate::diagnostics::indicators::Indicators;

/// `{"records": [...], "baseline": {...}}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisReport {
    /// One entry per (file, signal column), files in the order given (chronological).
    pub records: Vec<RecordReport>,
    /// The baseline used for IRatio.
    pub baseline: BaselineReport,
}

/// The baseline: which records, and each indicator's mean/std over them, per channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineReport {
    /// Number of leading files marked as baseline.
    pub records: usize,
    /// Baseline files.
    pub files: Vec<String>,
    /// Per channel: indicator → {count, mean, std}.
    pub channels: Vec<ChannelBaseline>,
}

/// Baseline statistics of one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelBaseline {
    /// Signal column.
    pub channel: String,
    /// Indicator key → statistics.
    pub indicators: Keyed<BaselineStats>,
}

/// A map with keys in a fixed order (indicator keys in report order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Keyed<T>(pub Vec<(&'static str, T)>);

impl<T: Serialize> Serialize for Keyed<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<T> Keyed<T> {
    /// The value under `key`.
    pub fn get(&self, key: &str) -> Option<&T> {
        self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

/// The analysis of one signal column of one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordReport {
    /// File label (path as given).
    pub file: String,
    /// Signal column.
    pub channel: String,
    /// Whether this record belongs to the baseline.
    pub baseline: bool,
    /// Data rows.
    pub samples: usize,
    /// Sample rate (Hz), null when unknown (no time column or fs).
    pub fs_hz: Option<f64>,
    /// Record duration (s), null when fs is unknown.
    pub duration_s: Option<f64>,
    /// The synchronous average.
    pub asa: AsaReport,
    /// Indicators (null where undefined).
    pub indicators: Indicators,
    /// IRatio (eq 14, percent) per indicator against the baseline mean; null where undefined.
    pub iratio_percent: Keyed<Option<f64>>,
    /// Why an IRatio is null, per indicator (only the null ones).
    pub iratio_undefined: Keyed<String>,
    /// Largest peaks of the amplitude spectrum (Hz) and of the ASA's order spectrum.
    pub peaks: Vec<PeakReport>,
    /// Remarks: suspected missing pulses, non-integer mesh order, undefined indicators.
    pub warnings: Vec<String>,
    /// Spectra, with `--spectra`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectra: Option<SpectraReport>,
    /// ASA, difference and residual signals, with `--waveforms`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waveforms: Option<Waveforms>,
}

/// How the synchronous average was formed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AsaReport {
    /// Averaged shaft: sun, carrier or planet (spin relative to the carrier).
    pub target: String,
    /// Shaft the encoder or nominal speed refers to.
    pub encoder_shaft: String,
    /// Angle source: pulses, pulse-times, angle, speed, period-estimated, period-nominal.
    pub source: String,
    /// Target revolutions per encoder-shaft revolution.
    pub ratio: f64,
    /// Whole target revolutions averaged.
    pub revolutions: usize,
    /// Points per target revolution (N).
    pub samples_per_rev: usize,
    /// Mean target speed over the averaged revolutions (Hz); null without fs.
    pub mean_speed_hz: Option<f64>,
    /// Slowest and fastest single target revolution (Hz); null without fs.
    pub min_speed_hz: Option<f64>,
    /// See `min_speed_hz`.
    pub max_speed_hz: Option<f64>,
    /// Mean encoder-shaft speed (Hz); null without fs.
    pub encoder_mean_speed_hz: Option<f64>,
    /// Mean target revolution length in samples of the record.
    pub mean_period_target_samples: f64,
    /// Estimated period of the encoder shaft (samples), when there is no encoder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_samples: Option<f64>,
    /// The nominal period searched around (samples), when there is no encoder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_nominal_samples: Option<f64>,
    /// Normalised autocorrelation at the estimated period (1 = identical revolutions); for the
    /// mesh method, at one mesh period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_correlation: Option<f64>,
    /// How the period was estimated: `autocorrelation` (whole revolutions) or `mesh`; `track`
    /// for an order-tracked angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_method: Option<String>,
    /// The constant-period estimate before its refinement on the synchronous energy
    /// (samples), when the period was estimated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_unrefined_samples: Option<f64>,
    /// Synchronous RMS gained by that refinement (percent of the unrefined period's); the
    /// refined period replaces the estimate only from 0.01 %.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_refinement_gain_percent: Option<f64>,
    /// The order tracking behind an `order-tracked` angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order_tracking: Option<OrderTrackingReport>,
    /// The mesh period (samples) behind a `mesh` estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_mesh_samples: Option<f64>,
    /// Encoder pulses detected (pulse encoders).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pulses: Option<usize>,
    /// What the options said of the gearbox: `paper` (the preset), `given` (all four
    /// counts), `mesh_order` (a mesh order alone) or `unknown`.
    pub kinematics: &'static str,
    /// Mesh events per target revolution; null for an unknown gearbox.
    pub mesh_order: Option<f64>,
    /// Whether the mesh order is an integer order of the target (synchronous); true for an
    /// unknown gearbox, whose regular orders are integers.
    pub mesh_order_is_integer: bool,
    /// Order bins removed from the difference signal (the regular signal).
    pub regular_orders: usize,
    /// For an unknown gearbox: the dominant orders taken as its regular signal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_orders: Option<DominantOrdersReport>,
    /// Time (s) of the first and last averaged sample; null without fs.
    pub start_s: Option<f64>,
    /// See `start_s`.
    pub end_s: Option<f64>,
}

/// The dominant synchronous orders found in the order spectrum of an unknown gearbox's
/// average and removed as its regular signal (each with `sidebands` orders either side).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DominantOrdersReport {
    /// The orders, ascending.
    pub orders: Vec<DominantOrder>,
    /// How far above its floor (dB) an order had to stand.
    pub threshold_db: f64,
    /// Half-width (orders) of the running median that is the floor.
    pub floor_half_width: usize,
    /// The most orders taken (the ones standing highest above their floor).
    pub max_orders: usize,
    /// Orders that stood above the threshold, before that cap.
    pub above_threshold: usize,
}

/// One dominant order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DominantOrder {
    /// Shaft order (cycles per revolution).
    pub order: usize,
    /// Its peak amplitude in the average (signal units).
    pub amplitude: f64,
    /// The floor there: the local median of the order spectrum (signal units).
    pub floor: f64,
}

/// How the angle of a record without an encoder was tracked, and how good it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderTrackingReport {
    /// The tracked order (orders of the encoder shaft).
    pub order: f64,
    /// Relative half-width of the speed range searched around the nominal.
    pub speed_range: f64,
    /// The tracked order's band SNR (dB).
    pub band_snr_db: f64,
    /// Residual phase jitter of the tracked order (rad RMS).
    pub phase_jitter_rad: f64,
    /// Demodulation iterations.
    pub iterations: usize,
    /// Slowest, mean and fastest encoder-shaft speed of the tracked profile (Hz, each a mean
    /// over one nominal revolution); null without fs.
    pub min_speed_hz: Option<f64>,
    /// See `min_speed_hz`.
    pub mean_speed_hz: Option<f64>,
    /// See `min_speed_hz`.
    pub max_speed_hz: Option<f64>,
}

/// The tracked encoder-shaft speed against time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedCurve {
    /// Time (s) of each point.
    pub time_s: Vec<f64>,
    /// Encoder-shaft speed (Hz), the mean over one nominal revolution centred there.
    pub speed_hz: Vec<f64>,
}

/// One spectral peak.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakReport {
    /// `amplitude` (Hz spectrum of the raw signal) or `order` (order spectrum of the ASA).
    pub spectrum: &'static str,
    /// Peak frequency (Hz); for order peaks order × mean target speed; null without fs.
    pub frequency_hz: Option<f64>,
    /// Peak order of the target shaft; for Hz peaks f / mean target speed.
    pub order: Option<f64>,
    /// Peak amplitude (signal units, peak; Hann scalloping corrected).
    pub amplitude: f64,
    /// Nearest characteristic frequency or order within the resolution, e.g. `mesh_hz×2`.
    pub label: Option<String>,
    /// Peak minus the labelled value (Hz for amplitude peaks, orders for order peaks).
    pub label_offset: Option<f64>,
}

/// Spectra of a record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectraReport {
    /// Amplitude spectrum of the raw signal; null without fs.
    pub amplitude: Option<HzSpectrum>,
    /// Welch PSD of the raw signal; null without fs.
    pub psd: Option<PsdSpectrum>,
    /// Order spectrum of the ASA.
    pub order: OrderSpectrum,
}

/// Single-sided amplitude spectrum (Hann, amplitude-corrected: a sine of amplitude A reads A).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HzSpectrum {
    /// Bin frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// Peak amplitude per bin (signal units).
    pub amplitude: Vec<f64>,
    /// Bin spacing (Hz).
    pub bin_width_hz: f64,
    /// Segment length (samples).
    pub segment_len: usize,
    /// Segments averaged (50 % overlap, RMS averaging).
    pub segments: usize,
}

/// Welch power spectral density (Hann, 50 % overlap, one-sided density).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsdSpectrum {
    /// Bin frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// Density (signal units² / Hz).
    pub psd_per_hz: Vec<f64>,
    /// Bin spacing (Hz).
    pub bin_width_hz: f64,
    /// Segment length (samples).
    pub segment_len: usize,
    /// Segments averaged.
    pub segments: usize,
}

/// Order spectrum of the ASA (no window, peak amplitude per integer order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderSpectrum {
    /// Orders 0..N/2 of the target shaft.
    pub order: Vec<f64>,
    /// Peak amplitude (signal units).
    pub amplitude: Vec<f64>,
}

/// Derived signals over one target revolution (N points; angle k·2π/N).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Waveforms {
    /// Angle of each point (rad).
    pub angle_rad: Vec<f64>,
    /// Time axis at the mean speed (s), the paper's view; null without fs.
    pub time_s: Option<Vec<f64>>,
    /// Synchronous average.
    pub asa: Vec<f64>,
    /// Difference signal.
    pub difference: Vec<f64>,
    /// Residual signal.
    pub residual: Vec<f64>,
    /// Regular signal.
    pub regular: Vec<f64>,
    /// The order-tracked speed against time, for an `order-tracked` angle with fs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedCurve>,
}
