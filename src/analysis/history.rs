//! A chronological series of records of one asset: per-record analysis, then NA4 over the
//! history so far and IRatio (eq 14) against the mean of the leading baseline records.

use std::path::Path;

use crate::progress::{Progress, Scaled};

use super::error::AnalysisError;
use super::options::AnalysisOptions;
use super::record::{analyze_file, ChannelResult, Outputs};
use super::report::{AnalysisReport, BaselineReport, ChannelBaseline, RecordReport};
use super::trend::{evaluate, HistoryEntry};

/// Analyses `files` (path, label) in the order given, the first `baseline` of them healthy.
pub fn analyze_records(
    files: &[(&Path, &str)],
    opts: &AnalysisOptions,
    baseline: usize,
    outputs: Outputs,
    progress: &dyn Progress,
) -> Result<AnalysisReport, AnalysisError> {
    let source = opts.validate()?;
    if files.is_empty() {
        return Err(AnalysisError::Options {
            field: "files",
            message: "give at least one CSV file".into(),
        });
    }
    if baseline > files.len() {
        return Err(AnalysisError::Options {
            field: "baseline",
            message: format!(
                "{baseline} baseline records requested but only {} files given",
                files.len()
            ),
        });
    }
    let mut per_file = Vec::with_capacity(files.len());
    for (i, (path, label)) in files.iter().enumerate() {
        let scaled = Scaled::new(
            progress,
            i as f64 / files.len() as f64,
            (i + 1) as f64 / files.len() as f64,
        );
        per_file.push(analyze_file(path, label, opts, &source, outputs, &scaled)?);
    }
    Ok(combine(per_file, baseline, files))
}

fn combine(
    per_file: Vec<Vec<ChannelResult>>,
    baseline: usize,
    files: &[(&Path, &str)],
) -> AnalysisReport {
    let channels = per_file.first().map_or(0, Vec::len);
    let mut reports: Vec<Vec<RecordReport>> = vec![Vec::new(); per_file.len()];
    let mut channel_baselines = Vec::with_capacity(channels);
    for c in 0..channels {
        let history: Vec<HistoryEntry> = per_file
            .iter()
            .enumerate()
            .map(|(i, f)| HistoryEntry {
                indicators: f[c].report.indicators,
                residual: f[c].residual,
                baseline: i < baseline,
            })
            .collect();
        let evaluated = evaluate(&history);
        for (i, file) in per_file.iter().enumerate() {
            let mut r = file[c].report.clone();
            r.baseline = i < baseline;
            r.indicators = evaluated.indicators[i];
            let (values, undefined) = evaluated.iratios(&r.indicators);
            r.iratio_percent = values;
            r.iratio_undefined = undefined;
            reports[i].push(r);
        }
        channel_baselines.push(ChannelBaseline {
            channel: per_file[0][c].report.channel.clone(),
            indicators: evaluated.baseline,
        });
    }
    AnalysisReport {
        records: reports.into_iter().flatten().collect(),
        baseline: BaselineReport {
            records: baseline,
            files: files[..baseline]
                .iter()
                .map(|(_, l)| l.to_string())
                .collect(),
            channels: channel_baselines,
        },
    }
}
