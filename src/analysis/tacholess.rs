//! The shaft angle of a record without an encoder: one constant period (estimated around
//! the nominal, then refined on the synchronous energy), or, when the speed varies, the angle
//! tracked from the vibration itself ([`crate::diagnostics::order_tracking`]).
//!
//! Without a mesh order (an unknown gearbox) the constant period comes from the
//! autocorrelation of whole revolutions (then the same refinement), and only a `track_order`
//! can be tracked.
//!
//! `period_method track` tracks; `auto` tracks when the mesh period differs between the
//! record's halves enough to smear a constant-period average (the drift check below), or when
//! no constant period can be estimated. A track that fails leaves the constant period, with a
//! warning that says why; it never gives an angle it could not check.

use crate::diagnostics::asa::AsaError;
use crate::diagnostics::encoder::{angle_track, EncoderInput};
use crate::diagnostics::kinematics::Shaft;
use crate::diagnostics::mesh_period::{
    estimate_period_from_mesh, mesh_period_drift, REFINE_HARMONICS,
};
use crate::diagnostics::order_tracking::{track_angle, TrackParams};
use crate::diagnostics::period::{estimate_period, PeriodError, PeriodEstimate};
use crate::diagnostics::residual::is_integer_order;
use crate::diagnostics::sync_energy::refine_period;
use crate::ingest::{ColumnTable, TimeBase};

use super::error::AnalysisError;
use super::options::{AnalysisOptions, PeriodMethod};
use super::shaft_angle::{Angle, Tracking};

/// The least synchronous RMS gain (percent) for the refined period to replace the estimate.
/// Below it the two periods are equivalent for the average, and the estimate, which on clean
/// mesh lines is precise to a millionth of the period, is kept. A period 0.005 samples from
/// the best on the real rig's healthy record already loses 0.25 %, 25 times more.
pub const MIN_REFINEMENT_GAIN_PERCENT: f64 = 0.01;

/// Phase jitter (rad RMS of the tracked order) above which the tracked angle is reported as
/// uncertain: a twelfth of the tracked order's period.
pub const MAX_JITTER_RAD: f64 = 0.5;

/// The angle of a record without an encoder: the nominal period (given in samples, or from
/// `shaft_hz` and the sample rate), then the tracked angle or the constant period of
/// [`nominal_period`] refined by [`refine_period`] (see the module's docs).
pub fn angle_from_period(
    table: &ColumnTable,
    period_samples: Option<f64>,
    shaft_hz: Option<f64>,
    opts: &AnalysisOptions,
    time_base: Option<TimeBase>,
    channels: &[&[f64]],
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Angle, AnalysisError> {
    let nominal = nominal_samples(period_samples, shaft_hz, time_base)?;
    let file = table.file.as_str();
    let constant = nominal_period(channels, nominal, opts, file);
    let wanted = match opts.period_method {
        PeriodMethod::Track => true,
        PeriodMethod::Auto => {
            opts.period_tolerance > 0.0 && constant.as_ref().map_or(true, |c| c.drift.is_some())
        }
        _ => false,
    };
    let mut failure = None;
    if wanted {
        match tracked_angle(channels, nominal, opts, table.rows) {
            Ok(mut angle) => {
                if let Some(d) = constant.as_ref().ok().and_then(|c| c.drift.as_ref()) {
                    angle.track.warnings.push(format!(
                        "{d}; the average follows the order-tracked angle instead"
                    ));
                }
                return Ok(angle);
            }
            Err(why) => failure = Some(why),
        }
    }
    let constant = constant.map_err(|e| match (&failure, e) {
        (
            Some(why),
            AnalysisError::Data {
                file,
                line,
                column,
                message,
            },
        ) => AnalysisError::Data {
            file,
            line,
            column,
            message: format!("{message}; order tracking failed too: {why}"),
        },
        (_, e) => e,
    })?;
    constant_angle(constant, failure, channels, opts, table, cancel)
}

/// The nominal period (samples per encoder-shaft revolution), checked.
fn nominal_samples(
    period_samples: Option<f64>,
    shaft_hz: Option<f64>,
    time_base: Option<TimeBase>,
) -> Result<f64, AnalysisError> {
    let fs = time_base.map(|t| t.fs_hz());
    let nominal = match (period_samples, shaft_hz, fs) {
        (Some(p), _, _) => p,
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
            field: if shaft_hz.is_some() {
                "shaft_hz"
            } else {
                "period_samples"
            },
            message: format!(
                "one revolution would last {nominal:.2} samples, too few for an average{hint}"
            ),
        });
    }
    Ok(nominal)
}

