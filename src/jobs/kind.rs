//! The kinds of job, the lane each queues in, and the dispatch of a job's input to its
//! kind's module.

use serde::{Deserialize, Serialize};

use crate::progress::Progress;

use super::output::{JobError, JobOutput};
use super::{analyze, campaign, simulate, test_kinds};

/// The kinds of job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JobKind {
    /// Analysis of an uploaded rig record (diagnostics pipeline).
    Analyze,
    /// Simulation of a scenario, then the diagnostics pipeline on its series.
    Simulate,
    /// A fault campaign: several scenarios, tabulated (paper tables 3-5). Fanned out, it
    /// joins its `campaign-scenario` children's results (a short job, queued in the short
    /// lane by its submission); stored by an earlier version, it runs them itself.
    Campaign,
    /// One scenario of a fanned-out campaign: simulation and pipeline, its row and details.
    CampaignScenario,
    /// Test only (enabled by `MOTORGEAR_TEST_JOBS=1`): sleeps cooperatively.
    TestSleep,
    /// Test only: panics, to show that a panicking job fails and the worker lives on.
    TestPanic,
}

/// The queue's lanes: long jobs (simulations, campaigns: seconds to minutes of CPU) may hold
/// only some of the workers, so short analyses always find one (`serve --long-workers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lane {
    /// Analyses of uploaded records (milliseconds to a second or two).
    Short,
    /// Simulations and campaigns.
    Long,
}

impl Lane {
    /// Name stored in the job row.
    pub fn name(self) -> &'static str {
        match self {
            Lane::Short => "short",
            Lane::Long => "long",
        }
    }
}

impl JobKind {
    /// The lane its jobs queue in (test kinds choose theirs in the input, see
    /// [`test_kinds`]).
    pub fn lane(self) -> Lane {
        match self {
            JobKind::Analyze | JobKind::TestSleep | JobKind::TestPanic => Lane::Short,
            JobKind::Simulate | JobKind::Campaign | JobKind::CampaignScenario => Lane::Long,
        }
    }

    /// Name stored in the job row.
    pub fn name(self) -> &'static str {
        match self {
            JobKind::Analyze => "analyze",
            JobKind::Simulate => "simulate",
            JobKind::Campaign => "campaign",
            JobKind::CampaignScenario => "campaign-scenario",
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
            "campaign-scenario" => JobKind::CampaignScenario,
            "test-sleep" => JobKind::TestSleep,
            "test-panic" => JobKind::TestPanic,
            _ => return None,
        })
    }
}

/// The files a job of `kind` writes for its result that every attempt writes alike (a
/// simulation's series): removed by the queue when the job ends without its result stored.
/// Files of one attempt (spectra) are named by [`super::attempt`].
pub(super) fn shared_files(kind: JobKind, input: &str) -> Vec<String> {
    match kind {
        JobKind::Simulate => serde_json::from_str::<simulate::SimulateInput>(input)
            .map(|i| vec![i.upload_path])
            .unwrap_or_default(),
        _ => Vec::new(),
    }
}

/// Runs a job of `kind` on `input` (the JSON stored with the job). Every number of the
/// output is finite: a non-finite one fails the job with [`JobError::NonFinite`].
pub(super) fn run(
    kind: JobKind,
    input: &str,
    progress: &dyn Progress,
) -> Result<JobOutput, JobError> {
    let out = run_kind(kind, input, progress)?;
    out.check_finite()?;
    Ok(out)
}

fn run_kind(kind: JobKind, input: &str, progress: &dyn Progress) -> Result<JobOutput, JobError> {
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
        JobKind::CampaignScenario => {
            let input: campaign::ScenarioInput = serde_json::from_str(input)
                .map_err(|e| JobError::Invalid(format!("invalid job input: {e}")))?;
            campaign::run_child(&input, progress)
        }
        JobKind::TestSleep => test_kinds::sleep(input, progress).map(JobOutput::Document),
        JobKind::TestPanic => test_kinds::panic(input),
    }
}
