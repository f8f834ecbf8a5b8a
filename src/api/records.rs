//! Records of an asset: list, read, mark baseline, delete, spectra as JSON or CSV (the
//! upload is [`super::record_upload`]).

use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::data_dir::shared::{self, SharedError};
use crate::store::{ChannelRow, RecordOrder, RecordRow};

use super::asset_name::check_asset;
use super::json_body::JsonBody;
use super::problem::Problem;
use super::state::AppState;
use super::time_format::rfc3339;

/// A record as the API answers it, serialized straight from the stored row (no
/// intermediate `Value` tree: a page of 500 records is written without copying their
/// indicators). Fields in alphabetical order, the order `serde_json`'s maps give.
#[derive(Serialize)]
struct RecordJson<'a> {
    asset: &'a str,
    baseline: bool,
    channels: Vec<ChannelJson<'a>>,
    created_at: String,
    id: &'a str,
    /// The first channel's.
    indicators: Option<&'a Value>,
    job: JobLink<'a>,
    label: Option<&'a str>,
    links: RecordLinks,
    measured_at: String,
    upload_bytes: i64,
    upload_purged_at: Option<String>,
}

#[derive(Serialize)]
struct ChannelJson<'a> {
    channel: &'a str,
    indicators: &'a Value,
    /// The CLI-format record object (a single record's answer only).
    #[serde(skip_serializing_if = "Option::is_none")]
    report: Option<&'a Value>,
}

#[derive(Serialize)]
struct JobLink<'a> {
    href: String,
    id: &'a str,
    state: &'a str,
}

#[derive(Serialize)]
struct RecordLinks {
    #[serde(rename = "self")]
    this: String,
    spectra: String,
}

fn record_json(r: &RecordRow, full: bool) -> RecordJson<'_> {
    RecordJson {
        asset: &r.asset,
        baseline: r.baseline,
        channels: r
            .channels
            .iter()
            .map(|c| ChannelJson {
                channel: &c.channel,
                indicators: &c.indicators,
                report: full.then_some(&c.report),
            })
            .collect(),
        created_at: rfc3339(r.created_at),
        id: &r.id,
        indicators: r.channels.first().map(|c| &c.indicators),
        job: JobLink {
            href: format!("/v1/jobs/{}", r.job_id),
            id: &r.job_id,
            state: &r.job_state,
        },
        label: r.label.as_deref(),
        links: RecordLinks {
            this: format!("/v1/assets/{}/records/{}", r.asset, r.id),
            spectra: format!("/v1/assets/{}/records/{}/spectra", r.asset, r.id),
        },
        measured_at: rfc3339(r.measured_at),
        upload_bytes: r.upload_bytes,
        upload_purged_at: r.upload_purged_at.map(rfc3339),
    }
}

/// A page of records (fields in alphabetical order, as above).
#[derive(Serialize)]
struct RecordPage<'a> {
    asset: &'a str,
    next_cursor: Option<String>,
    records: Vec<RecordJson<'a>>,
}

/// Paging parameters.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Page {
    /// Opaque cursor from `next_cursor`.
    pub cursor: Option<String>,
    /// Page size (1..=1000, default 100).
    pub limit: Option<i64>,
    /// `asc` (oldest first, the default) or `desc` (newest first).
    pub order: Option<ListOrder>,
}

/// The `order` of a records listing.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ListOrder {
    /// Oldest first.
    Asc,
    /// Newest first.
    Desc,
}

/// `GET /v1/assets/{asset}/records`: in measurement order, or newest first with
/// `order=desc` (the cursor then continues towards older records).
pub async fn list(
    State(state): State<AppState>,
    Path(asset): Path<String>,
    page: Result<Query<Page>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(page) = page.map_err(|e| Problem::bad_request(e.body_text()))?;
    check_asset(&asset)?;
    if !state.store.asset_exists(&asset).await? {
        return Err(Problem::not_found(format!("no asset {asset:?}")));
    }
    let limit = page.limit.unwrap_or(100);
    if !(1..=1000).contains(&limit) {
        return Err(Problem::bad_request("limit must be 1 to 1000").field("limit"));
    }
    let after = match &page.cursor {
        None => None,
        Some(c) => {
            let (t, id) = c
                .split_once('_')
                .and_then(|(t, id)| t.parse::<i64>().ok().map(|t| (t, id.to_string())))
                .ok_or_else(|| Problem::bad_request("invalid cursor").field("cursor"))?;
            Some((t, id))
        }
    };
    let (order, order_q) = match page.order {
        None | Some(ListOrder::Asc) => (RecordOrder::Oldest, ""),
        Some(ListOrder::Desc) => (RecordOrder::Newest, "&order=desc"),
    };
    let rows = state
        .store
        .list_records(&asset, after, limit + 1, order)
        .await?;
    let more = rows.len() as i64 > limit;
    let rows = &rows[..rows.len().min(limit as usize)];
    let next = more
        .then(|| rows.last().map(|r| format!("{}_{}", r.measured_at, r.id)))
        .flatten();
    let mut resp = Json(RecordPage {
        asset: &asset,
        next_cursor: next.clone(),
        records: rows.iter().map(|r| record_json(r, false)).collect(),
    })
    .into_response();
    if let Some(n) = &next {
        if let Ok(v) = header::HeaderValue::from_str(&format!(
            "</v1/assets/{asset}/records?cursor={n}&limit={limit}{order_q}>; rel=\"next\""
        )) {
            resp.headers_mut().insert(header::LINK, v);
        }
    }
    Ok(resp)
}

fn no_record(asset: &str, id: &str) -> Problem {
    Problem::not_found(format!("no record {id} in asset {asset:?}"))
}

