//! Finishing an analysis job: spectra to files, NA4 and IRatio against the asset's stored
//! history, and the record object the job result and the record listing carry.

use std::path::Path;

use serde_json::json;

use crate::analysis::record::ChannelResult;
use crate::analysis::trend::{EvaluatedRecord, HistoryEntry, StoredBaseline, VariancePrefix};
use crate::diagnostics::indicators::{Indicators, Moments};
use crate::jobs::analyze::AnalyzeInput;
use crate::store::{BaselineRow, ChannelRow, HistoryPoint, Store, StoreError};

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
/// job's computation thread.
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

/// A stored baseline row as the trend computation takes it (an unreadable indicator
/// document reads as all-undefined, as in [`history_entry`]).
pub(crate) fn stored_baseline(b: &BaselineRow) -> StoredBaseline {
    StoredBaseline {
        indicators: serde_json::from_str::<Indicators>(&b.indicators).unwrap_or_default(),
        residual: Moments {
            n: b.residual_n.max(0) as usize,
            mean: 0.0,
            m2: b.residual_m2,
            m4: b.residual_m4,
            m6: 0.0,
            m8: 0.0,
        },
        prefix: VariancePrefix {
            count: b.prefix_count.max(0) as usize,
            sum_m2: b.prefix_sum_m2,
        },
        after_new: b.after,
    }
}

/// Builds the job result and the channel rows of an analysis whose spectra were stored by
/// [`store_spectra`]: NA4 and IRatio against the asset's history as committed now (the
/// trend endpoint re-evaluates the whole history whenever it is read).
pub async fn finish_analysis(
    store: &Store,
    input: &AnalyzeInput,
    results: Vec<ChannelResult>,
    spectra_paths: Vec<Option<String>>,
) -> Result<(serde_json::Value, Vec<ChannelRow>), StoreError> {
    let mut reports = Vec::with_capacity(results.len());
    let mut rows = Vec::with_capacity(results.len());
    for (position, r) in results.into_iter().enumerate() {
        let mut report = r.report;
        let spectra_path = spectra_paths.get(position).cloned().flatten();
        // A record deleted while its job ran gets no channels (the insert checks it
        // exists), so its placement does not matter.
        let placement = store
            .placement(&input.asset, &input.record_id, &report.channel)
            .await?
            .unwrap_or_default();
        let before = VariancePrefix {
            count: placement.channel.before_count.max(0) as usize,
            sum_m2: placement.channel.before_sum_m2,
        };
        let baselines: Vec<StoredBaseline> = placement
            .channel
            .baselines
            .iter()
            .map(stored_baseline)
            .collect();
        let new = HistoryEntry {
            indicators: report.indicators,
            residual: r.residual,
            baseline: placement.baseline,
        };
        let evaluated = EvaluatedRecord::place(&new, before, &baselines);
        report.indicators = evaluated.indicators;
        report.baseline = placement.baseline;
        let (values, undefined) = evaluated.iratios();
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
