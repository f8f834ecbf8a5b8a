//! One file through the pipeline: read the columns, build the shaft angle (encoder, separate
//! encoder file, or a period estimated from the signal), average every signal channel over
//! whole target revolutions, split it into regular/residual/difference signals, compute the
//! indicators, spectra and labelled peaks. NA4 and IRatio need the history and are added by
//! [`super::history`].

use std::path::Path;

use crate::diagnostics::asa::{synchronous_average, AsaError, SynchronousAverage};
use crate::diagnostics::encoder::{
    angle_track, detect_rising_edges, AngleTrack, EncoderError, EncoderInput,
};
use crate::diagnostics::frequencies::{
    gear_frequencies, label_candidates, motor_frequencies, MotorSpec,
};
use crate::diagnostics::indicators::{record_indicators, Indicators, Moments, INDICATOR_KEYS};
use crate::diagnostics::peaks::{find_peaks, label_peaks, Candidate, Peak, PeakWindow};
use crate::diagnostics::regular_lines::RegularLines;
use crate::diagnostics::residual::Decomposition;
use crate::diagnostics::spectrum::{
    amplitude_spectrum, order_spectrum, welch_psd, Spectrum, SpectrumError,
};
use crate::ingest::{self, ColumnTable, IngestErrorKind, ReadOptions, TimeBase};
use crate::progress::Progress;

use super::error::AnalysisError;
use super::options::{AnalysisOptions, AngleSource, EncoderKind, PeriodMethod};
use super::regular_signal::{dominant_orders_report, regular_split, unknown_gearbox_warning};
use super::report::{
    AsaReport, HzSpectrum, Keyed, OrderSpectrum, OrderTrackingReport, PeakReport, PsdSpectrum,
    RecordReport, SpectraReport, SpeedCurve, Waveforms,
};
use super::shaft_angle::{Angle, Tracking};
use super::tacholess::angle_from_period;

/// Optional outputs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Outputs {
    /// Include spectra in the report.
    pub spectra: bool,
    /// Include the ASA, difference, residual and regular waveforms.
    pub waveforms: bool,
}

/// One channel's result before the history is known.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelResult {
    /// The report, with `na4` and IRatio still empty.
    pub report: RecordReport,
    /// Central moments of the residual, for NA4 over the history.
    pub residual: Moments,
}

/// Default amplitude-spectrum segment (samples): 2^18, about 13 s at 20 kHz.
pub const DEFAULT_SPECTRUM_SEGMENT: usize = 1 << 18;
/// Default Welch segment (samples).
pub const DEFAULT_WELCH_SEGMENT: usize = 4096;
const PEAK_PROMINENCE_DB: f64 = 10.0;

fn map_ingest(e: ingest::IngestError) -> AnalysisError {
    if e.kind == IngestErrorKind::Cancelled {
        AnalysisError::Cancelled
    } else {
        AnalysisError::Ingest(e)
    }
}

/// Turns an encoder error into a located data error (`table` holds the encoder column).
fn encoder_error(e: EncoderError, table: &ColumnTable, column: &str) -> AnalysisError {
    let line = match e {
        EncoderError::AngleNotMonotonic { index, .. }
        | EncoderError::NotRadians { index, .. }
        | EncoderError::NegativeSpeed { index, .. }
        | EncoderError::TimesNotIncreasing { index, .. } => Some(table.line_of_row(index)),
        _ => None,
    };
    AnalysisError::Data {
        file: table.file.clone(),
        line,
        column: Some(column.to_string()),
        message: e.to_string(),
    }
}

/// The CSV reading options of an analysis.
fn read_options(opts: &AnalysisOptions) -> ReadOptions {
    ReadOptions {
        delimiter: opts.delimiter as u8,
        ..ReadOptions::default()
    }
}

