//! `POST /v1/assets/{asset}/records`: stores the CSV, validates header and options, queues
//! the analysis and answers 202 with the job.
//!
//! Before a byte of the body is read: the asset name, the declared length against the body
//! limit, the queue limits and the disk's free space ([`super::admission`]), the media type
//! (CSV as UTF-8 text, or a multipart form) and, for a raw CSV, the options. A body sent
//! with `Content-Encoding: gzip` or `deflate` is decompressed as it streams (the body limit
//! counts the decompressed bytes); other encodings are refused with 415.
//!
//! A refused upload may leave part of the body unread, so its error response carries
//! `Connection: close`: the server drops the connection after answering, and a client that
//! reused it for its next request would see that request cut off.

use std::path::PathBuf;

use axum::extract::{Path, RawQuery, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::analysis::{AnalysisError, AnalysisOptions, AngleSource};
use crate::data_dir::shared;
use crate::ingest::{read_header, read_header_from, ReadOptions};
use crate::jobs::analyze::AnalyzeInput;
use crate::jobs::JobKind;
use crate::store::{now_ms, NewJob, NewRecord, SubmitOutcome};

use super::admission::admit;
use super::asset_name::check_asset;
use super::idempotency::idempotency_key;
use super::jobs::{submitted, ListedJob};
use super::multipart_upload::{self, not_utf8, FormFiles};
use super::problem::Problem;
use super::query_options::{apply_meta, parse_query, UploadMeta};
use super::state::AppState;
use super::upload::{hex, store_stream, write_durably, Budget, SMALL_BODY};

/// The name of an upload without a `label` in reports and messages.
const DEFAULT_LABEL: &str = "upload.csv";

/// The files of an upload: removed unless the upload is accepted, and locked (in flight)
/// until then.
struct UploadFiles {
    csv: PathBuf,
    encoder: PathBuf,
    locks: Vec<std::fs::File>,
    keep: bool,
}

impl Drop for UploadFiles {
    fn drop(&mut self) {
        if !self.keep {
            let _ = std::fs::remove_file(&self.csv);
            let _ = std::fs::remove_file(&self.encoder);
        }
        // The locks go with the files (after the removal, so the sweep never sees them idle
        // while they are still wanted).
        self.locks.clear();
    }
}

/// Makes the upload's files readable by every process before the record that names them
/// is committed (files not local only; [`shared::publish`]); returns their stored paths.
async fn publish_upload(
    state: &AppState,
    files: &UploadFiles,
    has_encoder: bool,
) -> Result<Vec<String>, Problem> {
    let mut paths = vec![&files.csv];
    if has_encoder {
        paths.push(&files.encoder);
    }
    let shared = state.store.shared_files();
    for p in &paths {
        shared::publish(shared, p).await?;
    }
    Ok(paths
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect())
}

/// What was received.
struct Received {
    options: AnalysisOptions,
    meta: UploadMeta,
    bytes: u64,
    has_encoder: bool,
    header_checked: bool,
}

fn options_problem(e: AnalysisError) -> Problem {
    match e {
        AnalysisError::Options { field, message } => {
            Problem::unprocessable(format!("{field}: {message}")).field(field)
        }
        other => Problem::unprocessable(other.to_string()),
    }
}

/// How the body comes.
enum Form {
    Csv,
    Multipart(String),
}

fn body_form(headers: &HeaderMap) -> Result<Form, Problem> {
    let unsupported = || {
        Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "Unsupported media type",
            "send the CSV as Content-Type: text/csv (options in the query) or as multipart/form-data (parts file, options, encoder)",
        )
    };
    let ct = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .ok_or_else(unsupported)?;
    let m: mime::Mime = ct.parse().map_err(|_| unsupported())?;
    match (m.type_(), m.subtype().as_str()) {
        (mime::MULTIPART, "form-data") => Ok(Form::Multipart(ct.to_string())),
        (mime::TEXT, "csv" | "plain") | (mime::APPLICATION, "csv") => {
            if let Some(c) = m.get_param(mime::CHARSET) {
                let c = c.as_str().to_ascii_lowercase();
                if !matches!(c.as_str(), "utf-8" | "utf8" | "us-ascii") {
                    return Err(not_utf8(&c));
                }
            }
            Ok(Form::Csv)
        }
        _ => Err(unsupported()),
    }
}

