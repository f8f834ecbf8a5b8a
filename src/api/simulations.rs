//! Simulation jobs: `POST /v1/simulations` (a scenario, a preset, or a preset with
//! overrides) -> 202 + the job; `GET /v1/simulations/{id}/series` downloads the simulated
//! time series as CSV once the job has succeeded. A simulation attached to an asset also
//! creates a record, which the job analyses like an upload, so it joins the asset's trend.

use axum::body::Body;
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

use super::admission::admit;
use super::asset_name::check_asset;
use super::idempotency::idempotency_key;
use super::jobs::{submitted, ListedJob};
use super::json_body::{from_value, JsonBody};
use super::problem::Problem;
use super::query_options::check_priority;
use super::state::AppState;
use super::time_format::parse_rfc3339;
use super::upload::hex;
use crate::data_dir::shared::{self, LocalCopy, SharedError};
use crate::field_error::FieldError;
use crate::jobs::simulate::SimulateInput;
use crate::jobs::JobKind;
use crate::scenario::document::Scenario;
use crate::scenario::presets::{preset, PRESETS};
use crate::scenario::record_analysis::{analysis_options, report_signals};
use crate::scenario::run::{faulty_planet, validate};
use crate::store::{JobState, NewJob, NewRecord, SubmitOutcome};

/// Longest simulated record the service accepts (s); the CLI has no such limit.
pub const MAX_SERVICE_DURATION_S: f64 = 60.0;

/// The body of `POST /v1/simulations`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationRequest {
    /// A preset to start from: `g0`, `g25`, `g50`, `g75` (decoupled) or `b0g0`, `b1g0`,
    /// `b1g25`, `b1g75`, `b0g25`, `b0g75` (coupled).
    #[serde(default)]
    preset: Option<String>,
    /// A scenario (fields not given take their defaults); not with `preset`.
    #[serde(default)]
    scenario: Option<Value>,
    /// Overrides applied last, dotted keys as the CLI's `--set` (`{"crack.level": 0.5}`).
    #[serde(default)]
    set: serde_json::Map<String, Value>,
    /// Attach the simulated record to this asset (it then appears in its records and trend).
    #[serde(default)]
    asset: Option<String>,
    /// Measurement time of the attached record (RFC 3339); default now.
    #[serde(default)]
    measured_at: Option<String>,
    /// Mark the attached record as healthy baseline.
    #[serde(default)]
    baseline: bool,
    /// Label of the attached record.
    #[serde(default)]
    label: Option<String>,
    /// Queue priority (higher first), -100..=100.
    #[serde(default)]
    priority: i64,
}

fn scenario_of(req: &SimulationRequest) -> Result<Scenario, Problem> {
    let base = match (&req.preset, &req.scenario) {
        (Some(_), Some(_)) => {
            return Err(
                Problem::unprocessable("give either `preset` or `scenario`, not both")
                    .field("preset"),
            )
        }
        (Some(p), None) => preset(p).ok_or_else(|| {
            Problem::unprocessable(format!(
                "unknown preset `{p}`; presets: {}",
                PRESETS.join(", ")
            ))
            .field("preset")
        })?,
        (None, Some(v)) => from_value::<Scenario>(v.clone(), "scenario").map_err(|p| {
            let field = p
                .field
                .clone()
                .map_or("scenario".into(), |f| format!("scenario.{f}"));
            p.unprocessable_now().field(field)
        })?,
        (None, None) => Scenario::default(),
    };
    let sets: Vec<String> = req.set.iter().map(|(k, v)| format!("{k}={v}")).collect();
    base.with_overrides(sets.iter().map(String::as_str))
        .map_err(|e| Problem::unprocessable(e.to_string()).field(format!("set.{}", e.key)))
}

/// The 422 of a scenario out of range. `field` names the member where the body has it: under
/// `scenario` when the body gave one (`scenario.gear.x_ring`), the `set` key when an
/// override set it (`set.crack.level`), else the preset's member (`crack.level`).
fn scenario_refused(req: &SimulationRequest, e: &FieldError) -> Problem {
    let path = e.path.to_string();
    let field = if req.set.contains_key(&path) {
        format!("set.{path}")
    } else if req.scenario.is_some() {
        format!("scenario.{path}")
    } else {
        path
    };
    Problem::unprocessable(e.to_string()).field(field)
}

