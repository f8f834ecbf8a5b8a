//! Analysis options: the CLI's flags and the API's query parameters (snake_case), validated
//! before any data is read.

use serde::{Deserialize, Serialize};

use crate::diagnostics::kinematics::Shaft;

use super::error::AnalysisError;

/// How the encoder column (or file) encodes the shaft's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum EncoderKind {
    /// A tachometer/encoder pulse waveform (`ppr` pulses per revolution).
    Pulses,
    /// Pulse instants in seconds, one per row (only in `encoder_file`).
    PulseTimes,
    /// Shaft angle in radians, wrapped or unwrapped.
    Angle,
    /// Shaft speed in Hz (revolutions per second).
    Speed,
}

impl EncoderKind {
    /// Name as in the CLI and the reports.
    pub fn name(self) -> &'static str {
        match self {
            EncoderKind::Pulses => "pulses",
            EncoderKind::PulseTimes => "pulse-times",
            EncoderKind::Angle => "angle",
            EncoderKind::Speed => "speed",
        }
    }
}

/// How the period of a record without an encoder is estimated around the nominal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PeriodMethod {
    /// The mesh method when the mesh clearly repeats in the signal, the revolution
    /// autocorrelation otherwise (with a warning).
    #[default]
    Auto,
    /// Autocorrelation of successive revolutions of the encoder shaft.
    Autocorrelation,
    /// The mesh period (autocorrelation at one mesh period, refined on the mesh's spectral
    /// lines) times the mesh order per encoder-shaft revolution from the kinematics.
    Mesh,
    /// Tacholess order tracking: the angle at every sample from the phase of the tracked
    /// order (`track_order`, default the mesh), for a speed that varies within `speed_range`
    /// of the nominal; a constant period (as `auto`) when it cannot track, with a warning.
    Track,
}

impl PeriodMethod {
    /// Name as in the CLI and the reports.
    pub fn name(self) -> &'static str {
        match self {
            PeriodMethod::Auto => "auto",
            PeriodMethod::Autocorrelation => "autocorrelation",
            PeriodMethod::Mesh => "mesh",
            PeriodMethod::Track => "track",
        }
    }
}

/// A preset stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Gearbox {
    /// The paper's PG1 (table 1): Z_s = 13, Z_p = 24, Z_r = 62, four planets.
    Paper,
}

/// How much of the gearbox the options describe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kinematics {
    /// `gearbox=paper` (its counts possibly overridden).
    Paper,
    /// All four of `zs`, `zp`, `zr`, `planets`.
    Given,
    /// Only a `mesh_order` of the encoder's shaft.
    MeshOrder,
    /// Nothing: the regular signal is found in the order spectrum of the average.
    Unknown,
}

impl Kinematics {
    /// Name as in the reports (`asa.kinematics`).
    pub fn name(self) -> &'static str {
        match self {
            Kinematics::Paper => "paper",
            Kinematics::Given => "given",
            Kinematics::MeshOrder => "mesh_order",
            Kinematics::Unknown => "unknown",
        }
    }
}

/// The shaft the encoder (or the nominal speed/period) measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EncoderShaft {
    /// The sun (input) shaft; on the paper's rig it turns with the motor.
    #[default]
    Sun,
    /// The carrier (output) shaft.
    Carrier,
}

impl EncoderShaft {
    /// As a shaft of the stage.
    pub fn shaft(self) -> Shaft {
        match self {
            EncoderShaft::Sun => Shaft::Sun,
            EncoderShaft::Carrier => Shaft::Carrier,
        }
    }
}

/// The shaft whose revolutions are averaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Target {
    /// The shaft the encoder is on.
    #[default]
    Encoder,
    /// The sun.
    Sun,
    /// The carrier.
    Carrier,
    /// A planet's spin relative to the carrier.
    Planet,
}