/// The record with its channels, or 404.
pub async fn load_record(state: &AppState, asset: &str, id: &str) -> Result<RecordRow, Problem> {
    state
        .store
        .get_record(asset, id)
        .await?
        .ok_or_else(|| no_record(asset, id))
}

/// A record's analysed channel (`channel`, or its first) and the file of its stored
/// spectra: 409 while the analysis has not succeeded, 404 for another channel.
pub fn spectra_of<'a>(
    r: &'a RecordRow,
    channel: Option<&str>,
) -> Result<(&'a ChannelRow, &'a str), Problem> {
    if r.channels.is_empty() {
        return Err(Problem::conflict(format!(
            "the record's analysis has not succeeded (job {} is {})",
            r.job_id, r.job_state
        )));
    }
    let found = match channel {
        Some(c) => r.channels.iter().find(|x| x.channel == c).ok_or_else(|| {
            Problem::not_found(format!("the record has no channel {c:?}")).field("channel")
        })?,
        None => &r.channels[0],
    };
    let path = found
        .spectra_path
        .as_deref()
        .ok_or_else(|| Problem::not_found("no spectra were stored for this record"))?;
    Ok((found, path))
}

/// `GET /v1/assets/{asset}/records/{id}`: with each channel's full record object.
pub async fn get_one(
    State(state): State<AppState>,
    Path((asset, id)): Path<(String, String)>,
) -> Result<Response, Problem> {
    let r = load_record(&state, &asset, &id).await?;
    Ok(Json(record_json(&r, true)).into_response())
}

/// Body of `PATCH /v1/assets/{asset}/records/{id}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselinePatch {
    /// New baseline flag.
    pub baseline: bool,
}

/// `PATCH /v1/assets/{asset}/records/{id}` with `{"baseline": bool}`.
pub async fn set_baseline(
    State(state): State<AppState>,
    Path((asset, id)): Path<(String, String)>,
    body: Result<JsonBody<BaselinePatch>, Problem>,
) -> Result<Response, Problem> {
    let JsonBody(patch) = body.map_err(|mut p| {
        p.detail = format!("expected {{\"baseline\": true|false}}: {}", p.detail);
        p
    })?;
    if !state
        .store
        .set_baseline(&asset, &id, patch.baseline)
        .await?
    {
        return Err(no_record(&asset, &id));
    }
    get_one(State(state), Path((asset, id))).await
}

/// `DELETE /v1/assets/{asset}/records/{id}`: removes the record, its files, and cancels its
/// analysis if still pending.
pub async fn delete(
    State(state): State<AppState>,
    Path((asset, id)): Path<(String, String)>,
) -> Result<Response, Problem> {
    let files = state
        .store
        .delete_record(&asset, &id)
        .await?
        .ok_or_else(|| no_record(&asset, &id))?;
    shared::remove(state.store.shared_files(), &files).await;
    Ok(StatusCode::NO_CONTENT.into_response())
}

/// The content of a stored file, wherever the process that wrote it kept it.
pub async fn read_shared(state: &AppState, stored: &str) -> Result<Vec<u8>, Problem> {
    match shared::read(&state.store, &state.data, stored).await {
        Ok(bytes) => Ok(bytes),
        Err(SharedError::Missing(f)) => Err(Problem::not_found(format!(
            "the stored file {f} is gone (deleted with its record?)"
        ))),
        Err(SharedError::Store(e)) => Err(e.into()),
        Err(e) => Err(Problem::internal(e)),
    }
}

/// Parameters of the spectra route.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectraQuery {
    /// Signal column (default: the record's first).
    pub channel: Option<String>,
    /// `json` (default) or `csv`.
    pub format: Option<String>,
    /// For CSV: `amplitude` (default), `psd` or `order`.
    pub spectrum: Option<String>,
}

/// `GET /v1/assets/{asset}/records/{id}/spectra`.
pub async fn spectra(
    State(state): State<AppState>,
    Path((asset, id)): Path<(String, String)>,
    q: Result<Query<SpectraQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    let r = load_record(&state, &asset, &id).await?;
    let (_, path) = spectra_of(&r, q.channel.as_deref())?;
    let text = read_shared(&state, path).await?;
    match q.format.as_deref().unwrap_or("json") {
        "json" => Ok(([(header::CONTENT_TYPE, "application/json")], text).into_response()),
        "csv" => {
            let v: Value = serde_json::from_slice(&text).map_err(Problem::internal)?;
            let which = q.spectrum.as_deref().unwrap_or("amplitude");
            let (axis, values, head) = match which {
                "amplitude" => ("frequency_hz", "amplitude", "frequency_hz,amplitude"),
                "psd" => ("frequency_hz", "psd_per_hz", "frequency_hz,psd_per_hz"),
                "order" => ("order", "amplitude", "order,amplitude"),
                other => {
                    return Err(Problem::bad_request(format!(
                        "spectrum must be amplitude, psd or order, got {other:?}"
                    ))
                    .field("spectrum"))
                }
            };
            let s = &v[which];
            if s.is_null() {
                return Err(Problem::not_found(format!(
                    "no {which} spectrum (the record has no sample rate)"
                )));
            }
            let (xs, ys) = (s[axis].as_array(), s[values].as_array());
            let mut out = String::from(head);
            out.push('\n');
            if let (Some(xs), Some(ys)) = (xs, ys) {
                for (x, y) in xs.iter().zip(ys) {
                    out.push_str(&format!("{},{}\n", x, y));
                }
            }
            Ok(([(header::CONTENT_TYPE, "text/csv")], out).into_response())
        }
        other => Err(
            Problem::bad_request(format!("format must be json or csv, got {other:?}"))
                .field("format"),
        ),
    }
}