/// Analyses every signal channel of one file: reads the columns the options name, then
/// [`analyze_table`].
pub fn analyze_file(
    path: &Path,
    label: &str,
    opts: &AnalysisOptions,
    source: &AngleSource,
    outputs: Outputs,
    progress: &dyn Progress,
) -> Result<Vec<ChannelResult>, AnalysisError> {
    let read = read_options(opts);
    let mut select: Vec<&str> = opts.signal.iter().map(String::as_str).collect();
    if let Some(t) = &opts.time {
        select.push(t);
    }
    if let AngleSource::Column { column, .. } = source {
        select.push(column);
    }
    progress.report(0.0, "reading CSV");
    let cancel = || progress.cancelled();
    let table = ingest::read_columns(path, label, &select, &read, &cancel).map_err(map_ingest)?;
    analyze_table(table, opts, source, outputs, progress)
}

/// Analyses every signal channel of a record whose columns are already in memory (as
/// [`analyze_file`] reads them from a file, or as a simulation holds them): the shaft angle,
/// the angular-synchronous average over the target shaft, then [`analyze_channel`] per signal.
/// `table.file` names the record in errors and reports.
pub fn analyze_table(
    mut table: ColumnTable,
    opts: &AnalysisOptions,
    source: &AngleSource,
    outputs: Outputs,
    progress: &dyn Progress,
) -> Result<Vec<ChannelResult>, AnalysisError> {
    let read = read_options(opts);
    let label = table.file.clone();
    let label = label.as_str();
    let time_base = match &opts.time {
        Some(t) => Some(ingest::uniform_time(&table, t)?),
        None => opts.fs.map(|fs| TimeBase {
            t0_s: 0.0,
            dt_s: 1.0 / fs,
        }),
    };
    let fs = time_base.map(|t| t.fs_hz());
    let rows = table.rows;
    progress.report(0.5, "building the shaft angle");
    let channels: Vec<(String, Vec<f64>)> = opts
        .signal
        .iter()
        .map(|s| {
            (
                s.clone(),
                table.take(s).map(|c| c.values).unwrap_or_default(),
            )
        })
        .collect();
    // The time column is not needed past its grid (unless it is the encoder's column too).
    if let Some(t) = &opts.time {
        if !matches!(source, AngleSource::Column { column, .. } if column == t) {
            let _ = table.take(t);
        }
    }
    let slices: Vec<&[f64]> = channels.iter().map(|(_, v)| v.as_slice()).collect();
    // The amplitude spectra need only the raw channels: they are computed on another thread
    // while this one builds the angle and the average.
    let (built, amplitude) = std::thread::scope(|scope| {
        let amplitude = fs.map(|fs| {
            let slices = &slices;
            scope.spawn(move || {
                slices
                    .iter()
                    .map(|raw| raw_amplitude_spectrum(raw, fs, opts))
                    .collect::<Vec<_>>()
            })
        });
        let built = angle_and_average(
            &mut table, source, opts, time_base, &slices, &read, progress,
        );
        (built, amplitude.map(|h| h.join()))
    });
    let (angle, avg) = built?;
    let mut amplitude: Vec<Option<Result<Spectrum, SpectrumError>>> = match amplitude {
        Some(Ok(spectra)) => spectra.into_iter().map(Some).collect(),
        Some(Err(_)) => {
            return Err(AnalysisError::data(
                label,
                None,
                "internal error: the spectrum thread failed".to_string(),
            ))
        }
        None => vec![None; slices.len()],
    };
    progress.report(0.8, "indicators and spectra");
    let record = RecordContext {
        file: label,
        avg: &avg,
        angle: &angle,
        opts,
        fs,
        time_base,
        rows,
        outputs,
    };
    let mut results = Vec::with_capacity(channels.len());
    for (k, (name, raw)) in channels.iter().enumerate() {
        if progress.cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let amp = amplitude.get_mut(k).and_then(Option::take);
        results.push(analyze_channel(&record, name, raw, k, amp)?);
    }
    progress.report(1.0, "done");
    Ok(results)
}

