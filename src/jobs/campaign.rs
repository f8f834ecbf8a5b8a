//! The `campaign` job: runs a [`CampaignSpec`] (its scenarios on the job's own threads, their
//! series analysed in memory) and returns the tables and details as the result document. It
//! writes no file.

use serde::{Deserialize, Serialize};

use super::output::{Document, JobError, JobOutput};
use super::simulate::job_error;
use crate::progress::Progress;
use crate::scenario::campaign::{run_campaign, CampaignSpec};

/// Input of a campaign job. The stored input of a job submitted by an earlier version also
/// holds a `work_dir` (a scratch directory nothing was written to): unknown fields are
/// ignored, so such a job still runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignInput {
    /// What to run.
    pub spec: CampaignSpec,
}

/// Runs the job.
pub fn run(input: &CampaignInput, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    let report = run_campaign(&input.spec, progress).map_err(job_error)?;
    Document::of(&report).map(JobOutput::Document)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_stored_with_a_work_dir_still_reads() {
        let spec = CampaignSpec::paper(1.0);
        let mut stored = serde_json::to_value(CampaignInput { spec: spec.clone() }).unwrap();
        stored["work_dir"] = serde_json::json!("/data/campaigns/0193");
        let read: CampaignInput = serde_json::from_value(stored).unwrap();
        assert_eq!(read, CampaignInput { spec });
    }
}
