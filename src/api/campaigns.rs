//! Campaign jobs: `POST /v1/campaigns` with `{"paper": true}`, a list of presets, or a list
//! of scenarios -> 202 + the campaign's job, fanned out into one `campaign-scenario` job per
//! scenario (`GET /v1/jobs?parent={id}`), which any worker may claim; the campaign's job
//! follows its children (progress, failure, cancellation) and then joins them. Its result (`GET /v1/jobs/{id}/result`) holds the tables
//! (`coupled`, `decoupled`: FM4, M6A, Kurtosis, IRatio per scenario, the motor current
//! signature) and every scenario's summary and spectra.

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;
use serde::Deserialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

use super::admission::admit;
use super::idempotency::idempotency_key;
use super::jobs::answer_submission;
use super::json_body::{from_value, JsonBody};
use super::problem::Problem;
use super::query_options::check_priority;
use super::simulations::MAX_SERVICE_DURATION_S;
use super::state::AppState;
use super::upload::hex;
use crate::jobs::campaign::CampaignInput;
use crate::jobs::{JobKind, Lane};
use crate::scenario::campaign::{CampaignSpec, PAPER_DURATION_S};
use crate::scenario::document::Scenario;
use crate::scenario::presets::{preset, PRESETS};
use crate::store::NewJob;

/// Most scenarios one campaign may hold in the service.
pub const MAX_SERVICE_SCENARIOS: usize = 16;

/// The body of `POST /v1/campaigns`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignRequest {
    /// The paper's nine scenarios.
    #[serde(default)]
    paper: bool,
    /// Presets to run (not with `paper` or `scenarios`).
    #[serde(default)]
    presets: Vec<String>,
    /// Scenarios to run (not with `paper` or `presets`); omitted fields default.
    #[serde(default)]
    scenarios: Vec<Value>,
    /// Recorded duration of every scenario (s); default 8 for `paper` and `presets`.
    #[serde(default)]
    duration_s: Option<f64>,
    /// Accepted for compatibility and ignored: each scenario is a job of its own, run on one
    /// worker's thread (the CLI's `campaign --threads` still sets its threads).
    #[serde(default)]
    threads: Option<usize>,
    /// Upper frequency of the returned spectra (Hz, default 1000).
    #[serde(default)]
    spectrum_max_hz: Option<f64>,
    /// Queue priority (higher first), -100..=100.
    #[serde(default)]
    priority: i64,
}

fn spec_of(req: &CampaignRequest) -> Result<CampaignSpec, Problem> {
    let given = [
        req.paper,
        !req.presets.is_empty(),
        !req.scenarios.is_empty(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(Problem::unprocessable(
            "give exactly one of `paper: true`, `presets` or `scenarios`",
        )
        .field("paper"));
    }
    let duration = req.duration_s.unwrap_or(PAPER_DURATION_S);
    let mut spec = if req.paper {
        CampaignSpec::paper(duration)
    } else if !req.presets.is_empty() {
        let scenarios = req
            .presets
            .iter()
            .enumerate()
            .map(|(i, p)| {
                preset(p)
                    .map(|s| Scenario {
                        duration_s: duration,
                        ..s
                    })
                    .ok_or_else(|| {
                        Problem::unprocessable(format!(
                            "unknown preset `{p}`; presets: {}",
                            PRESETS.join(", ")
                        ))
                        .field(format!("presets[{i}]"))
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        CampaignSpec {
            scenarios,
            ..CampaignSpec::paper(duration)
        }
    } else {
        let scenarios = req
            .scenarios
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let what = format!("scenarios[{i}]");
                let mut s: Scenario = from_value(v.clone(), &what).map_err(|p| {
                    let field = p
                        .field
                        .clone()
                        .map_or(what.clone(), |f| format!("{what}.{f}"));
                    p.unprocessable_now().field(field)
                })?;
                if let Some(d) = req.duration_s {
                    s.duration_s = d;
                }
                Ok(s)
            })
            .collect::<Result<Vec<_>, Problem>>()?;
        CampaignSpec {
            scenarios,
            ..CampaignSpec::paper(duration)
        }
    };
    spec.threads = req.threads;
    if let Some(f) = req.spectrum_max_hz {
        spec.spectrum_max_hz = f;
    }
    if spec.scenarios.len() > MAX_SERVICE_SCENARIOS {
        return Err(Problem::unprocessable(format!(
            "{} scenarios exceed the service's limit of {MAX_SERVICE_SCENARIOS}",
            spec.scenarios.len()
        ))
        .field("scenarios"));
    }
    if let Some((i, s)) = spec
        .scenarios
        .iter()
        .enumerate()
        .find(|(_, s)| s.duration_s > MAX_SERVICE_DURATION_S)
    {
        return Err(Problem::unprocessable(format!(
            "scenarios[{i}].duration_s = {} s exceeds the service's limit of {MAX_SERVICE_DURATION_S} s",
            s.duration_s
        ))
        .field("duration_s"));
    }
    Ok(spec)
}

/// `POST /v1/campaigns`.
pub async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(req): JsonBody<CampaignRequest>,
) -> Result<Response, Problem> {
    check_priority(req.priority)?;
    let spec = spec_of(&req)?;
    // Every scenario's geometry, faults and settings, checked off the async threads.
    let checked = spec.clone();
    tokio::task::spawn_blocking(move || checked.validate())
        .await
        .map_err(Problem::internal)?
        .map_err(|e| Problem::unprocessable(e.to_string()).field(e.path.to_string()))?;
    admit(&state, None, 0).await?;
    let input = CampaignInput {
        spec,
        fan_out: true,
        joined: None,
    };
    let fingerprint = hex(&Sha256::digest(
        format!(
            "{}|{}",
            serde_json::to_string(&input.spec).unwrap_or_default(),
            req.priority
        )
        .as_bytes(),
    ));
    let key = idempotency_key(&headers, "POST /v1/campaigns", fingerprint)?;
    let (parent, children) = family(&input, req.priority)?;
    let outcome = state
        .store
        .submit_family(&parent, &children, key.as_ref())
        .await?;
    answer_submission(&state, outcome, "; use a new key for a new campaign")
}

/// The campaign's job and its scenario jobs. The campaign's own work is the join of its
/// children's results, milliseconds, so it queues in the short lane; the scenarios in the
/// long one, like simulations.
fn family(input: &CampaignInput, priority: i64) -> Result<(NewJob, Vec<NewJob>), Problem> {
    let parent = NewJob {
        id: uuid::Uuid::now_v7().to_string(),
        kind: JobKind::Campaign.name().into(),
        priority,
        asset: None,
        input: serde_json::to_value(input).map_err(Problem::internal)?,
        max_attempts: 3,
        lane: Lane::Short.name(),
    };
    let children = input
        .children()
        .iter()
        .map(|c| {
            Ok(NewJob {
                id: uuid::Uuid::now_v7().to_string(),
                kind: JobKind::CampaignScenario.name().into(),
                priority,
                asset: None,
                input: serde_json::to_value(c).map_err(Problem::internal)?,
                max_attempts: 3,
                lane: JobKind::CampaignScenario.lane().name(),
            })
        })
        .collect::<Result<Vec<_>, Problem>>()?;
    Ok((parent, children))
}