/// The shaft angle ([`build_angle`]) and the angular-synchronous average of the channels on
/// it.
fn angle_and_average(
    table: &mut ColumnTable,
    source: &AngleSource,
    opts: &AnalysisOptions,
    time_base: Option<TimeBase>,
    channels: &[&[f64]],
    read: &ReadOptions,
    progress: &dyn Progress,
) -> Result<(Angle, SynchronousAverage), AnalysisError> {
    let cancel = || progress.cancelled();
    let angle = build_angle(table, source, opts, time_base, channels, read, &cancel)?;
    if progress.cancelled() {
        return Err(AnalysisError::Cancelled);
    }
    progress.report(0.6, "angular-synchronous averaging");
    let ratio = opts.ratio();
    let avg = synchronous_average(channels, &angle.track, ratio, opts.samples_per_rev, &cancel)
        .map_err(|e| match e {
            AsaError::Cancelled => AnalysisError::Cancelled,
            other => AnalysisError::data(&table.file, None, other.to_string()),
        })?;
    Ok((angle, avg))
}

/// A raw channel's amplitude spectrum (segments of `spectrum_segment` samples, at most the
/// record).
fn raw_amplitude_spectrum(
    raw: &[f64],
    fs: f64,
    opts: &AnalysisOptions,
) -> Result<Spectrum, SpectrumError> {
    let segment = opts
        .spectrum_segment
        .unwrap_or(DEFAULT_SPECTRUM_SEGMENT)
        .min(raw.len());
    amplitude_spectrum(raw, fs, segment)
}

/// The shaft angle of a record, by where it comes from: an encoder column of the record
/// ([`angle_from_column`]), a separate encoder file ([`angle_from_file`]), or a period
/// estimated from the signal around a nominal one ([`angle_from_period`]).
fn build_angle(
    table: &mut ColumnTable,
    source: &AngleSource,
    opts: &AnalysisOptions,
    time_base: Option<TimeBase>,
    channels: &[&[f64]],
    read: &ReadOptions,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Angle, AnalysisError> {
    let ppr = opts.ppr.unwrap_or(1);
    match source {
        AngleSource::Column { column, kind } => {
            angle_from_column(table, column, *kind, ppr, time_base)
        }
        AngleSource::File {
            path,
            column,
            time,
            kind,
        } => {
            let file = EncoderFile {
                path,
                column,
                time: time.as_deref(),
                kind: *kind,
            };
            angle_from_file(&file, table.rows, ppr, time_base, read, cancel)
        }
        AngleSource::Nominal {
            period_samples,
            shaft_hz,
        } => angle_from_period(
            table,
            *period_samples,
            *shaft_hz,
            opts,
            time_base,
            channels,
            cancel,
        ),
    }
}

/// The angle from an encoder column of the record itself: pulses, angle or speed samples.
fn angle_from_column(
    table: &ColumnTable,
    column: &str,
    kind: EncoderKind,
    ppr: u32,
    time_base: Option<TimeBase>,
) -> Result<Angle, AnalysisError> {
    let values = table
        .column(column)
        .map(|c| c.values.as_slice())
        .unwrap_or(&[]);
    let input = match kind {
        EncoderKind::Pulses => EncoderInput::PulseWaveform {
            samples: values,
            ppr,
        },
        EncoderKind::Angle => EncoderInput::AngleSamples(values),
        EncoderKind::Speed => EncoderInput::SpeedSamples {
            speed_hz: values,
            fs: time_base.map_or(0.0, |t| t.fs_hz()),
        },
        EncoderKind::PulseTimes => {
            return Err(AnalysisError::Options {
                field: "encoder_kind",
                message: "pulse-times needs an encoder_file".into(),
            })
        }
    };
    let track = angle_track(input, table.rows).map_err(|e| encoder_error(e, table, column))?;
    Ok(Angle::encoder(track, kind.name()))
}

/// A separate encoder file: its path, its value column, its optional time column.
struct EncoderFile<'a> {
    path: &'a str,
    column: &'a str,
    time: Option<&'a str>,
    kind: EncoderKind,
}

