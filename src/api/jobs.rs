//! Jobs: list (filters, cursor), read, cancel, result; and the test-only submission route.

use axum::extract::{Path, Query, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::jobs::{JobKind, Lane};
use crate::store::{CancelOutcome, JobFilter, JobRow, JobState, NewJob, SubmitOutcome};

use super::idempotency::idempotency_key;
use super::json_body::JsonBody;
use super::problem::Problem;
use super::query_options::check_priority;
use super::state::AppState;
use super::time_format::rfc3339;
use super::upload::hex;

/// The job resource, serialized straight from the row (the hottest response: clients poll
/// it).
#[derive(Serialize)]
pub struct JobView<'a> {
    id: &'a str,
    kind: &'a str,
    lane: &'a str,
    state: &'static str,
    priority: i64,
    asset: Option<&'a str>,
    /// The campaign job of a scenario job.
    parent_id: Option<&'a str>,
    attempts: i64,
    max_attempts: i64,
    cancel_requested: bool,
    progress: ProgressView<'a>,
    error: Value,
    created_at: String,
    started_at: Option<String>,
    finished_at: Option<String>,
    run_at: String,
    links: JobLinks,
}

#[derive(Serialize)]
struct ProgressView<'a> {
    fraction: f64,
    message: Option<&'a str>,
}

#[derive(Serialize)]
struct JobLinks {
    #[serde(rename = "self")]
    this: String,
    cancel: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    result: Option<String>,
}

impl<'a> JobView<'a> {
    /// The view of a row.
    pub fn of(j: &'a JobRow) -> JobView<'a> {
        JobView {
            id: &j.id,
            kind: &j.kind,
            lane: &j.lane,
            state: j.state.as_str(),
            priority: j.priority,
            asset: j.asset.as_deref(),
            parent_id: j.parent_id.as_deref(),
            attempts: j.attempts,
            max_attempts: j.max_attempts,
            cancel_requested: j.cancel_requested,
            progress: ProgressView {
                fraction: j.progress,
                message: j.progress_message.as_deref(),
            },
            error: j
                .error
                .as_deref()
                .and_then(|e| serde_json::from_str(e).ok())
                .unwrap_or(Value::Null),
            created_at: rfc3339(j.created_at),
            started_at: j.started_at.map(rfc3339),
            finished_at: j.finished_at.map(rfc3339),
            run_at: rfc3339(j.run_at),
            links: JobLinks {
                this: format!("/v1/jobs/{}", j.id),
                cancel: format!("/v1/jobs/{}/cancel", j.id),
                result: (j.state == JobState::Succeeded)
                    .then(|| format!("/v1/jobs/{}/result", j.id)),
            },
        }
    }
}

/// The job resource as the listing, the cancel and the 202 of a submission write it: the
/// fields of [`JobView`] with their keys (and the keys of `links`) in alphabetical order,
/// as these bodies have always been written (they were built as `serde_json` maps, which
/// sort their keys), and the fields a submission adds to it.
#[derive(Serialize)]
pub struct ListedJob<'a> {
    asset: Option<&'a str>,
    attempts: i64,
    cancel_requested: bool,
    created_at: String,
    error: Value,
    /// `POST /v1/simulations`: the faulty planet (1-based), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    faulty_planet: Option<usize>,
    finished_at: Option<String>,
    id: &'a str,
    kind: &'a str,
    lane: &'a str,
    links: ListedLinks,
    max_attempts: i64,
    parent_id: Option<&'a str>,
    priority: i64,
    progress: ProgressView<'a>,
    /// Uploads and simulations with an asset: the record the job fills (`Some(None)` is a
    /// stored input without one, written as `null`).
    #[serde(skip_serializing_if = "Option::is_none")]
    record_id: Option<Option<String>>,
    run_at: String,
    /// `POST /v1/simulations`: where the simulated series is served.
    #[serde(skip_serializing_if = "Option::is_none")]
    series_url: Option<String>,
    started_at: Option<String>,
    state: &'static str,
}

/// The links of a [`ListedJob`], keys in alphabetical order.
#[derive(Serialize)]
struct ListedLinks {
    cancel: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    result: Option<String>,
    #[serde(rename = "self")]
    this: String,
}

