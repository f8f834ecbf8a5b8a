//! The `campaign` job and its `campaign-scenario` children.
//!
//! The service fans a campaign out (docs/service.md, "Campaigns"): each scenario is a
//! `campaign-scenario` job of its own, which any worker of any process may claim, and
//! whose result is the scenario's [`ScenarioOutcome`]. The campaign's own job waits for
//! them in the store ([`crate::store::Backend::submit_family`]) and, once they all
//! succeeded, is claimed to join their results ([`join_input`], then [`run`]): the tables
//! are assembled by the same function as an in-process run ([`assemble`]), so the result
//! is the one a run of the whole campaign in one job gives. A campaign job stored by an
//! earlier version (no `fan_out`) still runs its scenarios on its own threads.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::output::{Document, JobError, JobOutput};
use super::simulate::job_error;
use crate::progress::Progress;
use crate::scenario::campaign::{
    assemble, in_campaign, run_campaign, run_scenario, CampaignSpec, ScenarioOutcome,
};
use crate::scenario::document::Scenario;

/// Input of a campaign job. The stored input of a job submitted by an earlier version may
/// also hold a `work_dir` (a scratch directory nothing was written to): unknown fields are
/// ignored, so such a job still runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignInput {
    /// What to run.
    pub spec: CampaignSpec,
    /// Its scenarios run as child jobs; this job joins their results.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fan_out: bool,
    /// The children's outcomes, added by the worker that claimed the join
    /// ([`join_input`]); never stored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joined: Option<Joined>,
}

/// What the join reads besides the campaign: its children's outcomes, and the time since
/// the submission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joined {
    /// The children's results, in any order.
    pub outcomes: Vec<ScenarioOutcome<Value>>,
    /// From the campaign's submission to the join (s).
    pub wall_s: f64,
}

/// Input of a `campaign-scenario` job: scenario `index` of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioInput {
    /// Its place in the campaign's list.
    pub index: usize,
    /// The scenario.
    pub scenario: Scenario,
    /// Upper frequency of the returned spectra (Hz).
    pub spectrum_max_hz: f64,
}

impl CampaignInput {
    /// The child jobs' inputs of a fanned-out campaign, in list order.
    pub fn children(&self) -> Vec<ScenarioInput> {
        self.spec
            .scenarios
            .iter()
            .enumerate()
            .map(|(index, scenario)| ScenarioInput {
                index,
                scenario: scenario.clone(),
                spectrum_max_hz: self.spec.spectrum_max_hz,
            })
            .collect()
    }
}

fn invalid(e: serde_json::Error) -> JobError {
    JobError::Invalid(format!("invalid job input: {e}"))
}

/// Runs a campaign job: the join of its children's outcomes when it fanned out, else
/// every scenario on the job's own threads.
pub fn run(input: &CampaignInput, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    if !input.fan_out {
        let report = run_campaign(&input.spec, progress).map_err(job_error)?;
        return Document::of(&report).map(JobOutput::Document);
    }
    let Some(joined) = &input.joined else {
        return Err(JobError::Invalid(
            "a fanned-out campaign is joined with its scenario jobs' results, which its worker did not give".into(),
        ));
    };
    let n = input.spec.scenarios.len();
    let mut outcomes: Vec<Option<ScenarioOutcome<Value>>> = vec![None; n];
    for o in &joined.outcomes {
        let slot = outcomes.get_mut(o.index).ok_or_else(|| {
            JobError::Invalid(format!(
                "a scenario job's index {} is not in 0..{n}",
                o.index
            ))
        })?;
        *slot = Some(o.clone());
    }
    let outcomes = outcomes
        .into_iter()
        .enumerate()
        .map(|(i, o)| o.ok_or_else(|| JobError::Invalid(format!("scenarios[{i}] has no result"))))
        .collect::<Result<Vec<_>, _>>()?;
    progress.report(1.0, "done");
    Document::of(&assemble(outcomes, n, joined.wall_s)).map(JobOutput::Document)
}

/// Whether a campaign job's stored input waits for children (then the worker adds their
/// results with [`join_input`] before running it).
pub fn fans_out(input: &str) -> bool {
    serde_json::from_str::<CampaignInput>(input).is_ok_and(|i| i.fan_out)
}

