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
use crate::diagnostics::mesh_period::{
    estimate_period_from_mesh, mesh_period_drift, REFINE_HARMONICS,
};
use crate::diagnostics::peaks::{find_peaks, label_peaks, Candidate, Peak, PeakWindow};
use crate::diagnostics::period::{estimate_period, PeriodError, PeriodEstimate};
use crate::diagnostics::residual::{decompose, is_integer_order, OrderFilter};
use crate::diagnostics::spectrum::{amplitude_spectrum, order_spectrum, welch_psd, Spectrum};
use crate::ingest::{self, ColumnTable, IngestErrorKind, ReadOptions, TimeBase};
use crate::progress::Progress;

use super::error::AnalysisError;
use super::options::{AnalysisOptions, AngleSource, EncoderKind, PeriodMethod};
use super::report::{
    AsaReport, HzSpectrum, Keyed, OrderSpectrum, PeakReport, PsdSpectrum, RecordReport,
    SpectraReport, Waveforms,
};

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

struct Angle {
    track: AngleTrack,
    source: &'static str,
    period: Option<PeriodEstimate>,
}

/// Analyses every signal channel of one file.
pub fn analyze_file(
    path: &Path,
    label: &str,
    opts: &AnalysisOptions,
    source: &AngleSource,
    outputs: Outputs,
    progress: &dyn Progress,
) -> Result<Vec<ChannelResult>, AnalysisError> {
    let read = ReadOptions {
        delimiter: opts.delimiter as u8,
        ..ReadOptions::default()
    };
    let mut select: Vec<&str> = opts.signal.iter().map(String::as_str).collect();
    if let Some(t) = &opts.time {
        select.push(t);
    }
    if let AngleSource::Column { column, .. } = source {
        select.push(column);
    }
    progress.report(0.0, "reading CSV");
    let cancel = || progress.cancelled();
    let mut table =
        ingest::read_columns(path, label, &select, &read, &cancel).map_err(map_ingest)?;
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
    let slices: Vec<&[f64]> = channels.iter().map(|(_, v)| v.as_slice()).collect();
    let angle = build_angle(&mut table, source, opts, time_base, &slices, &read, &cancel)?;
    if progress.cancelled() {
        return Err(AnalysisError::Cancelled);
    }
    progress.report(0.6, "angular-synchronous averaging");
    let ratio = opts.ratio();
    let avg = synchronous_average(&slices, &angle.track, ratio, opts.samples_per_rev, &cancel)
        .map_err(|e| match e {
            AsaError::Cancelled => AnalysisError::Cancelled,
            other => AnalysisError::data(label, None, other.to_string()),
        })?;
    progress.report(0.8, "indicators and spectra");
    let mut results = Vec::with_capacity(channels.len());
    for (k, (name, raw)) in channels.iter().enumerate() {
        if progress.cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        results.push(analyze_channel(
            label, name, raw, &avg, k, &angle, opts, fs, time_base, rows, outputs,
        )?);
    }
    progress.report(1.0, "done");
    Ok(results)
}

