//! A job's input as one host reads it: the stored paths of its files (written on the host
//! that took the upload) replaced by where this host has them. On SQLite every process
//! shares the data directory and nothing changes; on PostgreSQL a worker fetches an upload
//! into its scratch directory and writes a series into its own data directory, then
//! publishes it (`data_dir/shared.rs`).

use super::analyze::AnalyzeInput;
use super::kind::JobKind;
use super::output::JobError;
use super::simulate::SimulateInput;

/// The stored paths of the files a job of `kind` reads (an upload and its encoder file).
pub fn input_files(kind: JobKind, input: &str) -> Vec<String> {
    match kind {
        JobKind::Analyze => serde_json::from_str::<AnalyzeInput>(input)
            .map(|i| {
                std::iter::once(i.upload_path)
                    .chain(i.options.encoder_file)
                    .collect()
            })
            .unwrap_or_default(),
        _ => Vec::new(),
    }
}

fn invalid(e: serde_json::Error) -> JobError {
    JobError::Invalid(format!("invalid job input: {e}"))
}

/// The input with every stored path `p` (read or written) replaced by `local(p)`; kinds
/// without files unchanged.
pub fn relocate(
    kind: JobKind,
    input: &str,
    local: &dyn Fn(&str) -> String,
) -> Result<String, JobError> {
    match kind {
        JobKind::Analyze => {
            let mut i: AnalyzeInput = serde_json::from_str(input).map_err(invalid)?;
            i.upload_path = local(&i.upload_path);
            i.options.encoder_file = i.options.encoder_file.as_deref().map(local);
            serde_json::to_string(&i).map_err(invalid)
        }
        JobKind::Simulate => {
            let mut i: SimulateInput = serde_json::from_str(input).map_err(invalid)?;
            i.upload_path = local(&i.upload_path);
            serde_json::to_string(&i).map_err(invalid)
        }
        _ => Ok(input.to_string()),
    }
}
