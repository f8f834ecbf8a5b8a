//! Records of an asset: upload (raw CSV body or multipart), list, read, mark baseline,
//! delete, spectra as JSON or CSV.

use std::path::PathBuf;

use axum::extract::{FromRequest, Multipart, Path, Query, RawQuery, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

use crate::analysis::{AnalysisError, AnalysisOptions, AngleSource};
use crate::ingest::{read_header, read_header_from, ReadOptions};
use crate::jobs::analyze::AnalyzeInput;
use crate::jobs::JobKind;
use crate::store::{now_ms, NewJob, NewRecord, RecordRow, SubmitOutcome};

use super::idempotency::idempotency_key;
use super::jobs::{job_json, submitted};
use super::problem::Problem;
use super::query_options::{apply_meta, parse_query, UploadMeta};
use super::time_format::rfc3339;
use super::upload::{hex, store_stream, write_durably, SMALL_BODY};
use super::{check_asset, AppState};

/// The name of an upload without a `label` in reports and messages.
const DEFAULT_LABEL: &str = "upload.csv";

/// Files removed unless the upload is accepted.
struct Cleanup(Vec<PathBuf>);

impl Cleanup {
    fn disarm(&mut self) {
        self.0.clear();
    }
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        for p in &self.0 {
            let _ = std::fs::remove_file(p);
        }
    }
}

fn options_problem(e: AnalysisError) -> Problem {
    match e {
        AnalysisError::Options { field, message } => {
            Problem::unprocessable(format!("{field}: {message}")).field(field)
        }
        other => Problem::unprocessable(other.to_string()),
    }
}

fn is_multipart(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("multipart/form-data"))
}

fn is_csv(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
        .is_some_and(|v| matches!(v.as_str(), "text/csv" | "application/csv" | "text/plain"))
}

/// Checks that the CSV header (read from `csv`) and the encoder file's header have the
/// selected columns (blocking I/O).
fn check_headers(
    csv: impl std::io::Read,
    label: &str,
    options: &AnalysisOptions,
    source: &AngleSource,
) -> Result<(), Problem> {
    let read = ReadOptions {
        delimiter: options.delimiter as u8,
        ..ReadOptions::default()
    };
    let mut select: Vec<&str> = options.signal.iter().map(String::as_str).collect();
    if let Some(t) = &options.time {
        select.push(t);
    }
    if let AngleSource::Column { column, .. } = source {
        select.push(column);
    }
    read_header_from(csv, label, &select, &read)
        .map_err(|e| Problem::unprocessable(e.to_string()))?;
    if let AngleSource::File {
        path, column, time, ..
    } = source
    {
        let mut select = vec![column.as_str()];
        if let Some(t) = time {
            select.push(t);
        }
        read_header(std::path::Path::new(path), "encoder", &select, &read)
            .map_err(|e| Problem::unprocessable(e.to_string()))?;
    }
    Ok(())
}

/// `POST /v1/assets/{asset}/records`: stores the CSV, validates header and options, queues
/// the analysis and answers 202 with the job.
///
/// A refused upload may leave part of the body unread, so its error response carries
/// `Connection: close`: the server drops the connection after answering, and a client that
/// reused it for its next request would see that request cut off.
pub async fn upload(
    state: State<AppState>,
    asset: Path<String>,
    query: RawQuery,
    headers: HeaderMap,
    request: Request,
) -> Response {
    match upload_checked(state, asset, query, headers, request).await {
        Ok(resp) => resp,
        Err(problem) => {
            let mut resp = problem.into_response();
            resp.headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
            resp
        }
    }
}

