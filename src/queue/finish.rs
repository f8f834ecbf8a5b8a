//! Finishing an analysis job: spectra to files, NA4 and IRatio against the asset's stored
//! history, and the record object the job result and the record listing carry.

use std::path::Path;

use serde_json::json;

use crate::analysis::record::ChannelResult;
use crate::analysis::trend::{evaluate, HistoryEntry};
use crate::diagnostics::indicators::{Indicators, Moments};
use crate::jobs::analyze::AnalyzeInput;
use crate::store::{ChannelRow, HistoryPoint, Store, StoreError};

/// Converts a stored history point into an entry of the trend computation.
pub fn history_entry(p: &HistoryPoint) -> HistoryEntry {
    HistoryEntry {
        indicators: serde_json::from_value::<Indicators>(p.indicators.clone()).unwrap_or_default(),
        residual: Moments {
            n: p.residual_n.max(0) as usize,
            mean: 0.0,
            m2: p.residual_m2,
            m4: p.residual_m4,
            m6: 0.0,
            m8: 0.0,
        },
        baseline: p.baseline,
    }
}

/// Writes each channel's spectra to `data_dir/spectra/{record}-{position}.json` and takes them
/// out of the reports (they are served from the files). Blocking file I/O: called on the
/// job's blocking thread.
pub fn store_spectra(
    data_dir: &Path,
    record_id: &str,
    results: &mut [ChannelResult],
) -> Vec<Option<String>> {
    let dir = data_dir.join("spectra");
    let _ = std::fs::create_dir_all(&dir);
    results
        .iter_mut()
        .enumerate()
        .map(|(position, r)| {
            let s = r.report.spectra.take()?;
            let path = dir.join(format!("{record_id}-{position}.json"));
            let text = serde_json::to_vec(&s).ok()?;
            std::fs::write(&path, text).ok()?;
            Some(path.to_string_lossy().into_owned())
        })
        .collect()
}

/// Builds the job result and the channel rows of an analysis whose spectra were stored by
/// [`store_spectra`].
pub async fn finish_analysis(
    store: &Store,
    input: &AnalyzeInput,
    results: Vec<ChannelResult>,
    spectra_paths: Vec<Option<String>>,
) -> Result<(serde_json::Value, Vec<ChannelRow>), StoreError> {
    // A record deleted while its job ran gets no channels (the insert checks it exists).
    let (measured_at, baseline) = store
        .record_of_job_by_record(&input.record_id)
        .await?
        .unwrap_or_default();
    let mut reports = Vec::with_capacity(results.len());
    let mut rows = Vec::with_capacity(results.len());
    for (position, r) in results.into_iter().enumerate() {
        let mut report = r.report;
        let spectra_path = spectra_paths.get(position).cloned().flatten();
        // The history of this channel with this record placed at its measurement time.
        let stored = store.history(&input.asset, &report.channel).await?;
        let mut entries: Vec<(i64, HistoryEntry)> = stored
            .iter()
            .filter(|p| p.record_id != input.record_id)
            .map(|p| (p.measured_at, history_entry(p)))
            .collect();
        let at = entries.partition_point(|(t, _)| *t <= measured_at);
        entries.insert(
            at,
            (
                measured_at,
                HistoryEntry {
                    indicators: report.indicators,
                    residual: r.residual,
                    baseline,
                },
            ),
        );
        let history: Vec<HistoryEntry> = entries.into_iter().map(|(_, e)| e).collect();
        let evaluated = evaluate(&history);
        report.indicators = evaluated.indicators[at];
        report.baseline = baseline;
        let (values, undefined) = evaluated.iratios(&report.indicators);
        report.iratio_percent = values;
        report.iratio_undefined = undefined;
        let value = serde_json::to_value(&report)?;
        rows.push(ChannelRow {
            record_id: input.record_id.clone(),
            channel: report.channel.clone(),
            position: position as i64,
            indicators: serde_json::to_value(report.indicators)?,
            residual_m2: r.residual.m2,
            residual_m4: r.residual.m4,
            residual_n: r.residual.n as i64,
            report: value.clone(),
            spectra_path,
        });
        reports.push(value);
    }
    Ok((
        json!({ "record_id": input.record_id, "asset": input.asset, "records": reports }),
        rows,
    ))
}