fn build_angle(
    table: &mut ColumnTable,
    source: &AngleSource,
    opts: &AnalysisOptions,
    time_base: Option<TimeBase>,
    channels: &[&[f64]],
    read: &ReadOptions,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Angle, AnalysisError> {
    let rows = table.rows;
    let ppr = opts.ppr.unwrap_or(1);
    match source {
        AngleSource::Column { column, kind } => {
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
            let track = angle_track(input, rows).map_err(|e| encoder_error(e, table, column))?;
            Ok(Angle {
                track,
                source: kind.name(),
                period: None,
            })
        }
        AngleSource::File {
            path,
            column,
            time,
            kind,
        } => {
            let tb = time_base.ok_or_else(|| AnalysisError::Options {
                field: "encoder_file",
                message: "needs the signal's time column or fs".into(),
            })?;
            let mut select = vec![column.as_str()];
            if let Some(t) = time {
                select.push(t);
            }
            let enc = ingest::read_columns(Path::new(path), path, &select, read, cancel)
                .map_err(map_ingest)?;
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
            let time_column = time.as_deref().unwrap_or(column);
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
                    let mut angle = Vec::with_capacity(values.len());
                    let mut acc = 0.0;
                    for i in 0..values.len() {
                        if values[i].is_nan() || values[i] < 0.0 {
                            return Err(encoder_error(
                                EncoderError::NegativeSpeed {
                                    index: i,
                                    value: values[i],
                                },
                                &enc,
                                column,
                            ));
                        }
                        if i > 0 {
                            acc += std::f64::consts::TAU
                                * 0.5
                                * (values[i - 1] + values[i])
                                * (times[i] - times[i - 1])
                                * tb.dt_s;
                        }
                        angle.push(acc);
                    }
                    angle_track(
                        EncoderInput::AngleKnots {
                            times: &times,
                            angle: &angle,
                        },
                        rows,
                    )
                    .map_err(|e| encoder_error(e, &enc, time_column))?
                }
                EncoderKind::Pulses => {
                    let edges =
                        detect_rising_edges(values).map_err(|e| encoder_error(e, &enc, column))?;
                    if times.len() < 2 {
                        let e = EncoderError::TooFewEdges {
                            found: 0,
                            needed: 4,
                        };
                        return Err(encoder_error(e, &enc, column));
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
                    )
                    .map_err(|e| encoder_error(e, &enc, column))?;
                    t.pulses = edges.len();
                    t
                }
            };
            Ok(Angle {
                track,
                source: kind.name(),
                period: None,
            })
        }
        AngleSource::Nominal {
            period_samples,
            shaft_hz,
        } => {
            let fs = time_base.map(|t| t.fs_hz());
            let nominal = match (period_samples, shaft_hz, fs) {
                (Some(p), _, _) => *p,
                (None, Some(f), Some(fs)) => fs / f,
                _ => {
                    return Err(AnalysisError::Options {
                        field: "shaft_hz",
                        message: "needs a time column or fs".into(),
                    })
                }
            };
            if nominal < 8.0 {
                let hint = match (shaft_hz, fs) {
                    (Some(f), Some(fs)) => format!(
                        " (shaft_hz {f} Hz at a sample rate of {fs} Hz; is the time column in seconds?)"
                    ),
                    _ => String::new(),
                };
                return Err(AnalysisError::Options {
                    field: if shaft_hz.is_some() { "shaft_hz" } else { "period_samples" },
                    message: format!(
                        "one revolution would last {nominal:.2} samples, too few for an average{hint}"
                    ),
                });
            }
            let (est, warning) = nominal_period(channels, nominal, opts, &table.file)?;
            let mut track = angle_track(EncoderInput::Period(est.period_samples), rows)
                .map_err(|e| AnalysisError::data(&table.file, None, e.to_string()))?;
            track.warnings.extend(warning);
            Ok(Angle {
                track,
                source: if opts.period_tolerance > 0.0 {
                    "period-estimated"
                } else {
                    "period-nominal"
                },
                period: Some(est),
            })
        }
    }
}

/// The encoder-shaft period of a record without an encoder, by `opts.period_method`, and a
/// warning when `auto` had to fall back from the mesh to whole revolutions, or when the mesh
/// period shows the speed drifting along the record.
fn nominal_period(
    channels: &[&[f64]],
    nominal: f64,
    opts: &AnalysisOptions,
    file: &str,
) -> Result<(PeriodEstimate, Option<String>), AnalysisError> {
    let data_error = |e: PeriodError| AnalysisError::data(file, None, e.to_string());
    let by_revolution = || estimate_period(channels, nominal, opts.period_tolerance);
    // Mesh events per revolution of the encoder shaft, which the nominal refers to.
    let mesh_order = opts.mesh_order_value() * opts.ratio();
    // The mesh's sidebands: carrier orders on the (ring-fixed) planetary stage, whose forces a
    // housing sensor sees turn with the carrier; encoder-shaft orders for a mesh order given
    // by hand.
    let sideband_spacing = match opts.mesh_order {
        None => 1.0 / f64::from(opts.stage().ring_teeth),
        Some(_) if mesh_order > 2.0 => 1.0 / mesh_order,
        Some(_) => 0.0,
    };
    let by_mesh = || {
        estimate_period_from_mesh(
            channels,
            nominal,
            opts.period_tolerance,
            mesh_order,
            sideband_spacing,
        )
    };
    if opts.period_tolerance == 0.0 {
        return by_revolution().map(|e| (e, None)).map_err(data_error);
    }
    let with_drift = |e: PeriodEstimate| {
        let warning = e
            .mesh_period_samples
            .and_then(|mesh| speed_drift_warning(channels, mesh, sideband_spacing));
        (e, warning)
    };
    match opts.period_method {
        PeriodMethod::Autocorrelation => by_revolution().map(|e| (e, None)).map_err(data_error),
        PeriodMethod::Mesh => by_mesh().map(with_drift).map_err(|e| {
            AnalysisError::data(
                file,
                None,
                format!("{e}; check the kinematics (zs, zp, zr, encoder_shaft, mesh_order), or use period_method autocorrelation"),
            )
        }),
        PeriodMethod::Auto => match by_mesh() {
            Ok(e) => Ok(with_drift(e)),
            Err(why) => {
                let e = by_revolution().map_err(data_error)?;
                let mut warning = format!(
                    "the period comes from the autocorrelation of whole revolutions, not from the mesh ({why})"
                );
                if !is_integer_order(mesh_order) {
                    warning.push_str(&format!(
                        "; the mesh order per revolution, {mesh_order:.4}, is not an integer: if the mesh dominates this record, the period found may be a whole number of mesh periods instead; check the kinematics or give an encoder"
                    ));
                }
                Ok((e, Some(warning)))
            }
        },
    }
}