/// The angle from a separate encoder file, its times mapped onto the record's sample index
/// by the record's time base: pulse times, angle knots, speed knots (integrated by the
/// trapezoidal rule) or a pulse waveform (its rising edges interpolated in time).
fn angle_from_file(
    file: &EncoderFile,
    rows: usize,
    ppr: u32,
    time_base: Option<TimeBase>,
    read: &ReadOptions,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Angle, AnalysisError> {
    let EncoderFile {
        path,
        column,
        time,
        kind,
    } = *file;
    let tb = time_base.ok_or_else(|| AnalysisError::Options {
        field: "encoder_file",
        message: "needs the signal's time column or fs".into(),
    })?;
    let mut select = vec![column];
    if let Some(t) = time {
        select.push(t);
    }
    let enc =
        ingest::read_columns(Path::new(path), path, &select, read, cancel).map_err(map_ingest)?;
    let to_samples = |t: f64| (t - tb.t0_s) / tb.dt_s;
    let values = enc
        .column(column)
        .map(|c| c.values.as_slice())
        .unwrap_or(&[]);
    let times: Vec<f64> = match time {
        Some(t) => enc
            .column(t)
            .map(|c| c.values.iter().map(|&v| to_samples(v)).collect())
            .unwrap_or_default(),
        None => values.iter().map(|&v| to_samples(v)).collect(),
    };
    let time_column = time.unwrap_or(column);
    let track = match kind {
        EncoderKind::PulseTimes => {
            angle_track(EncoderInput::PulseTimes { times: &times, ppr }, rows)
                .map_err(|e| encoder_error(e, &enc, column))?
        }
        EncoderKind::Angle => angle_track(
            EncoderInput::AngleKnots {
                times: &times,
                angle: values,
            },
            rows,
        )
        .map_err(|e| encoder_error(e, &enc, time_column))?,
        EncoderKind::Speed => {
            let angle = integrated_speed(values, &times, tb.dt_s)
                .map_err(|e| encoder_error(e, &enc, column))?;
            angle_track(
                EncoderInput::AngleKnots {
                    times: &times,
                    angle: &angle,
                },
                rows,
            )
            .map_err(|e| encoder_error(e, &enc, time_column))?
        }
        EncoderKind::Pulses => pulse_waveform_track(values, &times, ppr, rows)
            .map_err(|e| encoder_error(e, &enc, column))?,
    };
    Ok(Angle::encoder(track, kind.name()))
}

/// The angle (rad) at each knot of a speed signal (Hz) given at `times` (in record samples
/// of `dt_s` seconds): 2π times the trapezoidal integral of the speed, 0 at the first knot.
/// A negative or NaN speed is an error at its index.
fn integrated_speed(values: &[f64], times: &[f64], dt_s: f64) -> Result<Vec<f64>, EncoderError> {
    let mut angle = Vec::with_capacity(values.len());
    let mut acc = 0.0;
    for i in 0..values.len() {
        if values[i].is_nan() || values[i] < 0.0 {
            return Err(EncoderError::NegativeSpeed {
                index: i,
                value: values[i],
            });
        }
        if i > 0 {
            acc += std::f64::consts::TAU
                * 0.5
                * (values[i - 1] + values[i])
                * (times[i] - times[i - 1])
                * dt_s;
        }
        angle.push(acc);
    }
    Ok(angle)
}

/// The angle track of a pulse waveform sampled at `times` (record samples): its rising edges,
/// each placed at the time interpolated between its two neighbouring samples.
fn pulse_waveform_track(
    values: &[f64],
    times: &[f64],
    ppr: u32,
    rows: usize,
) -> Result<AngleTrack, EncoderError> {
    let edges = detect_rising_edges(values)?;
    if times.len() < 2 {
        return Err(EncoderError::TooFewEdges {
            found: 0,
            needed: 4,
        });
    }
    let pulse_times: Vec<f64> = edges
        .iter()
        .map(|&e| {
            let i = (e.floor() as usize).min(times.len().saturating_sub(2));
            let f = e - i as f64;
            times[i] + f * (times[i + 1] - times[i])
        })
        .collect();
    let mut t = angle_track(
        EncoderInput::PulseTimes {
            times: &pulse_times,
            ppr,
        },
        rows,
    )?;
    t.pulses = edges.len();
    Ok(t)
}

/// What every channel of one record shares: its name, the synchronous average of all its
/// channels, the angle it was formed on, the options, the time base and the outputs asked for.
struct RecordContext<'a> {
    file: &'a str,
    avg: &'a SynchronousAverage,
    angle: &'a Angle,
    opts: &'a AnalysisOptions,
    fs: Option<f64>,
    time_base: Option<TimeBase>,
    rows: usize,
    outputs: Outputs,
}