/// The angle over one constant period: the estimate, refined on the synchronous energy when
/// that gains at least [`MIN_REFINEMENT_GAIN_PERCENT`], with the warnings of the estimate, of
/// a drifting speed and of a failed track.
fn constant_angle(
    c: ConstantPeriod,
    failure: Option<String>,
    channels: &[&[f64]],
    opts: &AnalysisOptions,
    table: &ColumnTable,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Angle, AnalysisError> {
    let ConstantPeriod {
        mut est,
        warning,
        drift,
    } = c;
    let mut warnings: Vec<String> = warning.into_iter().collect();
    match (drift, failure) {
        (Some(d), Some(why)) => warnings.push(format!(
            "{d}; order tracking failed ({why}), so the average uses one constant period; give an encoder, or analyse shorter records"
        )),
        (Some(d), None) => warnings.push(format!(
            "{d}; give an encoder, use period_method track, or analyse shorter records"
        )),
        (None, Some(why)) => warnings.push(format!(
            "order tracking failed ({why}); the average uses one constant period"
        )),
        (None, None) => {}
    }
    let mut refinement = None;
    if opts.period_tolerance > 0.0 {
        match refine_period(
            channels,
            est.period_samples,
            opts.ratio(),
            opts.samples_per_rev,
            cancel,
        ) {
            Ok(r) => {
                if r.gain_percent() >= MIN_REFINEMENT_GAIN_PERCENT {
                    est.period_samples = r.period_samples;
                }
                refinement = Some(r);
            }
            Err(AsaError::Cancelled) => return Err(AnalysisError::Cancelled),
            // The average itself will say what is wrong.
            Err(_) => {}
        }
    }
    let mut track = angle_track(EncoderInput::Period(est.period_samples), table.rows)
        .map_err(|e| AnalysisError::data(&table.file, None, e.to_string()))?;
    track.warnings.extend(warnings);
    Ok(Angle {
        track,
        source: if opts.period_tolerance > 0.0 {
            "period-estimated"
        } else {
            "period-nominal"
        },
        period: Some(est),
        refinement,
        tracking: None,
    })
}

/// The tracker's parameters from the options: the tracked order (default the mesh order per
/// encoder-shaft revolution) and the sidebands around it, the carrier's order and the planets'
/// passing on the stage when the mesh order comes from the kinematics, the encoder shaft's
/// orders when it is given by hand or the gearbox is unknown; None without a tracked order
/// (an unknown gearbox and no `track_order`).
pub fn track_params(opts: &AnalysisOptions, nominal: f64) -> Option<TrackParams> {
    let (sideband_spacing, pass_spacing) = match (opts.mesh_order, opts.stage()) {
        (None, Some(stage)) => {
            let carrier = stage.ratio(opts.encoder_shaft.shaft(), Shaft::Carrier);
            (carrier, carrier * f64::from(stage.planets))
        }
        _ => (1.0, 1.0),
    };
    let order = opts
        .track_order
        .or_else(|| opts.mesh_order_value().map(|m| m * opts.ratio()))?;
    Some(TrackParams {
        nominal_period: nominal,
        order,
        speed_range: opts.speed_range,
        sideband_spacing,
        pass_spacing,
    })
}

/// The order-tracked angle, or why there is none.
fn tracked_angle(
    channels: &[&[f64]],
    nominal: f64,
    opts: &AnalysisOptions,
    rows: usize,
) -> Result<Angle, String> {
    let params = track_params(opts, nominal).ok_or_else(|| {
        String::from(
            "the gearbox is unknown and no track_order was given, so there is no order to track",
        )
    })?;
    let t = track_angle(channels, &params).map_err(|e| e.to_string())?;
    // Only where the final band-pass has settled (the ends' phase is pulled by the missing
    // data; see `order_tracking::tracker`).
    let mut track = angle_track(
        EncoderInput::AngleSamples(&t.angle[t.reliable.clone()]),
        rows,
    )
    .map_err(|e| e.to_string())?;
    track.first = t.reliable.start;
    if t.jitter_rad > MAX_JITTER_RAD {
        track.warnings.push(format!(
            "the tracked order's phase jitters by {:.2} rad RMS (more than {MAX_JITTER_RAD}): the tracked angle is uncertain by about {:.0} % of the tracked order's period",
            t.jitter_rad,
            100.0 * t.jitter_rad / std::f64::consts::TAU
        ));
    }
    Ok(Angle {
        track,
        source: "order-tracked",
        period: None,
        refinement: None,
        tracking: Some(Tracking {
            order: params.order,
            speed_range: params.speed_range,
            band_snr_db: t.band_snr_db,
            jitter_rad: t.jitter_rad,
            iterations: t.iterations,
            speed: t.speed,
        }),
    })
}

/// A constant period, the warning of how it was found, and the description of a drifting
/// speed (without advice: what to do depends on whether the record gets tracked).
struct ConstantPeriod {
    est: PeriodEstimate,
    warning: Option<String>,
    drift: Option<String>,
}

/// The encoder-shaft period of a record without an encoder, by `opts.period_method` (`auto`
/// and `track` alike), a warning when `auto` had to fall back from the mesh to whole
/// revolutions, and the description of a drift when the mesh period shows the speed drifting
/// along the record.
fn nominal_period(
    channels: &[&[f64]],
    nominal: f64,
    opts: &AnalysisOptions,
    file: &str,
) -> Result<ConstantPeriod, AnalysisError> {
    let constant = |(est, warning, drift)| ConstantPeriod {
        est,
        warning,
        drift,
    };
    let data_error = |e: PeriodError| AnalysisError::data(file, None, e.to_string());
    let by_revolution = || estimate_period(channels, nominal, opts.period_tolerance);
    // Mesh events per revolution of the encoder shaft, which the nominal refers to; without
    // one (an unknown gearbox) only whole revolutions can be compared.
    let Some(mesh_order) = opts.mesh_order_value().map(|m| m * opts.ratio()) else {
        return match opts.period_method {
            PeriodMethod::Mesh => Err(AnalysisError::Options {
                field: "period_method",
                message: "period_method mesh needs the mesh order of a known gearbox".into(),
            }),
            _ => by_revolution()
                .map(|e| constant((e, None, None)))
                .map_err(data_error),
        };
    };
    // The mesh's sidebands: carrier orders on the (ring-fixed) planetary stage, whose forces a
    // housing sensor sees turn with the carrier; encoder-shaft orders for a mesh order given
    // by hand.
    let sideband_spacing = match (opts.mesh_order, opts.stage()) {
        (None, Some(stage)) => 1.0 / f64::from(stage.ring_teeth),
        _ if mesh_order > 2.0 => 1.0 / mesh_order,
        _ => 0.0,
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
        return by_revolution()
            .map(|e| constant((e, None, None)))
            .map_err(data_error);
    }
    let with_drift = |e: PeriodEstimate| {
        let drift = e
            .mesh_period_samples
            .and_then(|mesh| speed_drift(channels, mesh, sideband_spacing));
        constant((e, None, drift))
    };
    match opts.period_method {
        PeriodMethod::Autocorrelation => by_revolution()
            .map(|e| constant((e, None, None)))
            .map_err(data_error),
        PeriodMethod::Mesh => by_mesh().map(with_drift).map_err(|e| {
            AnalysisError::data(
                file,
                None,
                format!("{e}; check the kinematics (zs, zp, zr, encoder_shaft, mesh_order), or use period_method autocorrelation"),
            )
        }),
        PeriodMethod::Auto | PeriodMethod::Track => match by_mesh() {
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
                Ok(constant((e, Some(warning), None)))
            }
        },
    }
}