/// The least share of its amplitude that the highest mesh harmonic the period refinement
/// uses (the 8th) may keep in an average over one constant period before the speed's drift
/// along the record is reported.
const MIN_COHERENT_GAIN: f64 = 0.8;

/// A warning when the mesh period differs between the record's halves by enough to smear an
/// average over one constant period.
fn speed_drift_warning(channels: &[&[f64]], mesh: f64, sideband_spacing: f64) -> Option<String> {
    let drift = mesh_period_drift(channels, mesh, sideband_spacing);
    let top = REFINE_HARMONICS;
    match (drift.halves, drift.slip_cycles(), drift.coherent_gain(top as f64)) {
        (_, _, Some(gain)) if gain >= MIN_COHERENT_GAIN => None,
        ([Some(first), Some(second)], Some(slip), Some(gain)) => Some(format!(
            "the speed varies along the record: the mesh period is {first:.4} samples in its first half and {second:.4} in its second, so an average over one constant period slips by {slip:.3} mesh cycles at the ends and the {top}th mesh harmonic keeps {:.0} % of its amplitude (less above it); give an encoder, or analyse shorter records",
            100.0 * gain
        )),
        _ => Some(format!(
            "the speed varies along the record: the mesh period of its halves differs from the whole record's ({:.4} samples) by more than the estimate can follow, so in an average over one constant period the {top}th mesh harmonic and everything above it average away; give an encoder, or analyse shorter records",
            drift.whole
        )),
    }
}