/// One channel's report: the average split into regular, residual and difference signals,
/// the indicators (eq 13 and the others of `record_indicators`), warnings, labelled peaks of
/// the amplitude and order spectra, and the optional spectra and waveforms. The average is
/// also "resampled in time domain with the mean value of the motor speed" (the waveforms'
/// `time_s` axis, k/(N f_target)).
fn analyze_channel(
    c: &RecordContext,
    name: &str,
    raw: &[f64],
    k: usize,
    amplitude: Option<Result<Spectrum, SpectrumError>>,
) -> Result<ChannelResult, AnalysisError> {
    let (file, avg, opts) = (c.file, c.avg, c.opts);
    let average = &avg.averages[k];
    let mesh_order = opts.mesh_order_value();
    let (dec, lines) =
        regular_split(opts, average).map_err(|e| AnalysisError::data(file, Some(name), e))?;
    let (indicators, residual) = record_indicators(raw, average, &dec);
    let warnings = channel_warnings(c, &dec, &indicators, mesh_order, lines.as_ref());
    let ratio = opts.ratio();
    let target_hz = c.fs.map(|fs| fs / avg.mean_period_samples);
    let encoder_hz = target_hz.map(|f| f / ratio);
    let sun_hz = opts
        .stage()
        .and_then(|stage| encoder_hz.map(|f| stage.sun_hz_from(opts.encoder_shaft.shaft(), f)));

    // Spectra and peaks.
    let order_spec = order_spectrum(average)
        .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
    let (mut peaks, hz_spectra) = match (c.fs, amplitude) {
        (Some(fs), Some(amp)) => {
            let amp = amp.map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
            hz_peaks(c, name, raw, fs, amp, target_hz, sun_hz)?
        }
        _ => (Vec::new(), None),
    };
    peaks.extend(order_peaks(c, &order_spec, mesh_order, target_hz));
    let asa = asa_report(c, &dec, lines.as_ref(), target_hz, encoder_hz);
    let spectra = c
        .outputs
        .spectra
        .then(|| spectra_report(opts, hz_spectra.as_ref(), &order_spec));
    let n = avg.samples_per_rev;
    let waveforms = c.outputs.waveforms.then(|| Waveforms {
        angle_rad: (0..n)
            .map(|i| std::f64::consts::TAU * i as f64 / n as f64)
            .collect(),
        time_s: target_hz.map(|f| (0..n).map(|i| i as f64 / (n as f64 * f)).collect()),
        asa: average.clone(),
        difference: dec.difference.clone(),
        residual: dec.residual.clone(),
        regular: dec.regular.clone(),
        speed: speed_curve(c),
    });
    let report = RecordReport {
        file: file.to_string(),
        channel: name.to_string(),
        baseline: false,
        samples: c.rows,
        fs_hz: c.fs,
        duration_s: c.fs.map(|f| c.rows as f64 / f),
        asa,
        indicators: Indicators { ..indicators },
        iratio_percent: Keyed::default(),
        iratio_undefined: Keyed::default(),
        peaks,
        warnings,
        spectra,
        waveforms,
    };
    Ok(ChannelResult { report, residual })
}