async fn upload_checked(
    State(state): State<AppState>,
    Path(asset): Path<String>,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    request: Request,
) -> Result<Response, Problem> {
    check_asset(&asset)?;
    let query = query.unwrap_or_default();
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|len| len > state.body_limit) {
        return Err(Problem::too_large(state.body_limit));
    }
    let record_id = uuid::Uuid::now_v7().to_string();
    let job_id = uuid::Uuid::now_v7().to_string();
    let uploads = state.data_dir.join("uploads");
    tokio::fs::create_dir_all(&uploads)
        .await
        .map_err(Problem::internal)?;
    let csv_path = uploads.join(format!("{record_id}.csv"));
    let encoder_path = uploads.join(format!("{record_id}.encoder.csv"));
    let mut cleanup = Cleanup(vec![csv_path.clone(), encoder_path.clone()]);
    let mut hasher = Sha256::new();
    let mut header_checked = false;
    let (mut options, meta, bytes, has_encoder) = if is_csv(&headers) {
        let (options, meta) = parse_query(&query)?;
        // Fail fast: the options are complete before the body is read.
        let source = options.validate().map_err(options_problem)?;
        let bytes = if declared.is_some_and(|len| len <= SMALL_BODY) {
            // A small body: read it whole (bounded) and write the file in one blocking call
            // instead of one hand-off per file operation.
            let body = axum::body::to_bytes(request.into_body(), SMALL_BODY as usize)
                .await
                .map_err(|e| {
                    Problem::bad_request(format!("the request body could not be read: {e}"))
                })?;
            hasher.update(&body);
            let len = body.len() as u64;
            let dest = csv_path.clone();
            let label = meta
                .label
                .clone()
                .unwrap_or_else(|| DEFAULT_LABEL.to_string());
            let (o, src) = (options.clone(), source.clone());
            // Header check from memory and the durable write, in one blocking call.
            tokio::task::spawn_blocking(move || {
                check_headers(&body[..], &label, &o, &src)?;
                write_durably(&dest, &body).map_err(Problem::internal)
            })
            .await
            .map_err(Problem::internal)??;
            header_checked = true;
            len
        } else {
            let stream = request.into_body().into_data_stream();
            store_stream(stream, &csv_path, state.body_limit, 0, &mut hasher).await?
        };
        (options, meta, bytes, false)
    } else if is_multipart(&headers) {
        let mut meta = UploadMeta::default();
        let mut options: Option<AnalysisOptions> = None;
        let mut bytes = 0u64;
        let mut has_file = false;
        let mut has_encoder = false;
        let mut multipart = Multipart::from_request(request, &state)
            .await
            .map_err(|e| Problem::bad_request(format!("malformed multipart body: {e}")))?;
        while let Some(field) = multipart
            .next_field()
            .await
            .map_err(|e| Problem::bad_request(format!("malformed multipart body: {e}")))?
        {
            let name = field.name().unwrap_or("").to_string();
            match name.as_str() {
                "file" => {
                    bytes += store_stream(field, &csv_path, state.body_limit, bytes, &mut hasher)
                        .await?;
                    has_file = true;
                }
                "encoder" => {
                    bytes +=
                        store_stream(field, &encoder_path, state.body_limit, bytes, &mut hasher)
                            .await?;
                    has_encoder = true;
                }
                "options" => {
                    let text = field
                        .text()
                        .await
                        .map_err(|e| Problem::bad_request(format!("options part: {e}")))?;
                    hasher.update(text.as_bytes());
                    let parsed: AnalysisOptions = serde_json::from_str(&text).map_err(|e| {
                        Problem::bad_request(format!(
                            "options part is not valid analysis options JSON: {e}"
                        ))
                        .field("options")
                    })?;
                    options = Some(parsed);
                }
                other => {
                    let text = field
                        .text()
                        .await
                        .map_err(|e| Problem::bad_request(format!("part {other:?}: {e}")))?;
                    if !apply_meta(&mut meta, other, &text)? {
                        return Err(Problem::bad_request(format!(
                            "unknown multipart part {other:?}: expected file, encoder, options, measured_at, baseline, label or priority"
                        )));
                    }
                }
            }
        }
        if !has_file {
            return Err(
                Problem::bad_request("the multipart body has no `file` part with the CSV")
                    .field("file"),
            );
        }
        let options = match options {
            Some(o) => {
                if o.encoder_file.is_some() {
                    return Err(Problem::bad_request("encoder_file is set by the server: send the encoder CSV as the `encoder` part").field("encoder_file"));
                }
                for (k, v) in
                    serde_urlencoded::from_str::<Vec<(String, String)>>(&query).unwrap_or_default()
                {
                    if !apply_meta(&mut meta, &k, &v)? {
                        return Err(Problem::bad_request(format!("with multipart, analysis options go in the `options` part, not the query ({k:?})")));
                    }
                }
                o
            }
            None => {
                // Options from the query; meta parameters from the parts win over the query's.
                let (o, m) = parse_query(&query)?;
                meta = UploadMeta {
                    measured_at: meta.measured_at.or(m.measured_at),
                    baseline: meta.baseline || m.baseline,
                    label: meta.label.or(m.label),
                    priority: if meta.priority != 0 {
                        meta.priority
                    } else {
                        m.priority
                    },
                };
                o
            }
        };
        (options, meta, bytes, has_encoder)
    } else {
        return Err(Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "Unsupported media type",
            "send the CSV as Content-Type: text/csv (options in the query) or as multipart/form-data (parts file, options, encoder)",
        ));
    };
    if has_encoder {
        options.encoder_file = Some(encoder_path.to_string_lossy().into_owned());
    } else if options.encoder_file.is_some() {
        return Err(
            Problem::bad_request("encoder_file needs an `encoder` part").field("encoder_file")
        );
    }
    let source = options.validate().map_err(options_problem)?;
    let label = meta
        .label
        .clone()
        .unwrap_or_else(|| DEFAULT_LABEL.to_string());

    // Check the header(s) now, so a wrong column name is a 422 before the job is queued.
    if !header_checked {
        let (csv_path, label, options, source) = (
            csv_path.clone(),
            label.clone(),
            options.clone(),
            source.clone(),
        );
        tokio::task::spawn_blocking(move || {
            let file = std::fs::File::open(&csv_path).map_err(Problem::internal)?;
            check_headers(file, &label, &options, &source)
        })
        .await
        .map_err(Problem::internal)??;
    }

    let measured_at = meta.measured_at.unwrap_or_else(now_ms);
    let mut canonical = serde_json::to_vec(&options).map_err(Problem::internal)?;
    // The fingerprint covers what the client sent (not the server's default time).
    canonical.extend_from_slice(
        format!(
            "|{:?}|{}|{:?}|{}",
            meta.measured_at, meta.baseline, meta.label, meta.priority
        )
        .as_bytes(),
    );
    hasher.update(&canonical);
    let fingerprint = hex(&hasher.finalize());
    let key = idempotency_key(
        &headers,
        &format!("POST /v1/assets/{asset}/records"),
        fingerprint,
    )?;
    let input = AnalyzeInput {
        record_id: record_id.clone(),
        asset: asset.clone(),
        upload_path: csv_path.to_string_lossy().into_owned(),
        file_label: label.clone(),
        options,
    };
    let job = NewJob {
        id: job_id,
        kind: JobKind::Analyze.name().into(),
        priority: meta.priority,
        asset: Some(asset.clone()),
        input: serde_json::to_value(&input).map_err(Problem::internal)?,
        max_attempts: 3,
    };
    let record = NewRecord {
        id: record_id.clone(),
        asset: asset.clone(),
        measured_at,
        label: meta.label.clone(),
        baseline: meta.baseline,
        upload_path: input.upload_path.clone(),
        upload_bytes: bytes as i64,
        encoder_path: has_encoder.then(|| encoder_path.to_string_lossy().into_owned()),
    };
    match state.store.submit(&job, Some(&record), key.as_ref()).await? {
        SubmitOutcome::Created(row) => {
            cleanup.disarm();
            state.notify.notify_waiters();
            let mut body = job_json(&row);
            body["record_id"] = json!(record_id);
            Ok(submitted(&row.id, body, false))
        }
        SubmitOutcome::Replayed(row) => {
            let mut body = job_json(&row);
            if let Ok(v) = serde_json::from_str::<Value>(&row.input) {
                body["record_id"] = v["record_id"].clone();
            }
            Ok(submitted(&row.id, body, true))
        }
        SubmitOutcome::KeyConflict => Err(Problem::unprocessable(
            "this Idempotency-Key was already used with a different request; use a new key for a new upload",
        )),
    }
}