#[allow(clippy::too_many_arguments)]
fn analyze_channel(
    file: &str,
    name: &str,
    raw: &[f64],
    avg: &SynchronousAverage,
    k: usize,
    angle: &Angle,
    opts: &AnalysisOptions,
    fs: Option<f64>,
    time_base: Option<TimeBase>,
    rows: usize,
    outputs: Outputs,
) -> Result<ChannelResult, AnalysisError> {
    let average = &avg.averages[k];
    let mesh_order = opts.mesh_order_value();
    let filter = OrderFilter {
        mesh_order,
        harmonics: opts.harmonics,
        sidebands: opts.sidebands,
        shaft_orders: opts.remove_shaft_orders,
    };
    let dec = decompose(average, &filter)
        .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
    let (indicators, residual) = record_indicators(raw, average, &dec);
    let mut warnings = angle.track.warnings.clone();
    if !dec.mesh_order_is_integer {
        warnings.push(format!(
            "the mesh order {mesh_order:.4} is not an integer order of the {} shaft: the mesh is not synchronous with it and its leakage was removed from the neighbouring orders; average over the carrier or a planet for a synchronous mesh",
            opts.target_shaft()
        ));
    }
    warnings.extend(opts.machine_warning());
    for key in INDICATOR_KEYS.iter().filter(|k| **k != "na4") {
        if indicators.get(key).is_none() {
            warnings.push(format!("{key} is undefined for this record: its denominator is zero (no variance or no mesh content)"));
        }
    }
    let ratio = opts.ratio();
    let target_hz = fs.map(|fs| fs / avg.mean_period_samples);
    let encoder_hz = target_hz.map(|f| f / ratio);
    let stage = opts.stage();
    let sun_hz = encoder_hz.map(|f| stage.sun_hz_from(opts.encoder_shaft.shaft(), f));

    // Spectra and peaks.
    let order_spec = order_spectrum(average)
        .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
    let mut peaks = Vec::new();
    let mut hz_spectra = None;
    if let Some(fs) = fs {
        let n = raw.len();
        let amp = amplitude_spectrum(
            raw,
            fs,
            opts.spectrum_segment
                .unwrap_or(DEFAULT_SPECTRUM_SEGMENT)
                .min(n),
        )
        .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
        let mut found = find_peaks(
            &amp,
            PeakWindow::Hann,
            opts.peaks,
            3.0 * amp.bin_width,
            PEAK_PROMINENCE_DB,
        );
        if let Some(sun) = sun_hz {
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
        peaks.extend(found.iter().map(|p| {
            peak_report(
                "amplitude",
                p,
                Some(p.frequency),
                target_hz.map(|t| p.frequency / t),
            )
        }));
        if outputs.spectra {
            let psd = welch_psd(
                raw,
                fs,
                opts.welch_segment.unwrap_or(DEFAULT_WELCH_SEGMENT).min(n),
            )
            .map_err(|e| AnalysisError::data(file, Some(name), e.to_string()))?;
            hz_spectra = Some((amp, psd));
        }
    }
    let mut order_peaks = find_peaks(
        &order_spec,
        PeakWindow::Rectangular,
        opts.peaks,
        0.5,
        PEAK_PROMINENCE_DB,
    );
    label_peaks(
        &mut order_peaks,
        &order_candidates(mesh_order, avg.samples_per_rev / 2),
        0.5,
    );
    peaks.extend(order_peaks.iter().map(|p| {
        peak_report(
            "order",
            p,
            target_hz.map(|t| p.frequency * t),
            Some(p.frequency),
        )
    }));

    let spectra = outputs.spectra.then(|| {
        let fmax = opts.max_frequency_hz.unwrap_or(f64::INFINITY);
        let crop = |s: &Spectrum| s.frequency.iter().take_while(|f| **f <= fmax).count();
        SpectraReport {
            amplitude: hz_spectra.as_ref().map(|(a, _)| HzSpectrum {
                frequency_hz: a.frequency[..crop(a)].to_vec(),
                amplitude: a.value[..crop(a)].to_vec(),
                bin_width_hz: a.bin_width,
                segment_len: a.segment_len,
                segments: a.segments,
            }),
            psd: hz_spectra.as_ref().map(|(_, p)| PsdSpectrum {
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
    });
    let n = avg.samples_per_rev;
    let waveforms = outputs.waveforms.then(|| Waveforms {
        angle_rad: (0..n)
            .map(|i| std::f64::consts::TAU * i as f64 / n as f64)
            .collect(),
        time_s: target_hz.map(|f| (0..n).map(|i| i as f64 / (n as f64 * f)).collect()),
        asa: average.clone(),
        difference: dec.difference.clone(),
        residual: dec.residual.clone(),
        regular: dec.regular.clone(),
    });
    let t_of = |s: f64| time_base.map(|t| t.t0_s + s * t.dt_s);
    let report = RecordReport {
        file: file.to_string(),
        channel: name.to_string(),
        baseline: false,
        samples: rows,
        fs_hz: fs,
        duration_s: fs.map(|f| rows as f64 / f),
        asa: AsaReport {
            target: opts.target_shaft().name().to_string(),
            encoder_shaft: opts.encoder_shaft.shaft().name().to_string(),
            source: angle.source.to_string(),
            ratio,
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
            period_method: angle
                .period
                .as_ref()
                .filter(|_| angle.source == "period-estimated")
                .map(|p| match p.mesh_period_samples {
                    Some(_) => PeriodMethod::Mesh.name().to_string(),
                    None => PeriodMethod::Autocorrelation.name().to_string(),
                }),
            period_mesh_samples: angle.period.as_ref().and_then(|p| p.mesh_period_samples),
            pulses: (angle.track.pulses > 0).then_some(angle.track.pulses),
            mesh_order,
            mesh_order_is_integer: dec.mesh_order_is_integer,
            regular_orders: dec.regular_orders.len(),
            start_s: t_of(avg.start_sample),
            end_s: t_of(avg.end_sample),
        },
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
/// sidebands. Sidebands are only named when the mesh order is an integer: a non-synchronous
/// mesh has no sidebands on this shaft's order axis.
fn order_candidates(mesh_order: f64, max_order: usize) -> Vec<Candidate> {
    let max = max_order as f64;
    let mut out = Vec::new();
    let mut push = |name: String, o: f64| {
        if o > 0.0 && o <= max {
            out.push(Candidate { name, frequency: o });
        }
    };
    let harmonics = (max / mesh_order).floor().min(200.0) as u32;
    for h in 1..=harmonics {
        push(format!("mesh_order×{h}"), mesh_order * f64::from(h));
    }
    for k in 1..=10u32 {
        push(format!("shaft_order×{k}"), f64::from(k));
    }
    let integer = (mesh_order - mesh_order.round()).abs() < 1e-6;
    for h in (1..=harmonics).filter(|_| integer) {
        for s in 1..=3u32 {
            let c = mesh_order * f64::from(h);
            push(format!("mesh_order×{h}-{s}"), c - f64::from(s));
            push(format!("mesh_order×{h}+{s}"), c + f64::from(s));
        }
    }
    out
}
