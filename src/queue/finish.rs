//! Finishing an analysis job: spectra to files, NA4 and IRatio against the asset's stored
//! history, and the record object the job result and the record listing carry.

use std::path::Path;

use serde::Deserialize;
use serde_json::json;

use crate::analysis::record::ChannelResult;
use crate::analysis::trend::{EvaluatedRecord, HistoryEntry, StoredBaseline, VariancePrefix};
use crate::diagnostics::indicators::{Indicators, Moments};
use crate::jobs::analyze::AnalyzeInput;
use crate::jobs::finite::{self, NonFinite, StrictJsonError};
use crate::store::{BaselineRow, ChannelRow, HistoryPoint, Store, StoreError};

/// Why an analysis could not be finished.
#[derive(Debug, thiserror::Error)]
pub enum FinishError {
    /// Reading the history failed.
    #[error("{0}")]
    Store(#[from] StoreError),
    /// NA4 or an IRatio against the history is not finite.
    #[error("{0}")]
    NonFinite(NonFinite),
}

impl From<StrictJsonError> for FinishError {
    fn from(e: StrictJsonError) -> FinishError {
        match e {
            StrictJsonError::NonFinite(n) => FinishError::NonFinite(n),
            StrictJsonError::Json(e) => FinishError::Store(StoreError::Json(e)),
        }
    }
}

/// Converts a stored history point into an entry of the trend computation.
pub fn history_entry(p: &HistoryPoint) -> HistoryEntry {
    HistoryEntry {
        indicators: Indicators::deserialize(&p.indicators).unwrap_or_default(),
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

/// What a channel's spectra file holds: the spectra and, for the plots, the waveforms.
#[derive(serde::Serialize)]
struct StoredPlots<'a> {
    #[serde(flatten)]
    spectra: &'a crate::analysis::report::SpectraReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    waveforms: Option<&'a crate::analysis::report::Waveforms>,
}

/// Writes each channel's spectra (and waveforms) to
/// `data_dir/spectra/{record}-a{attempt}-{position}.json`
/// and takes them out of the reports (they are served from the files). The attempt is in the
/// name so that an attempt whose lease was lost (presumed dead, its job re-run) never
/// overwrites or removes the files of the attempt that owns the job. Blocking file I/O:
/// called on the job's computation thread; on an error the files written so far are removed.
pub fn store_spectra(
    data_dir: &Path,
    record_id: &str,
    attempt: i64,
    results: &mut [ChannelResult],
) -> std::io::Result<Vec<Option<String>>> {
    let dir = data_dir.join("spectra");
    std::fs::create_dir_all(&dir)?;
    let mut paths = Vec::with_capacity(results.len());
    for (position, r) in results.iter_mut().enumerate() {
        let waveforms = r.report.waveforms.take();
        let Some(spectra) = r.report.spectra.take() else {
            paths.push(None);
            continue;
        };
        let path = dir.join(format!("{record_id}-a{attempt}-{position}.json"));
        let stored = StoredPlots {
            spectra: &spectra,
            waveforms: waveforms.as_ref(),
        };
        let written = serde_json::to_vec(&stored)
            .map_err(std::io::Error::other)
            .and_then(|text| std::fs::write(&path, text));
        if let Err(e) = written {
            let _ = std::fs::remove_file(&path);
            remove_files(paths.iter().flatten());
            return Err(e);
        }
        paths.push(Some(path.to_string_lossy().into_owned()));
    }
    Ok(paths)
}

/// Removes files (missing ones are fine), logging other failures.
pub fn remove_files<'a>(paths: impl IntoIterator<Item = &'a String>) {
    for p in paths {
        match std::fs::remove_file(p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => tracing::warn!(file = %p, error = %e, "could not remove a file"),
        }
    }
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
    spectra_paths: &[Option<String>],
) -> Result<(serde_json::Value, Vec<ChannelRow>), FinishError> {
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
        let value = finite::to_value(&report).map_err(|e| match e {
            StrictJsonError::NonFinite(mut n) => {
                n.path = format!("records[{position}].{}", n.path);
                FinishError::NonFinite(n)
            }
            other => other.into(),
        })?;
        rows.push(ChannelRow {
            record_id: input.record_id.clone(),
            channel: report.channel.clone(),
            position: position as i64,
            indicators: finite::to_value(&report.indicators)?,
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
