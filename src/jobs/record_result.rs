//! The result of an analysed record (an uploaded one, or a simulation attached to an asset):
//! its spectra to files on the computation thread, then NA4 and IRatio placed against the
//! asset's stored history, and the record object the job result and the record listing
//! carry. This is the finish step of [`super::JobOutput::Analysis`]; the queue only sees
//! [`super::attempt`].

use std::path::Path;

use serde_json::json;

use crate::analysis::record::ChannelResult;
use crate::analysis::trend::HistoryEntry;
use crate::store::{ChannelRow, Store, StoreError};

use super::analyze::AnalyzeInput;
use super::asset_history::evaluate_placed;
use super::attempt_files::remove_files;
use super::finite::{self, StrictJsonError};
use super::output::{FinishError, Finished};

/// A store error met while finishing, as the job's error detail tells it.
fn transient(e: StoreError) -> FinishError {
    FinishError::Transient(format!("finishing the analysis failed: {e}"))
}

/// A failed strict conversion: a non-finite number fails the job for good, a JSON error is
/// reported like a store error (it never happens with the types serialised here).
fn strict(e: StrictJsonError) -> FinishError {
    match e {
        StrictJsonError::NonFinite(n) => FinishError::NonFinite(n),
        StrictJsonError::Json(e) => transient(StoreError::Json(e)),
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
pub(super) fn store_spectra(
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

/// Builds the job result and the channel rows of an analysis whose spectra were stored by
/// [`store_spectra`]: NA4 and IRatio against the asset's history as committed now (the
/// trend endpoint re-evaluates the whole history whenever it is read). `job_input` is the
/// job's stored input, which carries the record's fields (an analysis job's, or an attached
/// simulation's); `extra` goes into the result as `simulation`.
pub(super) async fn finish(
    store: &Store,
    job_input: &str,
    results: Vec<ChannelResult>,
    extra: Option<serde_json::Value>,
    spectra_paths: &[Option<String>],
) -> Result<Finished, FinishError> {
    let input = serde_json::from_str::<AnalyzeInput>(job_input)
        .map_err(|e| transient(StoreError::Json(e)))?;
    let mut reports = Vec::with_capacity(results.len());
    let mut rows = Vec::with_capacity(results.len());
    for (position, r) in results.into_iter().enumerate() {
        let mut report = r.report;
        let spectra_path = spectra_paths.get(position).cloned().flatten();
        // A record deleted while its job ran gets no channels (the insert checks it
        // exists), so its placement does not matter.
        let placement = store
            .placement(&input.asset, &input.record_id, &report.channel)
            .await
            .map_err(transient)?
            .unwrap_or_default();
        let new = HistoryEntry {
            indicators: report.indicators,
            residual: r.residual,
            baseline: placement.baseline,
        };
        let evaluated = evaluate_placed(&new, &placement.channel);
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
            other => strict(other),
        })?;
        rows.push(ChannelRow {
            record_id: input.record_id.clone(),
            channel: report.channel.clone(),
            position: position as i64,
            indicators: finite::to_value(&report.indicators).map_err(strict)?,
            residual_m2: r.residual.m2,
            residual_m4: r.residual.m4,
            residual_n: r.residual.n as i64,
            report: value.clone(),
            spectra_path,
        });
        reports.push(value);
    }
    let mut result =
        json!({ "record_id": input.record_id, "asset": input.asset, "records": reports });
    if let Some(extra) = extra {
        result["simulation"] = extra;
    }
    Ok(Finished {
        result,
        channels: rows,
    })
}
