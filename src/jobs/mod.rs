//! Job kinds: each is a pure function from a validated input to an output, run on a blocking
//! thread by a worker with a progress sink that can also cancel it. Adding a kind (the
//! simulation and campaign jobs of issues 4 and 5) means adding a variant here and its
//! module; the queue, the worker and the API's job routes do not change.

pub mod analyze;
pub mod campaign;
pub mod simulate;
pub mod test_kinds;

use serde::{Deserialize, Serialize};

use crate::progress::Progress;

/// The kinds of job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JobKind {
    /// Analysis of an uploaded rig record (diagnostics pipeline).
    Analyze,
    /// Simulation of a scenario, then the diagnostics pipeline on its series.
    Simulate,
    /// A fault campaign: several scenarios, tabulated (paper tables 3-5).
    Campaign,
    /// Test only (enabled by `MOTORGEAR_TEST_JOBS=1`): sleeps cooperatively.
    TestSleep,
    /// Test only: panics, to show that a panicking job fails and the worker lives on.
    TestPanic,
}

impl JobKind {
    /// Name stored in the job row.
    pub fn name(self) -> &'static str {
        match self {
            JobKind::Analyze => "analyze",
            JobKind::Simulate => "simulate",
            JobKind::Campaign => "campaign",
            JobKind::TestSleep => "test-sleep",
            JobKind::TestPanic => "test-panic",
        }
    }

    /// Parses a stored name.
    pub fn parse(s: &str) -> Option<JobKind> {
        Some(match s {
            "analyze" => JobKind::Analyze,
            "simulate" => JobKind::Simulate,
            "campaign" => JobKind::Campaign,
            "test-sleep" => JobKind::TestSleep,
            "test-panic" => JobKind::TestPanic,
            _ => return None,
        })
    }
}

/// Why a job did not produce an output.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JobError {
    /// The input cannot be processed (bad CSV, bad options): retrying will not help.
    #[error("{0}")]
    Invalid(String),
    /// A problem of the environment (I/O): worth retrying.
    #[error("{0}")]
    Transient(String),
    /// Stopped on request.
    #[error("cancelled")]
    Cancelled,
}

/// The output of a job.
#[derive(Debug, Clone, PartialEq)]
pub enum JobOutput {
    /// An analysis: one result per signal channel, finished by the worker against the
    /// asset's history, with an optional document added to the result (a simulation's
    /// summary when the analysed record was simulated).
    Analysis(
        Vec<crate::analysis::record::ChannelResult>,
        Option<serde_json::Value>,
    ),
    /// Any other kind: its result document.
    Document(serde_json::Value),
}

/// Runs a job of `kind` on `input` (the JSON stored with the job).
pub fn run(kind: JobKind, input: &str, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    match kind {
        JobKind::Analyze => {
            let input: analyze::AnalyzeInput = serde_json::from_str(input)
                .map_err(|e| JobError::Invalid(format!("invalid job input: {e}")))?;
            analyze::run(&input, progress).map(|r| JobOutput::Analysis(r, None))
        }
        JobKind::Simulate => {
            let input: simulate::SimulateInput = serde_json::from_str(input)
                .map_err(|e| JobError::Invalid(format!("invalid job input: {e}")))?;
            simulate::run(&input, progress)
        }
        JobKind::Campaign => {
            let input: campaign::CampaignInput = serde_json::from_str(input)
                .map_err(|e| JobError::Invalid(format!("invalid job input: {e}")))?;
            campaign::run(&input, progress)
        }
        JobKind::TestSleep => test_kinds::sleep(input, progress).map(JobOutput::Document),
        JobKind::TestPanic => test_kinds::panic(input),
    }
}
