//! One attempt at a job, in the two steps the queue runs for every kind alike: the run step
//! ([`JobKind::run_attempt`], blocking, on a computation thread) computes the output and
//! writes the files it needs; the finish step ([`JobKind::finish`], async, just before the
//! completion is committed) turns the output into the stored result, reading the store when
//! the kind needs to (an analysed record is placed against its asset's history). What each
//! kind does in either step stays here and in its module: the queue claims, heartbeats,
//! settles and fences without knowing what it runs.

use std::path::Path;

use crate::progress::Progress;
use crate::store::Store;

use super::analyze::AnalyzeInput;
use super::attempt_files::AttemptFiles;
use super::kind::{run, shared_files, JobKind};
use super::output::{Document, FinishError, Finished, JobError, JobOutput};
use super::record_result;

/// A computed attempt: its output and the files written for it.
pub struct Computed {
    /// The output, for [`JobKind::finish`].
    pub output: JobOutput,
    /// The files, removed by the queue when the result is not stored.
    pub files: AttemptFiles,
}

impl JobKind {
    /// The run step, on the job's computation thread: the kind's pure computation
    /// ([`run`]), then the files of its result (an analysis's spectra: blocking I/O,
    /// so here rather than on the async runtime). `attempt` names this attempt's own files.
    pub fn run_attempt(
        self,
        input: &str,
        attempt: i64,
        data_dir: &Path,
        progress: &dyn Progress,
    ) -> Result<Computed, JobError> {
        let mut output = run(self, input, progress)?;
        let mut own = Vec::new();
        if let JobOutput::Analysis(results, _) = &mut output {
            let i = serde_json::from_str::<AnalyzeInput>(input)
                .map_err(|e| JobError::Invalid(format!("invalid job input: {e}")))?;
            own = record_result::store_spectra(data_dir, &i.record_id, attempt, results)
                .map_err(|e| JobError::Transient(format!("writing the spectra: {e}")))?;
        }
        Ok(Computed {
            output,
            files: AttemptFiles {
                own,
                shared: shared_files(self, input),
            },
        })
    }

    /// The finish step, on the async runtime just before the completion is written: a
    /// document is the result as it is; an analysed record is placed against its asset's
    /// history as committed now. `input` is the job's stored input, `files` the run step's.
    pub async fn finish(
        self,
        store: &Store,
        input: &str,
        output: JobOutput,
        files: &AttemptFiles,
    ) -> Result<Finished, FinishError> {
        match output {
            JobOutput::Document(d) => Ok(Finished {
                result: d.into_value(),
                channels: Vec::new(),
            }),
            JobOutput::Analysis(results, extra) => {
                let extra = extra.map(Document::into_value);
                record_result::finish(store, input, results, extra, &files.own).await
            }
        }
    }

    /// Whether the kind only runs in a server started for the queue's own tests.
    pub fn test_only(self) -> bool {
        matches!(self, JobKind::TestSleep | JobKind::TestPanic)
    }
}
