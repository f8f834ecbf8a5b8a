//! A chronological series of records of one asset: per-record analysis, then NA4 over the
//! history so far and IRatio (eq 14) against the mean of the leading baseline records.

use std::path::Path;

use crate::diagnostics::baseline::{baseline_stats, iratio_percent, BaselineStats};
use crate::diagnostics::indicators::{na4_series, INDICATOR_KEYS};
use crate::progress::Progress;

use super::error::AnalysisError;
use super::options::AnalysisOptions;
use super::record::{analyze_file, ChannelResult, Outputs};
use super::report::{AnalysisReport, BaselineReport, ChannelBaseline, Keyed, RecordReport};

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
        let scaled = Scaled {
            inner: progress,
            offset: i as f64 / files.len() as f64,
            scale: 1.0 / files.len() as f64,
        };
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
        let mut column: Vec<ChannelResult> = per_file.iter().map(|f| f[c].clone()).collect();
        let na4 = na4_series(&column.iter().map(|r| r.residual).collect::<Vec<_>>());
        for (r, v) in column.iter_mut().zip(na4) {
            r.report.indicators.na4 = v;
        }
        let stats: Vec<(&'static str, BaselineStats)> = INDICATOR_KEYS
            .iter()
            .map(|k| {
                (
                    *k,
                    baseline_stats(
                        column[..baseline]
                            .iter()
                            .map(|r| r.report.indicators.get(k)),
                    ),
                )
            })
            .collect();
        for (i, mut r) in column.into_iter().enumerate() {
            r.report.baseline = i < baseline;
            let mut values = Vec::new();
            let mut undefined = Vec::new();
            for (k, s) in &stats {
                match iratio_percent(r.report.indicators.get(k), s, baseline) {
                    Ok(v) => values.push((*k, Some(v))),
                    Err(why) => {
                        values.push((*k, None));
                        undefined.push((*k, why.to_string()));
                    }
                }
            }
            r.report.iratio_percent = Keyed(values);
            r.report.iratio_undefined = Keyed(undefined);
            reports[i].push(r.report);
        }
        channel_baselines.push(ChannelBaseline {
            channel: per_file[0][c].report.channel.clone(),
            indicators: Keyed(stats),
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

/// Maps a file's progress into its share of the whole run.
struct Scaled<'a> {
    inner: &'a dyn Progress,
    offset: f64,
    scale: f64,
}

impl Progress for Scaled<'_> {
    fn report(&self, fraction: f64, phrase: &str) {
        self.inner
            .report(self.offset + self.scale * fraction.clamp(0.0, 1.0), phrase);
    }
    fn cancelled(&self) -> bool {
        self.inner.cancelled()
    }
}
