//! The analysis job: one uploaded record through the diagnostics pipeline, as the CLI runs it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::analysis::record::{analyze_file, ChannelResult, Outputs};
use crate::analysis::{AnalysisError, AnalysisOptions};
use crate::progress::Progress;

use super::output::JobError;

/// Input of an analysis job (validated by the API before it is queued).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalyzeInput {
    /// The record.
    pub record_id: String,
    /// Its asset.
    pub asset: String,
    /// The stored CSV.
    pub upload_path: String,
    /// The name reported as `file` and in error messages (the upload's `label`, or
    /// `upload.csv`).
    pub file_label: String,
    /// Analysis options; `encoder_file`, if any, is the stored encoder CSV.
    pub options: AnalysisOptions,
}

/// Runs the analysis of every signal channel, with spectra.
pub fn run(input: &AnalyzeInput, progress: &dyn Progress) -> Result<Vec<ChannelResult>, JobError> {
    let source = input.options.validate().map_err(classify)?;
    analyze_file(
        Path::new(&input.upload_path),
        &input.file_label,
        &input.options,
        &source,
        // Waveforms too: they are stored with the spectra, for the plots.
        Outputs {
            spectra: true,
            waveforms: true,
        },
        progress,
    )
    .map_err(classify)
}

fn classify(e: AnalysisError) -> JobError {
    match e {
        AnalysisError::Cancelled => JobError::Cancelled,
        e if e.is_input_error() => JobError::Invalid(e.to_string()),
        e => JobError::Transient(e.to_string()),
    }
}
