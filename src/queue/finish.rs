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

/// Builds the job result and the channel rows of an analysis.
pub async fn finish_analysis(
    store: &Store,
    data_dir: &Path,
    input: &AnalyzeInput,
    results: Vec<ChannelResult>,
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
        let spectra_path = match report.spectra.take() {
            Some(s) => {
                let dir = data_dir.join("spectra");
                let path = dir.join(format!("{}-{position}.json", input.record_id));
                let text = serde_json::to_vec(&s)?;
                let written = tokio::fs::create_dir_all(&dir).await.is_ok()
                    && tokio::fs::write(&path, text).await.is_ok();
                written.then(|| path.to_string_lossy().into_owned())
            }
            None => None,
        };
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