/// Middleware of the upload route, before the decompression layer: an encoding other than
/// gzip, deflate or identity is a 415 problem (the layer's own 415 has no body).
pub async fn check_content_encoding(req: Request, next: Next) -> Response {
    let encoding = req
        .headers()
        .get(header::CONTENT_ENCODING)
        .map(|v| v.to_str().unwrap_or("?").trim().to_ascii_lowercase());
    match encoding.as_deref() {
        None | Some("identity" | "gzip" | "deflate") => next.run(req).await,
        Some(other) => {
            let mut resp = Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "Unsupported media type",
                format!("Content-Encoding {other:?} is not supported: send the body plain, gzip or deflate"),
            )
            .into_response();
            let h = resp.headers_mut();
            h.insert(
                header::ACCEPT_ENCODING,
                HeaderValue::from_static("gzip, deflate"),
            );
            h.insert(header::CONNECTION, HeaderValue::from_static("close"));
            resp
        }
    }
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

/// The upload handler.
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
    let form = body_form(&headers)?;
    admit(&state, Some(&asset), declared.unwrap_or(0)).await?;
    let record_id = uuid::Uuid::now_v7().to_string();
    let uploads = state.data.uploads();
    tokio::fs::create_dir_all(&uploads)
        .await
        .map_err(Problem::internal)?;
    let mut files = UploadFiles {
        csv: uploads.join(format!("{record_id}.csv")),
        encoder: uploads.join(format!("{record_id}.encoder.csv")),
        locks: Vec::new(),
        keep: false,
    };
    let budget = Budget {
        limit: state.body_limit,
        min_free: state.admission.min_free_space,
        disk: state.data.root().to_path_buf(),
    };
    let mut hasher = Sha256::new();
    let received = match form {
        Form::Csv => {
            receive_csv(&query, declared, request, &mut files, &budget, &mut hasher).await?
        }
        Form::Multipart(ct) => {
            receive_form(&query, &ct, request, &mut files, &budget, &mut hasher).await?
        }
    };
    let (resp, created) = submit(
        &state, &asset, &record_id, &files, received, &headers, hasher,
    )
    .await?;
    // A replay stored nothing: this request's files go.
    files.keep = created;
    Ok(resp)
}

/// A raw CSV body: the options from the query, checked before the body is read.
async fn receive_csv(
    query: &str,
    declared: Option<u64>,
    request: Request,
    files: &mut UploadFiles,
    budget: &Budget,
    hasher: &mut Sha256,
) -> Result<Received, Problem> {
    let (options, meta) = parse_query(query)?;
    let source = options.validate().map_err(options_problem)?;
    let encoded = request.headers().contains_key(header::CONTENT_ENCODING);
    if declared.is_some_and(|len| len <= SMALL_BODY) && !encoded {
        // A small body: read it whole (bounded) and check its header and write the file in
        // one blocking call instead of one hand-off per file operation.
        let body = axum::body::to_bytes(request.into_body(), SMALL_BODY as usize)
            .await
            .map_err(|e| {
                Problem::bad_request(format!("the request body could not be read: {e}"))
            })?;
        hasher.update(&body);
        let len = body.len() as u64;
        let dest = files.csv.clone();
        let label = meta.label.clone().unwrap_or_else(|| DEFAULT_LABEL.into());
        let (o, src) = (options.clone(), source.clone());
        let lock = tokio::task::spawn_blocking(move || {
            check_headers(&body[..], &label, &o, &src)?;
            write_durably(&dest, &body).map_err(Problem::internal)
        })
        .await
        .map_err(Problem::internal)??;
        files.locks.push(lock);
        return Ok(Received {
            options,
            meta,
            bytes: len,
            has_encoder: false,
            header_checked: true,
        });
    }
    let stream = request.into_body().into_data_stream();
    let (bytes, lock) = store_stream(stream, &files.csv, budget, 0, hasher).await?;
    files.locks.push(lock);
    Ok(Received {
        options,
        meta,
        bytes,
        has_encoder: false,
        header_checked: false,
    })
}