/// A channel's warnings: the angle's, a mesh that is not synchronous with the target shaft,
/// the orders taken as an unknown gearbox's regular signal, and every indicator left
/// undefined.
fn channel_warnings(
    c: &RecordContext,
    dec: &Decomposition,
    indicators: &Indicators,
    mesh_order: Option<f64>,
    lines: Option<&RegularLines>,
) -> Vec<String> {
    let mut warnings = c.angle.track.warnings.clone();
    if let Some(mesh_order) = mesh_order.filter(|_| !dec.mesh_order_is_integer) {
        warnings.push(format!(
            "the mesh order {mesh_order:.4} is not an integer order of the {} shaft: the mesh is not synchronous with it and its leakage was removed from the neighbouring orders; average over the carrier or a planet for a synchronous mesh",
            c.opts.target_shaft()
        ));
    }
    warnings.extend(lines.map(unknown_gearbox_warning));
    for key in INDICATOR_KEYS.iter().filter(|k| **k != "na4") {
        if indicators.get(key).is_none() {
            warnings.push(format!("{key} is undefined for this record: its denominator is zero (no variance or no mesh content)"));
        }
    }
    warnings
}

/// A channel's amplitude spectrum and Welch PSD.
type HzSpectra = (Spectrum, Spectrum);

/// The peaks of the amplitude spectrum `amp` of a raw channel sampled at `fs`, labelled with
/// the stage's (eqs 8-9) and the motor's (eqs 10-12) characteristic frequencies when the
/// sun's speed is known, and the amplitude spectrum and Welch PSD when spectra are asked for.
fn hz_peaks(
    c: &RecordContext,
    name: &str,
    raw: &[f64],
    fs: f64,
    amp: Spectrum,
    target_hz: Option<f64>,
    sun_hz: Option<f64>,
) -> Result<(Vec<PeakReport>, Option<HzSpectra>), AnalysisError> {
    let (file, opts) = (c.file, c.opts);
    let n = raw.len();
    let mut found = find_peaks(
        &amp,
        PeakWindow::Hann,
        opts.peaks,
        3.0 * amp.bin_width,
        PEAK_PROMINENCE_DB,
    );
    if let (Some(sun), Some(stage)) = (sun_hz, opts.stage()) {
        let gear = gear_frequencies(&stage, sun);
        let motor = opts.supply_hz.and_then(|f1| {
            motor_frequencies(
                &MotorSpec {
                    supply_hz: f1,
                    poles: opts.poles,
                    rotor_bars: opts.rotor_bars,
                },
                sun,
            )
            .ok()
        });
        let candidates = label_candidates(&gear, motor.as_ref(), fs / 2.0);
        label_peaks(&mut found, &candidates, 1.5 * amp.bin_width);
    }
    let peaks = found
        .iter()
        .map(|p| {
            peak_report(
                "amplitude",
                p,
                Some(p.frequency),
                target_hz.map(|t| p.frequency / t),
            )
        })
        .collect();
    let mut hz_spectra = None;
    if c.outputs.spectra {
        let psd = welch_psd(
            raw,
            fs,
            opts.welch_segment.unwrap_or(DEFAULT_WELCH_SEGMENT).min(n),
        )
        .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
        hz_spectra = Some((amp, psd));
    }
    Ok((peaks, hz_spectra))
}