fn record_json(r: &RecordRow, full: bool) -> Value {
    let channels: Vec<Value> = r
        .channels
        .iter()
        .map(|c| {
            let mut v = json!({ "channel": c.channel, "indicators": c.indicators });
            if full {
                v["report"] = c.report.clone();
            }
            v
        })
        .collect();
    json!({
        "id": r.id,
        "asset": r.asset,
        "measured_at": rfc3339(r.measured_at),
        "label": r.label,
        "baseline": r.baseline,
        "upload_bytes": r.upload_bytes,
        "created_at": rfc3339(r.created_at),
        "job": { "id": r.job_id, "state": r.job_state, "href": format!("/v1/jobs/{}", r.job_id) },
        "indicators": r.channels.first().map(|c| c.indicators.clone()),
        "channels": channels,
        "links": {
            "self": format!("/v1/assets/{}/records/{}", r.asset, r.id),
            "spectra": format!("/v1/assets/{}/records/{}/spectra", r.asset, r.id),
        }
    })
}

/// Paging parameters.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Page {
    /// Opaque cursor from `next_cursor`.
    pub cursor: Option<String>,
    /// Page size (1..=500, default 100).
    pub limit: Option<i64>,
}

/// `GET /v1/assets/{asset}/records`: in measurement order.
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
    if !(1..=500).contains(&limit) {
        return Err(Problem::bad_request("limit must be 1 to 500").field("limit"));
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
    let rows = state.store.list_records(&asset, after, limit + 1).await?;
    let more = rows.len() as i64 > limit;
    let rows = &rows[..rows.len().min(limit as usize)];
    let next = more
        .then(|| rows.last().map(|r| format!("{}_{}", r.measured_at, r.id)))
        .flatten();
    let body = json!({
        "asset": asset,
        "records": rows.iter().map(|r| record_json(r, false)).collect::<Vec<_>>(),
        "next_cursor": next,
    });
    let mut resp = Json(body).into_response();
    if let Some(n) = &next {
        if let Ok(v) = header::HeaderValue::from_str(&format!(
            "</v1/assets/{asset}/records?cursor={n}&limit={limit}>; rel=\"next\""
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
async fn load_record(state: &AppState, asset: &str, id: &str) -> Result<RecordRow, Problem> {
    state
        .store
        .get_record(asset, id)
        .await?
        .ok_or_else(|| no_record(asset, id))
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
    body: Result<Json<BaselinePatch>, axum::extract::rejection::JsonRejection>,
) -> Result<Response, Problem> {
    let Json(patch) = body.map_err(|e| {
        Problem::bad_request(format!(
            "expected {{\"baseline\": true|false}}: {}",
            e.body_text()
        ))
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
    for f in files {
        let _ = tokio::fs::remove_file(f).await;
    }
    Ok(StatusCode::NO_CONTENT.into_response())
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
    if r.channels.is_empty() {
        return Err(Problem::conflict(format!(
            "the record's analysis has not succeeded (job {} is {})",
            r.job_id, r.job_state
        )));
    }
    let channel = match &q.channel {
        Some(c) => r.channels.iter().find(|x| &x.channel == c).ok_or_else(|| {
            Problem::not_found(format!("the record has no channel {c:?}")).field("channel")
        })?,
        None => &r.channels[0],
    };
    let path = channel
        .spectra_path
        .as_ref()
        .ok_or_else(|| Problem::not_found("no spectra were stored for this record"))?;
    let text = tokio::fs::read(path).await.map_err(Problem::internal)?;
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