/// The least share of its amplitude that the highest mesh harmonic the period refinement
/// uses (the 8th) may keep in an average over one constant period before the speed's drift
/// along the record is reported.
const MIN_COHERENT_GAIN: f64 = 0.8;

/// What the mesh period's drift does to an average over one constant period, when it differs
/// between the record's halves by enough to smear the average.
fn speed_drift(channels: &[&[f64]], mesh: f64, sideband_spacing: f64) -> Option<String> {
    let drift = mesh_period_drift(channels, mesh, sideband_spacing);
    let top = REFINE_HARMONICS;
    match (drift.halves, drift.slip_cycles(), drift.coherent_gain(top as f64)) {
        (_, _, Some(gain)) if gain >= MIN_COHERENT_GAIN => None,
        ([Some(first), Some(second)], Some(slip), Some(gain)) => Some(format!(
            "the speed varies along the record: the mesh period is {first:.4} samples in its first half and {second:.4} in its second, so an average over one constant period slips by {slip:.3} mesh cycles at the ends and the {top}th mesh harmonic keeps {:.0} % of its amplitude (less above it)",
            100.0 * gain
        )),
        _ => Some(format!(
            "the speed varies along the record: the mesh period of its halves differs from the whole record's ({:.4} samples) by more than the estimate can follow, so in an average over one constant period the {top}th mesh harmonic and everything above it average away",
            drift.whole
        )),
    }
}