/// The order spectrum's peaks, labelled with the mesh harmonics, shaft orders and sidebands
/// of [`order_candidates`] up to the average's Nyquist order.
fn order_peaks(
    c: &RecordContext,
    order_spec: &Spectrum,
    mesh_order: Option<f64>,
    target_hz: Option<f64>,
) -> Vec<PeakReport> {
    let samples_per_rev = c.avg.samples_per_rev;
    let mut order_peaks = find_peaks(
        order_spec,
        PeakWindow::Rectangular,
        c.opts.peaks,
        0.5,
        PEAK_PROMINENCE_DB,
    );
    label_peaks(
        &mut order_peaks,
        &order_candidates(mesh_order, samples_per_rev / 2),
        0.5,
    );
    order_peaks
        .iter()
        .map(|p| {
            peak_report(
                "order",
                p,
                target_hz.map(|t| p.frequency * t),
                Some(p.frequency),
            )
        })
        .collect()
}

/// The spectra of a channel's report, cropped at `max_frequency_hz`: amplitude spectrum and
/// Welch PSD (with a sample rate) and the average's order spectrum.
fn spectra_report(
    opts: &AnalysisOptions,
    hz_spectra: Option<&(Spectrum, Spectrum)>,
    order_spec: &Spectrum,
) -> SpectraReport {
    let fmax = opts.max_frequency_hz.unwrap_or(f64::INFINITY);
    let crop = |s: &Spectrum| s.frequency.iter().take_while(|f| **f <= fmax).count();
    SpectraReport {
        amplitude: hz_spectra.map(|(a, _)| HzSpectrum {
            frequency_hz: a.frequency[..crop(a)].to_vec(),
            amplitude: a.value[..crop(a)].to_vec(),
            bin_width_hz: a.bin_width,
            segment_len: a.segment_len,
            segments: a.segments,
        }),
        psd: hz_spectra.map(|(_, p)| PsdSpectrum {
            frequency_hz: p.frequency[..crop(p)].to_vec(),
            psd_per_hz: p.value[..crop(p)].to_vec(),
            bin_width_hz: p.bin_width,
            segment_len: p.segment_len,
            segments: p.segments,
        }),
        order: OrderSpectrum {
            order: order_spec.frequency.clone(),
            amplitude: order_spec.value.clone(),
        },
    }
}

/// How the channel's synchronous average was formed: target and encoder shafts, the angle's
/// source and period, revolutions, speeds, the mesh order and the record span averaged.
fn asa_report(
    c: &RecordContext,
    dec: &Decomposition,
    lines: Option<&RegularLines>,
    target_hz: Option<f64>,
    encoder_hz: Option<f64>,
) -> AsaReport {
    let (avg, angle, opts, fs) = (c.avg, c.angle, c.opts, c.fs);
    let t_of = |s: f64| c.time_base.map(|t| t.t0_s + s * t.dt_s);
    AsaReport {
        target: opts.target_shaft().name().to_string(),
        encoder_shaft: opts.encoder_shaft.shaft().name().to_string(),
        source: angle.source.to_string(),
        ratio: opts.ratio(),
        revolutions: avg.revolutions,
        samples_per_rev: avg.samples_per_rev,
        mean_speed_hz: target_hz,
        min_speed_hz: fs.map(|f| f / avg.max_period_samples),
        max_speed_hz: fs.map(|f| f / avg.min_period_samples),
        encoder_mean_speed_hz: encoder_hz,
        mean_period_target_samples: avg.mean_period_samples,
        period_samples: angle.period.as_ref().map(|p| p.period_samples),
        period_nominal_samples: angle.period.as_ref().map(|p| p.nominal_samples),
        period_correlation: angle.period.as_ref().map(|p| p.correlation),
        period_method: match &angle.tracking {
            Some(_) => Some(PeriodMethod::Track.name().to_string()),
            None => angle
                .period
                .as_ref()
                .filter(|_| angle.source == "period-estimated")
                .map(|p| match p.mesh_period_samples {
                    Some(_) => PeriodMethod::Mesh.name().to_string(),
                    None => PeriodMethod::Autocorrelation.name().to_string(),
                }),
        },
        period_unrefined_samples: angle.refinement.map(|r| r.start_samples),
        period_refinement_gain_percent: angle.refinement.map(|r| r.gain_percent()),
        order_tracking: angle.tracking.as_ref().map(|t| tracking_report(t, fs)),
        period_mesh_samples: angle.period.as_ref().and_then(|p| p.mesh_period_samples),
        pulses: (angle.track.pulses > 0).then_some(angle.track.pulses),
        kinematics: opts.kinematics().name(),
        mesh_order: opts.mesh_order_value(),
        mesh_order_is_integer: dec.mesh_order_is_integer,
        regular_orders: dec.regular_orders.len(),
        dominant_orders: lines.map(dominant_orders_report),
        start_s: t_of(avg.start_sample),
        end_s: t_of(avg.end_sample),
    }
}