/// Every option of an analysis. Field names are the CLI flags in snake_case (the same struct
/// parses both, so they cannot drift apart); units in the names or the doc comments. The
/// clap defaults repeat [`Default`]; a test checks that they agree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisOptions {
    /// Vibration column(s) to analyse (each gives one record in the report).
    #[arg(long, required = true, value_delimiter = ',', value_name = "COL")]
    pub signal: Vec<String>,
    /// Time column (s); uniform sampling required. Excludes `fs`.
    #[arg(long, value_name = "COL")]
    pub time: Option<String>,
    /// Sample rate (Hz) when there is no time column.
    #[arg(long, value_name = "HZ")]
    pub fs: Option<f64>,
    /// Encoder column (in the signal file, or in `encoder_file`).
    #[arg(long, value_name = "COL")]
    pub encoder: Option<String>,
    /// How the encoder encodes motion (default `pulses`).
    #[arg(long, value_enum)]
    pub encoder_kind: Option<EncoderKind>,
    /// Separate encoder CSV (pulse times, or angle/speed/pulses vs its own time column).
    #[arg(long, value_name = "FILE")]
    pub encoder_file: Option<String>,
    /// Time column (s) of `encoder_file` (default `time`; unused for `pulse-times`). Its
    /// clock must be the signal's: t = 0 at the first signal row when `fs` is given, the
    /// signal's time column otherwise.
    #[arg(long, value_name = "COL")]
    pub encoder_time: Option<String>,
    /// Pulses per revolution of a pulse encoder (default 1).
    #[arg(long, value_name = "N")]
    pub ppr: Option<u32>,
    /// No encoder: nominal speed (Hz) of the encoder shaft; the true period is estimated.
    #[arg(long, value_name = "HZ")]
    pub shaft_hz: Option<f64>,
    /// No encoder: nominal period (samples per encoder-shaft revolution); refined.
    #[arg(long, value_name = "P")]
    pub period_samples: Option<f64>,
    /// Relative half-width of the period search around the nominal (0 = use the nominal).
    #[arg(long, default_value_t = 0.05, value_name = "FRACTION")]
    pub period_tolerance: f64,
    /// No encoder: how the period is estimated. `mesh` uses the kinematics and is needed when
    /// the mesh dominates and is not an integer order of the shaft (a planetary sun), where
    /// successive revolutions look most alike a whole number of mesh periods apart instead.
    #[arg(long, value_enum, default_value_t = PeriodMethod::Auto)]
    pub period_method: PeriodMethod,
    /// No encoder, order tracking: the tracked order, in orders of the encoder shaft
    /// (default the mesh order per encoder-shaft revolution).
    #[arg(long, value_name = "ORDER")]
    pub track_order: Option<f64>,
    /// No encoder, order tracking: relative half-width of the speed range around the nominal
    /// speed in which the tracked order is searched (0.2 = ±20 %).
    #[arg(long, default_value_t = 0.2, value_name = "FRACTION")]
    pub speed_range: f64,
    /// A preset stage: `paper`, the paper's 13/24/62 with four planets (`zs`, `zp`, `zr`,
    /// `planets` given with it override its counts). Without it and without all four counts
    /// (or a `mesh_order`), the gearbox is unknown and the regular signal is found in the data.
    #[arg(long, value_enum, value_name = "PRESET")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gearbox: Option<Gearbox>,
    /// Sun teeth Z_s (with `zp`, `zr` and `planets`, or overriding `gearbox`'s).
    #[arg(long, value_name = "N")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zs: Option<u32>,
    /// Planet teeth Z_p.
    #[arg(long, value_name = "N")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zp: Option<u32>,
    /// Ring teeth Z_r.
    #[arg(long, value_name = "N")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zr: Option<u32>,
    /// Number of planets.
    #[arg(long, value_name = "N")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planets: Option<u32>,
    /// The shaft the encoder (or nominal speed) refers to.
    #[arg(long, value_enum, default_value_t = EncoderShaft::Sun)]
    pub encoder_shaft: EncoderShaft,
    /// The shaft whose revolutions are averaged.
    #[arg(long, value_enum, default_value_t = Target::Encoder)]
    pub target: Target,
    /// Mesh events per target revolution (default from the kinematics; alone, without a
    /// stage, it describes the mesh of the encoder's shaft only).
    #[arg(long, value_name = "ORDER")]
    pub mesh_order: Option<f64>,
    /// Points per target revolution in the average (a power of two; default: the next power
    /// of two above the longest revolution in samples).
    #[arg(long, value_name = "N")]
    pub samples_per_rev: Option<usize>,
    /// Mesh harmonics removed (default: all up to the Nyquist order).
    #[arg(long, value_name = "H")]
    pub harmonics: Option<usize>,
    /// Shaft-order sidebands removed on each side of each mesh harmonic (default 0).
    #[arg(long, default_value_t = 0, value_name = "K")]
    pub sidebands: usize,
    /// Shaft orders 1..=N removed from the difference signal (default 0).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub remove_shaft_orders: usize,
    /// Segment length (samples) of the amplitude spectrum (default min(record, 262144)).
    #[arg(long, value_name = "SAMPLES")]
    pub spectrum_segment: Option<usize>,
    /// Segment length (samples) of the Welch PSD (default min(record, 4096)).
    #[arg(long, value_name = "SAMPLES")]
    pub welch_segment: Option<usize>,
    /// Highest frequency (Hz) kept in reported spectra (default: Nyquist).
    #[arg(long, value_name = "HZ")]
    pub max_frequency_hz: Option<f64>,
    /// Peaks reported per spectrum.
    #[arg(long, default_value_t = 10)]
    pub peaks: usize,
    /// Supply frequency (Hz) of the driving motor, to label motor lines (eqs 10-12).
    #[arg(long, value_name = "HZ")]
    pub supply_hz: Option<f64>,
    /// Motor poles P.
    #[arg(long, default_value_t = 4)]
    pub poles: u32,
    /// Motor rotor bars R.
    #[arg(long, default_value_t = 40)]
    pub rotor_bars: u32,
    /// Field delimiter of the CSV files (one ASCII character).
    #[arg(long, default_value_t = ',')]
    pub delimiter: char,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        Self {
            signal: Vec::new(),
            time: None,
            fs: None,
            encoder: None,
            encoder_kind: None,
            encoder_file: None,
            encoder_time: None,
            ppr: None,
            shaft_hz: None,
            period_samples: None,
            period_tolerance: 0.05,
            period_method: PeriodMethod::Auto,
            track_order: None,
            speed_range: 0.2,
            gearbox: None,
            zs: None,
            zp: None,
            zr: None,
            planets: None,
            encoder_shaft: EncoderShaft::Sun,
            target: Target::Encoder,
            mesh_order: None,
            samples_per_rev: None,
            harmonics: None,
            sidebands: 0,
            remove_shaft_orders: 0,
            spectrum_segment: None,
            welch_segment: None,
            max_frequency_hz: None,
            peaks: 10,
            supply_hz: None,
            poles: 4,
            rotor_bars: 40,
            delimiter: ',',
        }
    }
}

