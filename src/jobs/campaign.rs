//! The `campaign` job: runs a [`CampaignSpec`] (its scenarios on the job's own threads) and
//! returns the tables and details as the result document. The reduced series pass to the
//! pipeline in memory; the job's scratch directory under the data directory is removed when
//! the job ends.

use serde::{Deserialize, Serialize};

use super::output::{Document, JobError, JobOutput};
use super::simulate::job_error;
use crate::progress::Progress;
use crate::scenario::campaign::{run_campaign, CampaignSpec};

/// Input of a campaign job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignInput {
    /// What to run.
    pub spec: CampaignSpec,
    /// Scratch directory for the series (under the data directory).
    pub work_dir: String,
}

/// Runs the job.
pub fn run(input: &CampaignInput, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    let dir = std::path::Path::new(&input.work_dir);
    let result = run_campaign(&input.spec, dir, progress);
    let _ = std::fs::remove_dir_all(dir);
    let report = result.map_err(job_error)?;
    Document::of(&report).map(JobOutput::Document)
}