/// The order tracking's summary: its quality figures and the speed profile's range (Hz).
fn tracking_report(t: &Tracking, fs: Option<f64>) -> OrderTrackingReport {
    let speeds = || t.speed.iter().map(|(_, v)| *v);
    let hz = |v: f64| fs.map(|f| v * f);
    let count = t.speed.len().max(1) as f64;
    OrderTrackingReport {
        order: t.order,
        speed_range: t.speed_range,
        band_snr_db: t.band_snr_db,
        phase_jitter_rad: t.jitter_rad,
        iterations: t.iterations,
        min_speed_hz: hz(speeds().fold(f64::INFINITY, f64::min)),
        mean_speed_hz: hz(speeds().sum::<f64>() / count),
        max_speed_hz: hz(speeds().fold(0.0, f64::max)),
    }
}

/// The tracked speed against time, with a sample rate.
fn speed_curve(c: &RecordContext) -> Option<SpeedCurve> {
    let (t, tb) = (c.angle.tracking.as_ref()?, c.time_base?);
    Some(SpeedCurve {
        time_s: t.speed.iter().map(|(n, _)| tb.t0_s + n * tb.dt_s).collect(),
        speed_hz: t.speed.iter().map(|(_, v)| v / tb.dt_s).collect(),
    })
}

fn peak_report(
    spectrum: &'static str,
    p: &Peak,
    frequency_hz: Option<f64>,
    order: Option<f64>,
) -> PeakReport {
    PeakReport {
        spectrum,
        frequency_hz,
        order,
        amplitude: p.amplitude,
        label: p.label.as_ref().map(|l| l.name.clone()),
        label_offset: p.label.as_ref().map(|l| l.offset),
    }
}

/// Order labels for the ASA's order spectrum: mesh harmonics, shaft orders, then mesh ± shaft
/// sidebands; shaft orders only without a mesh order. Sidebands are only named when the mesh
/// order is an integer: a non-synchronous mesh has no sidebands on this shaft's order axis.
fn order_candidates(mesh_order: Option<f64>, max_order: usize) -> Vec<Candidate> {
    let max = max_order as f64;
    let mut out = Vec::new();
    let mut push = |name: String, o: f64| {
        if o > 0.0 && o <= max {
            out.push(Candidate { name, frequency: o });
        }
    };
    let m = mesh_order.unwrap_or(f64::INFINITY);
    let harmonics = (max / m).floor().min(200.0) as u32;
    for h in 1..=harmonics {
        push(format!("mesh_order×{h}"), m * f64::from(h));
    }
    for k in 1..=10u32 {
        push(format!("shaft_order×{k}"), f64::from(k));
    }
    let integer = (m - m.round()).abs() < 1e-6;
    for h in (1..=harmonics).filter(|_| integer) {
        for s in 1..=3u32 {
            let c = m * f64::from(h);
            push(format!("mesh_order×{h}-{s}"), c - f64::from(s));
            push(format!("mesh_order×{h}+{s}"), c + f64::from(s));
        }
    }
    out
}