/// A fanned-out campaign's input with its children's results (`(input, result)` as the
/// store returns them) and the time since its submission.
pub fn join_input(
    input: &str,
    children: &[(String, Option<String>)],
    wall_s: f64,
) -> Result<String, JobError> {
    let mut campaign: CampaignInput = serde_json::from_str(input).map_err(invalid)?;
    let outcomes = children
        .iter()
        .map(|(child, result)| {
            let result = result.as_deref().ok_or_else(|| {
                let which = serde_json::from_str::<ScenarioInput>(child).map_or_else(
                    |_| "a scenario".to_string(),
                    |c| format!("scenarios[{}]", c.index),
                );
                JobError::Invalid(format!("{which} has no result"))
            })?;
            serde_json::from_str(result).map_err(invalid)
        })
        .collect::<Result<Vec<_>, _>>()?;
    campaign.joined = Some(Joined { outcomes, wall_s });
    serde_json::to_string(&campaign).map_err(invalid)
}

/// Runs a `campaign-scenario` job: its scenario's outcome, errors named by the scenario's
/// place in the campaign.
pub fn run_child(input: &ScenarioInput, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    let outcome = run_scenario(
        input.index,
        &input.scenario,
        input.spectrum_max_hz,
        progress,
    )
    .map_err(|e| job_error(in_campaign(input.index, &input.scenario.name, e)))?;
    Document::of(&outcome).map(JobOutput::Document)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    #[test]
    fn an_input_stored_with_a_work_dir_still_reads() {
        let spec = CampaignSpec::paper(1.0);
        let mut stored = serde_json::to_value(CampaignInput {
            spec: spec.clone(),
            fan_out: false,
            joined: None,
        })
        .unwrap();
        stored["work_dir"] = serde_json::json!("/data/campaigns/0193");
        let read: CampaignInput = serde_json::from_value(stored).unwrap();
        assert_eq!(read.spec, spec);
        assert!(!read.fan_out);
    }

    /// Two short decoupled scenarios, one healthy (the reference) and one cracked.
    fn small() -> CampaignInput {
        let mut spec = CampaignSpec::paper(0.4);
        spec.scenarios.retain(|s| s.name == "g0" || s.name == "g75");
        spec.threads = Some(1);
        CampaignInput {
            spec,
            fan_out: true,
            joined: None,
        }
    }

    #[test]
    fn the_join_of_the_scenario_jobs_is_the_in_process_campaign() {
        let input = small();
        let whole = run_campaign(&input.spec, &Silent).unwrap();
        // Each child as a job would run it, its result stored as JSON text, given back in
        // reverse order.
        let mut children: Vec<(String, Option<String>)> = input
            .children()
            .iter()
            .map(|c| {
                let JobOutput::Document(d) = run_child(c, &Silent).unwrap() else {
                    panic!("a document")
                };
                (
                    serde_json::to_string(c).unwrap(),
                    Some(d.into_value().to_string()),
                )
            })
            .collect();
        children.reverse();
        let stored = serde_json::to_string(&input).unwrap();
        assert!(fans_out(&stored));
        let joined: CampaignInput =
            serde_json::from_str(&join_input(&stored, &children, 1.5).unwrap()).unwrap();
        let JobOutput::Document(d) = run(&joined, &Silent).unwrap() else {
            panic!("a document")
        };
        let mut got = d.into_value();
        let mut want = serde_json::to_value(&whole).unwrap();
        assert_eq!(got["threads"], 2);
        assert_eq!(got["wall_s"], 1.5);
        // Apart from the wall times (the campaign's, and each integration's) and the
        // threads, every member is the same, and every number read back is the number
        // written (serde_json's float_roundtrip).
        for doc in [&mut got, &mut want] {
            doc.as_object_mut().unwrap().remove("threads");
            without_wall_times(doc);
        }
        assert_eq!(got, want);
        assert!(want["decoupled"][1]["iratio_percent"]["fm4"].is_f64());
    }

    /// Removes every member named `*wall_s` (measured times).
    fn without_wall_times(v: &mut Value) {
        match v {
            Value::Object(o) => {
                o.retain(|k, _| !k.ends_with("wall_s"));
                o.values_mut().for_each(without_wall_times);
            }
            Value::Array(a) => a.iter_mut().for_each(without_wall_times),
            _ => {}
        }
    }

    #[test]
    fn a_join_without_every_result_fails_and_names_the_scenario() {
        let input = small();
        let stored = serde_json::to_string(&input).unwrap();
        let child = serde_json::to_string(&input.children()[1]).unwrap();
        let e = join_input(&stored, &[(child, None)], 0.0).unwrap_err();
        assert_eq!(e.to_string(), "scenarios[1] has no result");
        // A stored fanned-out input without its children's results does not run.
        assert!(matches!(run(&input, &Silent), Err(JobError::Invalid(_))));
    }
}