/// `POST /v1/simulations`.
pub async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(req): JsonBody<SimulationRequest>,
) -> Result<Response, Problem> {
    check_priority(req.priority)?;
    if req.label.as_ref().is_some_and(|l| l.chars().count() > 256) {
        return Err(Problem::unprocessable("label is limited to 256 characters").field("label"));
    }
    let scenario = scenario_of(&req)?;
    if scenario.duration_s > MAX_SERVICE_DURATION_S {
        return Err(Problem::unprocessable(format!(
            "duration_s = {} s exceeds the service's limit of {MAX_SERVICE_DURATION_S} s (run longer records with the CLI)",
            scenario.duration_s
        ))
        .field("duration_s"));
    }
    // Geometry, crack, operating point and run settings, checked off the async threads.
    let checked = scenario.clone();
    tokio::task::spawn_blocking(move || validate(&checked))
        .await
        .map_err(Problem::internal)?
        .map_err(|e| scenario_refused(&req, &e))?;
    if let Some(a) = &req.asset {
        check_asset(a)?;
    }
    let measured_at = match &req.measured_at {
        Some(s) => {
            Some(parse_rfc3339(s).map_err(|e| Problem::unprocessable(e).field("measured_at"))?)
        }
        None => None,
    };
    admit(&state, req.asset.as_deref(), 0).await?;
    let job_id = uuid::Uuid::now_v7().to_string();
    let series = state.data.simulations().join(format!("{job_id}.csv"));
    let planet = faulty_planet(&scenario);
    let record_id = req.asset.as_ref().map(|_| uuid::Uuid::now_v7().to_string());
    let label = req
        .label
        .clone()
        .unwrap_or_else(|| format!("simulation {}", scenario.name));
    let input = SimulateInput {
        options: analysis_options(&scenario, report_signals(scenario.gear.n_planets)),
        scenario,
        upload_path: series.to_string_lossy().into_owned(),
        file_label: label.clone(),
        record_id: record_id.clone(),
        asset: req.asset.clone(),
    };
    let input_json = serde_json::to_value(&input).map_err(Problem::internal)?;
    let fingerprint = hex(&Sha256::digest(
        format!(
            "{}|{:?}|{:?}|{}|{:?}|{}",
            serde_json::to_string(&input.scenario).unwrap_or_default(),
            req.asset,
            req.measured_at,
            req.baseline,
            req.label,
            req.priority
        )
        .as_bytes(),
    ));
    let key = idempotency_key(&headers, "POST /v1/simulations", fingerprint)?;
    let job = NewJob {
        id: job_id,
        kind: JobKind::Simulate.name().into(),
        priority: req.priority,
        asset: req.asset.clone(),
        input: input_json,
        max_attempts: 3,
        lane: JobKind::Simulate.lane().name(),
    };
    let record = match (&req.asset, &record_id) {
        (Some(asset), Some(id)) => Some(NewRecord {
            id: id.clone(),
            asset: asset.clone(),
            measured_at: measured_at.unwrap_or_else(crate::store::now_ms),
            label: Some(label),
            baseline: req.baseline,
            upload_path: input.upload_path.clone(),
            upload_bytes: 0,
            encoder_path: None,
        }),
        _ => None,
    };
    match state.store.submit(&job, record.as_ref(), key.as_ref()).await? {
        SubmitOutcome::Created(row) => {
            state.notify.notify_waiters();
            let mut body = ListedJob::of(&row).with_simulation(Some(planet));
            if let Some(id) = record_id {
                body = body.with_record(Some(id));
            }
            Ok(submitted(&row.id, body, false))
        }
        SubmitOutcome::Replayed(row) => {
            let first = serde_json::from_str::<SimulateInput>(&row.input).ok();
            let mut body = ListedJob::of(&row)
                .with_simulation(first.as_ref().map(|f| faulty_planet(&f.scenario)));
            if let Some(id) = first.and_then(|f| f.record_id) {
                body = body.with_record(Some(id));
            }
            Ok(submitted(&row.id, body, true))
        }
        SubmitOutcome::KeyConflict => Err(Problem::unprocessable(
            "this Idempotency-Key was already used with a different request; use a new key for a new simulation",
        )),
    }
}

/// The input of simulation job `id` once it has succeeded (its series then exists): 404 for
/// no such simulation job, 409 for one that has not succeeded.
pub async fn succeeded_simulation(state: &AppState, id: &str) -> Result<SimulateInput, Problem> {
    let job = state
        .store
        .get_job(id)
        .await?
        .filter(|j| j.kind == JobKind::Simulate.name())
        .ok_or_else(|| Problem::not_found(format!("no simulation job {id}")))?;
    if job.state != JobState::Succeeded {
        return Err(Problem::conflict(format!(
            "simulation {id} is {}; its series exists once it has succeeded",
            job.state.as_str()
        )));
    }
    serde_json::from_str(&job.input).map_err(Problem::internal)
}

/// `GET /v1/simulations/{id}/series`: the simulated time series (CSV), streamed.
pub async fn series(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let input = succeeded_simulation(&state, &id).await?;
    let copy = series_copy(&state, &id, &input.upload_path).await?;
    // Open before the copy goes: the open file outlives a scratch copy's removal.
    let file = tokio::fs::File::open(copy.path())
        .await
        .map_err(|e| Problem::internal(format!("{}: {e}", copy.path().display())))?;
    drop(copy);
    let stream = tokio_util_stream(file);
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8"),
            (
                header::CONTENT_DISPOSITION,
                "attachment; filename=\"simulation.csv\"",
            ),
        ],
        Body::from_stream(stream),
    )
        .into_response())
}

/// The series of a simulation, readable here for as long as the copy lives.
pub async fn series_copy(state: &AppState, id: &str, stored: &str) -> Result<LocalCopy, Problem> {
    match shared::local_copy(&state.store, &state.data, stored).await {
        Ok(c) => Ok(c),
        Err(SharedError::Missing(_)) => Err(Problem::not_found(format!(
            "the series of simulation {id} is gone (deleted with its record)"
        ))),
        Err(SharedError::Store(e)) => Err(e.into()),
        Err(e) => Err(Problem::internal(e)),
    }
}

/// A file as a stream of byte chunks.
fn tokio_util_stream(
    file: tokio::fs::File,
) -> impl futures_util::Stream<Item = Result<Vec<u8>, std::io::Error>> {
    use tokio::io::AsyncReadExt;
    futures_util::stream::unfold(Some(file), |state| async move {
        let mut file = state?;
        let mut buf = vec![0u8; 1 << 16];
        match file.read(&mut buf).await {
            Ok(0) => None,
            Ok(n) => {
                buf.truncate(n);
                Some((Ok(buf), Some(file)))
            }
            Err(e) => Some((Err(e), None)),
        }
    })
}