impl<'a> ListedJob<'a> {
    /// The listed view of a row, with nothing added.
    pub fn of(j: &'a JobRow) -> ListedJob<'a> {
        let v = JobView::of(j);
        ListedJob {
            asset: v.asset,
            attempts: v.attempts,
            cancel_requested: v.cancel_requested,
            created_at: v.created_at,
            error: v.error,
            faulty_planet: None,
            finished_at: v.finished_at,
            id: v.id,
            kind: v.kind,
            lane: v.lane,
            links: ListedLinks {
                cancel: v.links.cancel,
                result: v.links.result,
                this: v.links.this,
            },
            max_attempts: v.max_attempts,
            parent_id: v.parent_id,
            priority: v.priority,
            progress: v.progress,
            record_id: None,
            run_at: v.run_at,
            series_url: None,
            started_at: v.started_at,
            state: v.state,
        }
    }

    /// Adds the record the job fills.
    pub fn with_record(mut self, record_id: Option<String>) -> ListedJob<'a> {
        self.record_id = Some(record_id);
        self
    }

    /// Adds a simulation's series link and faulty planet.
    pub fn with_simulation(mut self, faulty_planet: Option<usize>) -> ListedJob<'a> {
        self.series_url = Some(format!("/v1/simulations/{}/series", self.id));
        self.faulty_planet = faulty_planet;
        self
    }
}

/// 202 Accepted with Location and the job.
pub fn submitted(id: &str, body: ListedJob<'_>, replayed: bool) -> Response {
    let mut resp = (StatusCode::ACCEPTED, Json(body)).into_response();
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/jobs/{id}")) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    if replayed {
        resp.headers_mut()
            .insert("idempotent-replayed", HeaderValue::from_static("true"));
    }
    resp
}

/// The answer to the submission of a job that carries no record: 202 with the job (the workers
/// woken when it is new, `Idempotent-Replayed` when it is the key's first job), or 422 when
/// the Idempotency-Key was used with another request (`hint` ends the detail).
pub fn answer_submission(
    state: &AppState,
    outcome: SubmitOutcome,
    hint: &str,
) -> Result<Response, Problem> {
    match outcome {
        SubmitOutcome::Created(row) => {
            state.notify.notify_waiters();
            Ok(submitted(&row.id, ListedJob::of(&row), false))
        }
        SubmitOutcome::Replayed(row) => Ok(submitted(&row.id, ListedJob::of(&row), true)),
        SubmitOutcome::KeyConflict => Err(Problem::unprocessable(format!(
            "this Idempotency-Key was already used with a different request{hint}"
        ))),
    }
}

/// The body of `GET /v1/jobs`: a page of jobs, newest first, and the cursor of the next
/// page (null on the last).
#[derive(Serialize)]
struct JobPage<'a> {
    jobs: Vec<ListedJob<'a>>,
    next_cursor: Option<String>,
}

/// Filters and paging of the job list.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    /// State filter.
    pub state: Option<String>,
    /// Kind filter.
    pub kind: Option<String>,
    /// Asset filter.
    pub asset: Option<String>,
    /// Only the children of this job (a campaign's scenario jobs).
    pub parent: Option<String>,
    /// Cursor (`next_cursor` of the previous page).
    pub cursor: Option<String>,
    /// Page size 1..=500 (default 50).
    pub limit: Option<i64>,
}