/// A multipart form: options from the `options` part, or from the query without one.
async fn receive_form(
    query: &str,
    content_type: &str,
    request: Request,
    files: &mut UploadFiles,
    budget: &Budget,
    hasher: &mut Sha256,
) -> Result<Received, Problem> {
    let paths = FormFiles {
        csv: &files.csv,
        encoder: &files.encoder,
    };
    let form =
        multipart_upload::receive(request.into_body(), content_type, paths, budget, hasher).await?;
    files.locks.extend(form.locks);
    let mut meta = form.meta;
    let options = match form.options {
        Some(o) => {
            if o.encoder_file.is_some() {
                return Err(Problem::bad_request(
                    "encoder_file is set by the server: send the encoder CSV as the `encoder` part",
                )
                .field("encoder_file"));
            }
            for (k, v) in
                serde_urlencoded::from_str::<Vec<(String, String)>>(query).unwrap_or_default()
            {
                if !apply_meta(&mut meta, &k, &v)? {
                    return Err(Problem::bad_request(format!("with multipart, analysis options go in the `options` part, not the query ({k:?})")).field(k));
                }
            }
            o
        }
        None => {
            // Options from the query; meta parameters from the parts win over the query's.
            let (o, m) = parse_query(query)?;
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
    Ok(Received {
        options,
        meta,
        bytes: form.bytes,
        has_encoder: form.has_encoder,
        header_checked: false,
    })
}

/// Checks the options and headers, then stores the record and queues its analysis; says
/// whether a record was created (not a replay).
async fn submit(
    state: &AppState,
    asset: &str,
    record_id: &str,
    files: &UploadFiles,
    r: Received,
    headers: &HeaderMap,
    mut hasher: Sha256,
) -> Result<(Response, bool), Problem> {
    let mut options = r.options;
    if r.has_encoder {
        options.encoder_file = Some(files.encoder.to_string_lossy().into_owned());
    } else if options.encoder_file.is_some() {
        return Err(
            Problem::bad_request("encoder_file needs an `encoder` part").field("encoder_file")
        );
    }
    let source = options.validate().map_err(options_problem)?;
    let label = r
        .meta
        .label
        .clone()
        .unwrap_or_else(|| DEFAULT_LABEL.to_string());
    // Check the header(s) now, so a wrong column name is a 422 before the job is queued.
    if !r.header_checked {
        let (csv, label, options, source) = (
            files.csv.clone(),
            label.clone(),
            options.clone(),
            source.clone(),
        );
        tokio::task::spawn_blocking(move || {
            let file = std::fs::File::open(&csv).map_err(Problem::internal)?;
            check_headers(file, &label, &options, &source)
        })
        .await
        .map_err(Problem::internal)??;
    }
    let meta = r.meta;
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
        headers,
        &format!("POST /v1/assets/{asset}/records"),
        fingerprint,
    )?;
    let input = AnalyzeInput {
        record_id: record_id.to_string(),
        asset: asset.to_string(),
        upload_path: files.csv.to_string_lossy().into_owned(),
        file_label: label,
        options,
    };
    let job = NewJob {
        id: uuid::Uuid::now_v7().to_string(),
        kind: JobKind::Analyze.name().into(),
        priority: meta.priority,
        asset: Some(asset.to_string()),
        input: serde_json::to_value(&input).map_err(Problem::internal)?,
        max_attempts: 3,
        lane: JobKind::Analyze.lane().name(),
    };
    let record = NewRecord {
        id: record_id.to_string(),
        asset: asset.to_string(),
        measured_at: meta.measured_at.unwrap_or_else(now_ms),
        label: meta.label.clone(),
        baseline: meta.baseline,
        upload_path: input.upload_path.clone(),
        upload_bytes: r.bytes as i64,
        encoder_path: r
            .has_encoder
            .then(|| files.encoder.to_string_lossy().into_owned()),
    };
    let published = publish_upload(state, files, r.has_encoder).await?;
    let outcome = state
        .store
        .submit(&job, Some(&record), key.as_ref())
        .await?;
    if !matches!(outcome, SubmitOutcome::Created(_)) {
        // Nothing of this request is kept.
        shared::remove(state.store.shared_files(), &published).await;
    }
    match outcome {
        SubmitOutcome::Created(row) => {
            state.notify.notify_waiters();
            let body = ListedJob::of(&row).with_record(Some(record_id.to_string()));
            Ok((submitted(&row.id, body, false), true))
        }
        SubmitOutcome::Replayed(row) => {
            // The record of the first request, from its stored input.
            let mut body = ListedJob::of(&row);
            if let Ok(v) = serde_json::from_str::<Value>(&row.input) {
                body = body.with_record(v["record_id"].as_str().map(str::to_string));
            }
            Ok((submitted(&row.id, body, true), false))
        }
        SubmitOutcome::KeyConflict => Err(Problem::unprocessable(
            "this Idempotency-Key was already used with a different request; use a new key for a new upload",
        )),
    }
}