/// Where the shaft angle comes from, after validation.
#[derive(Debug, Clone, PartialEq)]
pub enum AngleSource {
    /// An encoder column in the signal file.
    Column {
        /// Column name.
        column: String,
        /// Encoding.
        kind: EncoderKind,
    },
    /// A separate encoder file.
    File {
        /// Path.
        path: String,
        /// Column with the pulse times, angle, speed or pulse waveform.
        column: String,
        /// Time column (not for pulse times).
        time: Option<String>,
        /// Encoding.
        kind: EncoderKind,
    },
    /// No encoder: a nominal period in samples (from `period_samples` or fs/`shaft_hz`),
    /// refined from the signal.
    Nominal {
        /// Period from `period_samples`, if given.
        period_samples: Option<f64>,
        /// Speed from `shaft_hz`, if given.
        shaft_hz: Option<f64>,
    },
}

/// Most signal columns in one analysis (each is a full analysis of its own).
pub const MAX_SIGNALS: usize = 64;

pub(super) fn bad(field: &'static str, message: impl Into<String>) -> AnalysisError {
    AnalysisError::Options {
        field,
        message: message.into(),
    }
}

/// A number as a user would write it: plain in the usual range, in exponent form when it
/// is huge or tiny (so that `1e300` is not echoed as 301 digits).
fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn positive(field: &'static str, v: Option<f64>, max: f64) -> Result<(), AnalysisError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => Err(bad(
            field,
            format!(
                "must be a positive number not above {max:e}, got {}",
                shown(x)
            ),
        )),
        _ => Ok(()),
    }
}

impl AnalysisOptions {
    /// Checks the options on their own (no data yet) and says where the angle comes from.
    pub fn validate(&self) -> Result<AngleSource, AnalysisError> {
        self.check_values()?;
        let source = self.angle_source()?;
        self.check_period_kinematics()?;
        Ok(source)
    }