/// `GET /v1/jobs`: newest first.
pub async fn list(
    State(state): State<AppState>,
    q: Result<Query<ListQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    let st = match &q.state {
        None => None,
        Some(s) => Some(JobState::parse(s).ok_or_else(|| {
            Problem::bad_request(format!(
                "state must be queued, running, succeeded, failed or cancelled, got {s:?}"
            ))
            .field("state")
        })?),
    };
    let limit = q.limit.unwrap_or(50);
    if !(1..=500).contains(&limit) {
        return Err(Problem::bad_request("limit must be 1 to 500").field("limit"));
    }
    let filter = JobFilter {
        state: st,
        kind: q.kind.clone(),
        asset: q.asset.clone(),
        parent: q.parent.clone(),
    };
    let rows = state
        .store
        .list_jobs(&filter, q.cursor.as_deref(), limit + 1)
        .await?;
    let more = rows.len() as i64 > limit;
    let rows = &rows[..rows.len().min(limit as usize)];
    let next = more.then(|| rows.last().map(|r| r.id.clone())).flatten();
    let mut resp = Json(JobPage {
        jobs: rows.iter().map(ListedJob::of).collect(),
        next_cursor: next.clone(),
    })
    .into_response();
    if let Some(n) = &next {
        let mut link = format!("</v1/jobs?cursor={n}&limit={limit}");
        let filters = [
            ("state", &q.state),
            ("kind", &q.kind),
            ("asset", &q.asset),
            ("parent", &q.parent),
        ];
        for (k, v) in filters {
            if let Some(v) = v {
                link.push_str(&format!(
                    "&{k}={}",
                    serde_urlencoded::to_string([("", v)])
                        .unwrap_or_default()
                        .trim_start_matches('=')
                ));
            }
        }
        link.push_str(">; rel=\"next\"");
        if let Ok(v) = HeaderValue::from_str(&link) {
            resp.headers_mut().insert(header::LINK, v);
        }
    }
    Ok(resp)
}

/// The job, or 404.
async fn load(state: &AppState, id: &str) -> Result<JobRow, Problem> {
    state
        .store
        .get_job(id)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no job {id}")))
}

/// `GET /v1/jobs/{id}`.
pub async fn get_one(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let j = load(&state, &id).await?;
    Ok(Json(JobView::of(&j)).into_response())
}

/// `POST /v1/jobs/{id}/cancel`: a queued job is cancelled at once (200); a running one is
/// asked to stop (202) and ends `cancelled` when its worker notices; a finished one is 409.
pub async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    match state.store.request_cancel(&id).await? {
        CancelOutcome::Cancelled(j) => Ok(Json(ListedJob::of(&j)).into_response()),
        CancelOutcome::Requested(j) => {
            Ok((StatusCode::ACCEPTED, Json(ListedJob::of(&j))).into_response())
        }
        CancelOutcome::AlreadyFinished(j) => Err(Problem::conflict(format!(
            "job {id} has already finished ({})",
            j.state.as_str()
        ))),
        CancelOutcome::NotFound => Err(Problem::not_found(format!("no job {id}"))),
    }
}

/// `GET /v1/jobs/{id}/result`.
pub async fn result(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let j = load(&state, &id).await?;
    match j.state {
        JobState::Succeeded => {
            let r = state.store.job_result(&id).await?.ok_or_else(|| {
                Problem::new(
                    StatusCode::GONE,
                    "Gone",
                    format!(
                        "job {id} succeeded, but its record was deleted, and its result with it"
                    ),
                )
            })?;
            Ok((
                [
                    (header::CONTENT_TYPE, "application/json"),
                    (header::CACHE_CONTROL, "max-age=31536000, immutable"),
                ],
                r,
            )
                .into_response())
        }
        JobState::Failed => {
            let detail = j
                .error
                .as_deref()
                .and_then(|e| serde_json::from_str::<Value>(e).ok())
                .and_then(|e| e["detail"].as_str().map(str::to_string))
                .unwrap_or_else(|| "the job failed".into());
            Err(Problem::conflict(format!("job {id} failed: {detail}")))
        }
        other => Err(Problem::conflict(format!(
            "job {id} has no result: it is {}",
            other.as_str()
        ))),
    }
}

/// Body of `POST /v1/test-jobs`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestJob {
    /// `test-sleep` or `test-panic`.
    pub kind: String,
    /// Kind input, e.g. `{"seconds": 2}`.
    #[serde(default)]
    pub input: Value,
    /// Priority.
    #[serde(default)]
    pub priority: i64,
    /// Attempts before a transient failure is final (1 to 20).
    #[serde(default)]
    pub max_attempts: Option<i64>,
    /// Queue lane, `short` (default) or `long`, to test the long-worker limit.
    #[serde(default)]
    pub lane: Option<String>,
}

