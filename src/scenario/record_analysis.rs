//! The diagnostics pipeline on a simulated record, unchanged: the record is the same CSV a
//! user would upload, read with the scenario's tooth counts and the sun angle as encoder.

use std::path::Path;

use super::document::Scenario;
use crate::analysis::options::{EncoderKind, Target};
use crate::analysis::record::{analyze_file, Outputs};
use crate::analysis::report::RecordReport;
use crate::analysis::{AnalysisError, AnalysisOptions};
use crate::progress::Progress;

/// The analysis options that read a simulated record: the given signal columns, the `time`
/// column, the sun angle as the encoder, averaged over planet revolutions (the paper's
/// processing of the faulty planet's mesh force), with the scenario's tooth counts.
pub fn analysis_options(scenario: &Scenario, signals: Vec<String>) -> AnalysisOptions {
    AnalysisOptions {
        signal: signals,
        time: Some("time".into()),
        encoder: Some("sun_angle".into()),
        encoder_kind: Some(EncoderKind::Angle),
        target: Target::Planet,
        zs: Some(scenario.gear.sun_teeth as u32),
        zp: Some(scenario.gear.planet_teeth as u32),
        zr: Some(scenario.gear.ring_teeth as u32),
        planets: Some(scenario.gear.n_planets as u32),
        // Spectra up to 2.5 kHz: the first 15 mesh harmonics and their sidebands, and a
        // result document of bounded size (the series itself is downloadable).
        max_frequency_hz: Some(2500.0),
        ..AnalysisOptions::default()
    }
}

/// The signal columns the simulation report analyses: every mesh force and the housing
/// acceleration.
pub fn report_signals(planets: usize) -> Vec<String> {
    let mut s: Vec<String> = (1..=planets).map(|n| format!("f_sp{n}")).collect();
    s.extend((1..=planets).map(|n| format!("f_rp{n}")));
    s.push("ring_ax".into());
    s.push("ring_ay".into());
    s
}

/// Runs the diagnostics pipeline on a simulated record written to `csv`: ASA over planet
/// revolutions, indicators, spectra and peaks of every mesh force and of the housing
/// acceleration.
pub fn analyze_record(
    csv: &Path,
    scenario: &Scenario,
    progress: &dyn Progress,
) -> Result<Vec<RecordReport>, AnalysisError> {
    let opts = analysis_options(scenario, report_signals(scenario.gear.n_planets));
    let source = opts.validate()?;
    let results = analyze_file(
        csv,
        &csv.display().to_string(),
        &opts,
        &source,
        Outputs {
            spectra: true,
            waveforms: false,
        },
        progress,
    )?;
    Ok(results.into_iter().map(|r| r.report).collect())
}