    /// Checks each option's own range (and the few pairs that exclude each other outright).
    fn check_values(&self) -> Result<(), AnalysisError> {
        if self.signal.is_empty() {
            return Err(bad("signal", "name at least one vibration column"));
        }
        if self.signal.len() > MAX_SIGNALS {
            return Err(bad(
                "signal",
                format!(
                    "at most {MAX_SIGNALS} columns in one analysis, got {}",
                    self.signal.len()
                ),
            ));
        }
        if let Some(s) = self.signal.iter().find(|s| s.trim().is_empty()) {
            return Err(bad("signal", format!("empty column name {s:?}")));
        }
        for (i, s) in self.signal.iter().enumerate() {
            if self.signal[..i].contains(s) {
                return Err(bad("signal", format!("column {s:?} is named twice")));
            }
        }
        if self.time.is_some() && self.fs.is_some() {
            return Err(bad(
                "fs",
                "give either a time column or a sample rate, not both",
            ));
        }
        positive("fs", self.fs, 1e9)?;
        positive("shaft_hz", self.shaft_hz, 1e6)?;
        positive("period_samples", self.period_samples, 1e9)?;
        positive("mesh_order", self.mesh_order, 1e6)?;
        positive("track_order", self.track_order, 1e6)?;
        if !(self.speed_range.is_finite() && self.speed_range > 0.0 && self.speed_range < 0.5) {
            return Err(bad(
                "speed_range",
                format!("must be in (0, 0.5), got {}", shown(self.speed_range)),
            ));
        }
        positive("max_frequency_hz", self.max_frequency_hz, 1e9)?;
        positive("supply_hz", self.supply_hz, 1e5)?;
        if !(self.period_tolerance.is_finite() && (0.0..0.5).contains(&self.period_tolerance)) {
            return Err(bad(
                "period_tolerance",
                format!("must be in [0, 0.5), got {}", self.period_tolerance),
            ));
        }
        self.check_kinematics()?;
        if let Some(n) = self.samples_per_rev {
            if !n.is_power_of_two()
                || !(8..=crate::diagnostics::asa::MAX_SAMPLES_PER_REV).contains(&n)
            {
                return Err(bad(
                    "samples_per_rev",
                    format!("must be a power of two from 8 to 4194304, got {n}"),
                ));
            }
        }
        for (field, v) in [
            ("spectrum_segment", self.spectrum_segment),
            ("welch_segment", self.welch_segment),
        ] {
            if let Some(n) = v {
                if !(16..=1 << 26).contains(&n) {
                    return Err(bad(
                        field,
                        format!("must be 16 to 67108864 samples, got {n}"),
                    ));
                }
            }
        }
        if let Some(0) = self.harmonics {
            return Err(bad(
                "harmonics",
                "must be at least 1 (omit it for all harmonics)",
            ));
        }
        // Counts beyond the largest average's Nyquist order have no further effect.
        let max_order = crate::diagnostics::asa::MAX_SAMPLES_PER_REV / 2;
        for (field, v) in [
            ("harmonics", self.harmonics.unwrap_or(1)),
            ("sidebands", self.sidebands),
            ("remove_shaft_orders", self.remove_shaft_orders),
        ] {
            if v > max_order {
                return Err(bad(field, format!("at most {max_order}, got {v}")));
            }
        }
        if self.peaks > 1000 {
            return Err(bad("peaks", format!("at most 1000, got {}", self.peaks)));
        }
        if self.poles == 0 || self.poles % 2 != 0 || self.poles > 200 {
            return Err(bad(
                "poles",
                format!(
                    "must be an even number of poles (not pole pairs), got {}",
                    self.poles
                ),
            ));
        }
        if self.rotor_bars == 0 || self.rotor_bars > 10_000 {
            return Err(bad(
                "rotor_bars",
                format!("must be 1 to 10000, got {}", self.rotor_bars),
            ));
        }
        if !self.delimiter.is_ascii() || matches!(self.delimiter, '"' | '\n' | '\r') {
            return Err(bad(
                "delimiter",
                format!(
                    "must be one ASCII character other than a quote or a line end, got {:?}",
                    self.delimiter
                ),
            ));
        }
        if let Some(p) = self.ppr {
            if p == 0 || p > 1_000_000 {
                return Err(bad(
                    "ppr",
                    format!("must be 1 to 1000000 pulses per revolution, got {p}"),
                ));
            }
        }
        Ok(())
    }