fn max_attempts(n: Option<i64>) -> Result<i64, Problem> {
    match n.unwrap_or(3) {
        n @ 1..=20 => Ok(n),
        n => Err(
            Problem::unprocessable(format!("max_attempts must be 1 to 20, got {n}"))
                .field("max_attempts"),
        ),
    }
}

/// `POST /v1/test-jobs`, routed only when the server runs with `MOTORGEAR_TEST_JOBS=1`
/// ([`crate::api::router`]).
pub async fn submit_test_job(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(t): JsonBody<TestJob>,
) -> Result<Response, Problem> {
    check_priority(t.priority)?;
    let kind = JobKind::parse(&t.kind)
        .filter(|k| matches!(k, JobKind::TestSleep | JobKind::TestPanic))
        .ok_or_else(|| {
            Problem::unprocessable(format!(
                "kind must be test-sleep or test-panic, got {:?}",
                t.kind
            ))
            .field("kind")
        })?;
    let lane = match t.lane.as_deref() {
        None | Some("short") => Lane::Short,
        Some("long") => Lane::Long,
        Some(other) => {
            return Err(Problem::unprocessable(format!(
                "lane must be short or long, got {other:?}"
            ))
            .field("lane"))
        }
    };
    let job = NewJob {
        id: uuid::Uuid::now_v7().to_string(),
        kind: kind.name().into(),
        priority: t.priority,
        asset: None,
        input: t.input.clone(),
        max_attempts: max_attempts(t.max_attempts)?,
        lane: lane.name(),
    };
    let fingerprint = hex(&Sha256::digest(
        format!("{}|{}|{}|{:?}", t.kind, t.input, t.priority, t.lane).as_bytes(),
    ));
    let key = idempotency_key(&headers, "POST /v1/test-jobs", fingerprint)?;
    let outcome = state.store.submit(&job, None, key.as_ref()).await?;
    answer_submission(&state, outcome, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(state: JobState, error: Option<&str>) -> JobRow {
        JobRow {
            id: "0190-job".into(),
            kind: "analyze".into(),
            lane: "short".into(),
            state,
            priority: -3,
            asset: Some("gb-1".into()),
            input: "{}".into(),
            attempts: 1,
            max_attempts: 3,
            run_at: 1_700_000_000_000,
            lease_owner: None,
            lease_until: None,
            cancel_requested: false,
            progress: 0.25,
            progress_message: Some("reading".into()),
            error: error.map(str::to_string),
            created_at: 1_700_000_000_000,
            started_at: Some(1_700_000_000_500),
            finished_at: None,
            updated_at: 1_700_000_000_500,
            parent_id: None,
        }
    }

    /// The listed job is the text the job's map gave (keys sorted, nested ones too), with
    /// the added fields in their sorted places.
    #[test]
    fn listed_job_is_the_sorted_map_of_the_view() {
        for j in [
            row(JobState::Running, None),
            row(JobState::Succeeded, Some(r#"{"title":"x","detail":"y"}"#)),
        ] {
            let map = |extra: &[(&str, Value)]| {
                let mut v = serde_json::to_value(JobView::of(&j)).unwrap();
                for (k, x) in extra {
                    v[*k] = x.clone();
                }
                serde_json::to_string(&v).unwrap()
            };
            let text = |b: ListedJob| serde_json::to_string(&b).unwrap();
            assert_eq!(text(ListedJob::of(&j)), map(&[]));
            assert_eq!(
                text(ListedJob::of(&j).with_record(Some("r1".into()))),
                map(&[("record_id", "r1".into())])
            );
            assert_eq!(
                text(ListedJob::of(&j).with_record(None)),
                map(&[("record_id", Value::Null)])
            );
            assert_eq!(
                text(
                    ListedJob::of(&j)
                        .with_simulation(Some(2))
                        .with_record(Some("r2".into()))
                ),
                map(&[
                    ("series_url", "/v1/simulations/0190-job/series".into()),
                    ("faulty_planet", 2.into()),
                    ("record_id", "r2".into()),
                ])
            );
        }
    }
}