    /// Where the shaft angle comes from, with the options that must (not) go with it.
    fn angle_source(&self) -> Result<AngleSource, AnalysisError> {
        let has_time_base = self.time.is_some() || self.fs.is_some();
        let nominal = self.shaft_hz.is_some() || self.period_samples.is_some();
        if self.period_method != PeriodMethod::Auto && !nominal {
            return Err(bad(
                "period_method",
                format!(
                    "period_method {} applies only without an encoder, with a nominal shaft_hz or period_samples",
                    self.period_method.name()
                ),
            ));
        }
        if self.track_order.is_some() && !nominal {
            return Err(bad(
                "track_order",
                "track_order applies only without an encoder, with a nominal shaft_hz or period_samples",
            ));
        }
        if self.shaft_hz.is_some() && self.period_samples.is_some() {
            return Err(bad(
                "period_samples",
                "give either shaft_hz or period_samples, not both",
            ));
        }
        match (&self.encoder, &self.encoder_file, nominal) {
            (None, None, false) => Err(bad(
                "encoder",
                "no shaft reference: give an encoder column (encoder, encoder_kind), an encoder_file, or a nominal shaft_hz or period_samples",
            )),
            (None, Some(_), _) => Err(bad("encoder", "encoder_file needs encoder: the column holding pulse times, angle, speed or pulses")),
            (Some(_), _, true) => Err(bad(
                "shaft_hz",
                "give either an encoder or a nominal speed/period, not both",
            )),
            (None, None, true) => {
                if self.shaft_hz.is_some() && !has_time_base {
                    return Err(bad("shaft_hz", "a nominal speed in Hz needs a time column or fs; or give period_samples"));
                }
                if self.encoder_kind.is_some() || self.ppr.is_some() {
                    return Err(bad("encoder_kind", "encoder_kind and ppr need an encoder column"));
                }
                Ok(AngleSource::Nominal {
                    period_samples: self.period_samples,
                    shaft_hz: self.shaft_hz,
                })
            }
            (Some(column), file, false) => {
                let kind = self.encoder_kind.unwrap_or(EncoderKind::Pulses);
                if self.ppr.is_some() && !matches!(kind, EncoderKind::Pulses | EncoderKind::PulseTimes) {
                    return Err(bad("ppr", format!("ppr applies to pulse encoders, not encoder_kind {}", kind.name())));
                }
                if self.signal.iter().any(|s| s == column) {
                    return Err(bad("encoder", format!("column {column:?} is both a signal and the encoder")));
                }
                match file {
                    None => {
                        if kind == EncoderKind::PulseTimes {
                            return Err(bad("encoder_kind", "pulse-times needs a separate encoder_file; for a pulse waveform in the signal file use pulses"));
                        }
                        if kind == EncoderKind::Speed && !has_time_base {
                            return Err(bad("encoder_kind", "a speed encoder (Hz) needs a time column or fs"));
                        }
                        if self.encoder_time.is_some() {
                            return Err(bad("encoder_time", "encoder_time applies only to an encoder_file"));
                        }
                        Ok(AngleSource::Column { column: column.clone(), kind })
                    }
                    Some(path) => {
                        if !has_time_base {
                            return Err(bad("encoder_file", "a separate encoder file is matched by time: give the signal's time column or fs"));
                        }
                        let time = (kind != EncoderKind::PulseTimes)
                            .then(|| self.encoder_time.clone().unwrap_or_else(|| "time".into()));
                        Ok(AngleSource::File { path: path.clone(), column: column.clone(), time, kind })
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> AnalysisOptions {
        AnalysisOptions {
            signal: vec!["vib".into()],
            fs: Some(20_000.0),
            encoder: Some("enc".into()),
            ..Default::default()
        }
    }

    fn paper() -> AnalysisOptions {
        AnalysisOptions {
            gearbox: Some(Gearbox::Paper),
            ..base()
        }
    }

    #[test]
    fn the_paper_preset_gives_its_stage_and_validates() {
        let o = paper();
        assert_eq!(
            o.validate().unwrap(),
            AngleSource::Column {
                column: "enc".into(),
                kind: EncoderKind::Pulses
            }
        );
        assert_eq!(o.kinematics(), Kinematics::Paper);
        assert_eq!(o.target_shaft(), Shaft::Sun);
        assert!((o.mesh_order_value().unwrap() - 62.0 * 13.0 / 75.0).abs() < 1e-12);
        let planet = AnalysisOptions {
            target: Target::Planet,
            ..paper()
        };
        assert!((planet.mesh_order_value().unwrap() - 24.0).abs() < 1e-12);
        assert!((planet.ratio() - 62.0 * 13.0 / (24.0 * 75.0)).abs() < 1e-12);
    }

    #[test]
    fn contradictions_name_the_field() {
        let field = |o: AnalysisOptions| match o.validate() {
            Err(AnalysisError::Options { field, .. }) => field,
            other => panic!("expected an options error, got {other:?}"),
        };
        assert_eq!(
            field(AnalysisOptions {
                signal: vec![],
                ..base()
            }),
            "signal"
        );
        assert_eq!(
            field(AnalysisOptions {
                signal: vec!["a".into(), "a".into()],
                ..base()
            }),
            "signal"
        );
        assert_eq!(
            field(AnalysisOptions {
                time: Some("t".into()),
                ..base()
            }),
            "fs"
        );
        assert_eq!(
            field(AnalysisOptions {
                fs: Some(-3.0),
                ..base()
            }),
            "fs"
        );
        assert_eq!(
            field(AnalysisOptions {
                encoder: None,
                ..base()
            }),
            "encoder"
        );
        assert_eq!(
            field(AnalysisOptions {
                shaft_hz: Some(30.0),
                ..base()
            }),
            "shaft_hz"
        );
        assert_eq!(
            field(AnalysisOptions {
                samples_per_rev: Some(1000),
                ..base()
            }),
            "samples_per_rev"
        );
        assert_eq!(
            field(AnalysisOptions {
                period_method: PeriodMethod::Mesh,
                ..base()
            }),
            "period_method"
        );
        let nominal = AnalysisOptions {
            encoder: None,
            shaft_hz: Some(30.0),
            period_method: PeriodMethod::Mesh,
            ..paper()
        };
        assert!(nominal.validate().is_ok());
        let tracked = AnalysisOptions {
            period_method: PeriodMethod::Track,
            track_order: Some(24.0),
            speed_range: 0.3,
            ..nominal.clone()
        };
        assert!(tracked.validate().is_ok());
        assert_eq!(
            field(AnalysisOptions {
                speed_range: 0.5,
                ..tracked.clone()
            }),
            "speed_range"
        );
        assert_eq!(
            field(AnalysisOptions {
                track_order: Some(-1.0),
                ..tracked
            }),
            "track_order"
        );
        assert_eq!(
            field(AnalysisOptions {
                track_order: Some(24.0),
                ..base()
            }),
            "track_order"
        );
        assert_eq!(
            field(AnalysisOptions {
                zr: Some(10),
                ..paper()
            }),
            "zr"
        );
        assert_eq!(
            field(AnalysisOptions {
                zp: Some(2),
                ..paper()
            }),
            "zp"
        );
        assert_eq!(
            field(AnalysisOptions {
                planets: Some(0),
                ..paper()
            }),
            "planets"
        );
        assert_eq!(
            field(AnalysisOptions {
                encoder_kind: Some(EncoderKind::PulseTimes),
                ..base()
            }),
            "encoder_kind"
        );
        assert_eq!(
            field(AnalysisOptions {
                ppr: Some(0),
                ..base()
            }),
            "ppr"
        );
        let nominal = AnalysisOptions {
            encoder: None,
            fs: None,
            shaft_hz: Some(30.0),
            ..base()
        };
        assert_eq!(field(nominal), "shaft_hz");
        let ok = AnalysisOptions {
            encoder: None,
            fs: None,
            period_samples: Some(2151.0),
            ..base()
        };
        assert!(matches!(ok.validate(), Ok(AngleSource::Nominal { .. })));
    }

    #[test]
    fn clap_defaults_agree_with_default() {
        use clap::Parser;
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            o: AnalysisOptions,
        }
        let cli = Cli::try_parse_from(["x", "--signal", "vib"]).unwrap();
        let expect = AnalysisOptions {
            signal: vec!["vib".into()],
            ..Default::default()
        };
        assert_eq!(cli.o, expect);
        let cli = Cli::try_parse_from([
            "x",
            "--signal",
            "a1,a2",
            "--encoder-kind",
            "pulse-times",
            "--target",
            "planet",
        ])
        .unwrap();
        assert_eq!(cli.o.signal, vec!["a1", "a2"]);
        assert_eq!(cli.o.encoder_kind, Some(EncoderKind::PulseTimes));
    }

    #[test]
    fn options_deserialize_from_snake_case_and_reject_unknown_fields() {
        let o: AnalysisOptions = serde_json::from_str(
            r#"{"signal":["a1"],"period_samples":2151,"target":"planet","encoder_shaft":"carrier"}"#,
        )
        .unwrap();
        assert_eq!(o.target, Target::Planet);
        assert_eq!(o.encoder_shaft, EncoderShaft::Carrier);
        assert!(serde_json::from_str::<AnalysisOptions>(r#"{"signals":["a1"]}"#).is_err());
        let k: EncoderKind = serde_json::from_str(r#""pulse-times""#).unwrap();
        assert_eq!(k, EncoderKind::PulseTimes);
    }

    #[test]
    fn kinematics_are_known_only_when_described() {
        let field = |o: AnalysisOptions| match o.validate() {
            Err(AnalysisError::Options { field, message }) => (field, message),
            other => panic!("expected an options error, got {other:?}"),
        };
        assert_eq!(base().kinematics(), Kinematics::Unknown);
        assert_eq!(base().stage(), None);
        assert_eq!(base().mesh_order_value(), None);
        assert_eq!(base().ratio(), 1.0);
        assert!(base().validate().is_ok());
        // All four counts: given; some of them: an error naming the first missing one.
        let given = AnalysisOptions {
            zs: Some(32),
            zp: Some(20),
            zr: Some(72),
            planets: Some(3),
            ..base()
        };
        assert_eq!(given.kinematics(), Kinematics::Given);
        assert_eq!(given.stage().unwrap().sun_teeth, 32);
        let (f, m) = field(AnalysisOptions {
            zs: Some(13),
            zr: Some(62),
            ..base()
        });
        assert_eq!(f, "zp");
        assert!(
            m.contains("zp, planets") && m.contains("gearbox=paper"),
            "{m}"
        );
        // Counts with the preset override its own.
        let over = AnalysisOptions {
            zr: Some(70),
            ..paper()
        };
        assert_eq!(over.stage().unwrap().ring_teeth, 70);
        assert_eq!(over.stage().unwrap().sun_teeth, 13);
        // A mesh order alone: no stage, the target must be the encoder's shaft.
        let by_hand = AnalysisOptions {
            mesh_order: Some(160.0),
            ..base()
        };
        assert_eq!(by_hand.kinematics(), Kinematics::MeshOrder);
        assert_eq!(by_hand.stage(), None);
        assert_eq!(by_hand.mesh_order_value(), Some(160.0));
        assert!(by_hand.validate().is_ok());
        let (f, _) = field(AnalysisOptions {
            target: Target::Carrier,
            ..by_hand.clone()
        });
        assert_eq!(f, "target");
        assert!(AnalysisOptions {
            target: Target::Sun,
            ..by_hand
        }
        .validate()
        .is_ok());
        assert_eq!(
            field(AnalysisOptions {
                target: Target::Planet,
                ..base()
            })
            .0,
            "target"
        );
        assert_eq!(
            field(AnalysisOptions {
                harmonics: Some(3),
                ..base()
            })
            .0,
            "harmonics"
        );
        // Without a mesh order: no mesh period, and tracking needs its order.
        let nominal = AnalysisOptions {
            encoder: None,
            period_samples: Some(2151.0),
            ..base()
        };
        assert!(nominal.validate().is_ok());
        assert_eq!(
            field(AnalysisOptions {
                period_method: PeriodMethod::Mesh,
                ..nominal.clone()
            })
            .0,
            "period_method"
        );
        assert_eq!(
            field(AnalysisOptions {
                period_method: PeriodMethod::Track,
                ..nominal.clone()
            })
            .0,
            "track_order"
        );
        assert!(AnalysisOptions {
            period_method: PeriodMethod::Track,
            track_order: Some(160.0),
            ..nominal
        }
        .validate()
        .is_ok());
        // Left out, they are not echoed in the JSON of the options.
        let v = serde_json::to_value(base()).unwrap();
        assert!(v.get("zs").is_none() && v.get("gearbox").is_none(), "{v}");
        let v = serde_json::to_value(paper()).unwrap();
        assert_eq!(v["gearbox"], "paper");
    }
}
