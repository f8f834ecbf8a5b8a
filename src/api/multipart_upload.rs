//! The multipart form of an upload, read with bounded memory whatever the body limit:
//! - a part's name is checked before any of its bytes are read (unknown names and repeated
//!   parts are refused at once);
//! - the file parts (`file`, `encoder`) stream to disk;
//! - the text parts are read with their own small limits ([`text_limit`]);
//! - the preamble and each part's headers are held to [`HEADERS_LIMIT`]: multer, the parser
//!   axum uses, buffers a part's headers until their blank line with no bound, so a body
//!   that never ends its headers would grow that buffer to the body limit. [`PartGate`]
//!   hands multer the body one piece of at most [`PIECE`] bytes per poll and counts what
//!   passes while multer looks for a part's headers.

use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};

use axum::body::{Body, Bytes};
use axum::http::StatusCode;
use futures_util::Stream;
use sha2::{Digest, Sha256};

use crate::analysis::AnalysisOptions;

use super::problem::Problem;
use super::query_options::{apply_meta, UploadMeta};
use super::upload::{store_stream, Budget};

/// Largest piece of the body multer gets per poll.
const PIECE: usize = 64 << 10;
/// Most bytes of a preamble or a part's headers (plus one piece of the next part's data).
pub const HEADERS_LIMIT: u64 = 64 << 10;

/// The parts a form may have.
const PARTS: [&str; 7] = [
    "file",
    "encoder",
    "options",
    "measured_at",
    "baseline",
    "label",
    "priority",
];

/// The most bytes a text part may hold.
pub fn text_limit(name: &str) -> usize {
    match name {
        "options" => 64 << 10,
        // 256 characters of up to 4 bytes.
        "label" => 1024,
        _ => 64,
    }
}

/// What the form held.
#[derive(Debug, Default)]
pub struct Form {
    /// The `options` part, parsed.
    pub options: Option<AnalysisOptions>,
    /// The meta parts.
    pub meta: UploadMeta,
    /// Bytes of the file parts.
    pub bytes: u64,
    /// Whether an `encoder` part came.
    pub has_encoder: bool,
    /// The written files, locked until the record is committed.
    pub locks: Vec<std::fs::File>,
}

/// Counts what passes while armed; shared between the gate and the form reader.
#[derive(Default)]
struct Gate {
    armed: AtomicBool,
    passed: AtomicU64,
}

impl Gate {
    fn arm(&self) {
        self.passed.store(0, Ordering::Relaxed);
        self.armed.store(true, Ordering::Relaxed);
    }
    fn disarm(&self) {
        self.armed.store(false, Ordering::Relaxed);
    }
    fn exceeded(&self) -> bool {
        self.passed.load(Ordering::Relaxed) > HEADERS_LIMIT + PIECE as u64
    }
}

/// The body as multer reads it: one piece per poll, counted while the gate is armed.
struct PartGate<S> {
    inner: S,
    rest: Option<Bytes>,
    gave: bool,
    gate: Arc<Gate>,
}

/// The error of a preamble or part headers over [`HEADERS_LIMIT`].
#[derive(Debug, thiserror::Error)]
#[error("a multipart preamble or part header is longer than {HEADERS_LIMIT} bytes")]
struct HeadersTooLong;

impl<S> Stream for PartGate<S>
where
    S: Stream<Item = Result<Bytes, axum::Error>> + Unpin,
{
    type Item = Result<Bytes, Box<dyn std::error::Error + Send + Sync>>;

    fn poll_next(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Self::Item>> {
        let this = &mut *self;
        if this.gave {
            // One piece per poll: multer parses it before it asks for more.
            this.gave = false;
            cx.waker().wake_by_ref();
            return Poll::Pending;
        }
        let mut chunk = match this.rest.take() {
            Some(c) => c,
            None => match Pin::new(&mut this.inner).poll_next(cx) {
                Poll::Ready(Some(Ok(c))) => c,
                Poll::Ready(Some(Err(e))) => return Poll::Ready(Some(Err(Box::new(e)))),
                Poll::Ready(None) => return Poll::Ready(None),
                Poll::Pending => return Poll::Pending,
            },
        };
        if chunk.len() > PIECE {
            this.rest = Some(chunk.split_off(PIECE));
        }
        if this.gate.armed.load(Ordering::Relaxed) {
            this.gate
                .passed
                .fetch_add(chunk.len() as u64, Ordering::Relaxed);
            if this.gate.exceeded() {
                return Poll::Ready(Some(Err(Box::new(HeadersTooLong))));
            }
        }
        this.gave = true;
        Poll::Ready(Some(Ok(chunk)))
    }
}

fn malformed(e: impl std::fmt::Display) -> Problem {
    Problem::bad_request(format!("malformed multipart body: {e}"))
}

/// Where the form's files go.
pub struct FormFiles<'a> {
    /// The record CSV.
    pub csv: &'a std::path::Path,
    /// The encoder CSV.
    pub encoder: &'a std::path::Path,
}

/// Reads the form: files to disk, text parts bounded.
pub async fn receive(
    body: Body,
    content_type: &str,
    files: FormFiles<'_>,
    budget: &Budget,
    hasher: &mut Sha256,
) -> Result<Form, Problem> {
    let boundary = multer::parse_boundary(content_type).map_err(malformed)?;
    let gate = Arc::new(Gate::default());
    let stream = PartGate {
        inner: body.into_data_stream(),
        rest: None,
        gave: false,
        gate: gate.clone(),
    };
    let constraints = multer::Constraints::new().allowed_fields(PARTS.to_vec());
    let mut multipart = multer::Multipart::with_constraints(stream, boundary, constraints);
    let mut form = Form::default();
    let mut seen: Vec<String> = Vec::new();
    loop {
        gate.arm();
        let next = multipart.next_field().await;
        gate.disarm();
        let Some(field) = next.map_err(|e| part_error(e, &gate))? else {
            break;
        };
        let name = field.name().unwrap_or("").to_string();
        if seen.contains(&name) {
            return Err(Problem::bad_request(format!("part {name:?} is given twice")).field(name));
        }
        seen.push(name.clone());
        check_charset(&name, field.content_type())?;
        match name.as_str() {
            "file" | "encoder" => {
                let dest = if name == "file" {
                    files.csv
                } else {
                    files.encoder
                };
                let (n, lock) = store_stream(field, dest, budget, form.bytes, hasher).await?;
                form.bytes += n;
                form.locks.push(lock);
                form.has_encoder |= name == "encoder";
            }
            "options" => {
                let text = read_text(field, &name).await?;
                hasher.update(text.as_bytes());
                form.options = Some(parse_options(&text)?);
            }
            other => {
                let text = read_text(field, other).await?;
                apply_meta(&mut form.meta, other, &text)?;
            }
        }
    }
    if !seen.iter().any(|n| n == "file") {
        return Err(
            Problem::bad_request("the multipart body has no `file` part with the CSV")
                .field("file"),
        );
    }
    Ok(form)
}

/// The `options` part: a JSON object of analysis options; errors name `options.<field>`.
pub fn parse_options(text: &str) -> Result<AnalysisOptions, Problem> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        Problem::bad_request(format!("options part is not valid JSON: {e}")).field("options")
    })?;
    if !value.is_object() {
        return Err(
            Problem::bad_request("the options part must be a JSON object").field("options"),
        );
    }
    super::json_body::from_value(value, "options part").map_err(|p| {
        let field = p
            .field
            .clone()
            .map_or("options".to_string(), |f| format!("options.{f}"));
        p.field(field)
    })
}

fn part_error(e: multer::Error, gate: &Gate) -> Problem {
    match e {
        multer::Error::UnknownField { field_name } => Problem::bad_request(format!(
            "unknown multipart part {:?}: expected file, encoder, options, measured_at, baseline, label or priority",
            field_name.unwrap_or_default()
        )),
        _ if gate.exceeded() => Problem::bad_request(format!(
            "malformed multipart body: a preamble or part header longer than {HEADERS_LIMIT} bytes"
        )),
        e => malformed(e),
    }
}

/// 415 for text in another encoding than UTF-8 (a CSV body or a multipart file part).
pub fn not_utf8(charset: &str) -> Problem {
    Problem::new(
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "Unsupported media type",
        format!("charset={charset}: the CSV must be UTF-8 (or ASCII) text; convert it first, e.g. iconv -f {charset} -t UTF-8"),
    )
}

/// A part that declares a charset must declare UTF-8 (or ASCII): the text is read as such.
fn check_charset(name: &str, content_type: Option<&mime::Mime>) -> Result<(), Problem> {
    let Some(charset) = content_type.and_then(|m| m.get_param(mime::CHARSET)) else {
        return Ok(());
    };
    let c = charset.as_str().to_ascii_lowercase();
    if matches!(c.as_str(), "utf-8" | "utf8" | "us-ascii") {
        return Ok(());
    }
    Err(not_utf8(&c).field(name.to_string()))
}

/// Reads a text part up to its [`text_limit`].
async fn read_text(mut field: multer::Field<'_>, name: &str) -> Result<String, Problem> {
    let limit = text_limit(name);
    let mut buf = Vec::new();
    while let Some(chunk) = field
        .chunk()
        .await
        .map_err(|e| Problem::bad_request(format!("part {name:?}: {e}")).field(name.to_string()))?
    {
        if buf.len() + chunk.len() > limit {
            return Err(Problem::bad_request(format!(
                "part {name:?} is longer than its limit of {limit} bytes"
            ))
            .field(name.to_string()));
        }
        buf.extend_from_slice(&chunk);
    }
    String::from_utf8(buf).map_err(|_| {
        Problem::bad_request(format!("part {name:?} is not UTF-8 text")).field(name.to_string())
    })
}

#[cfg(test)]
mod tests {
    use futures_util::StreamExt;

    use super::*;

    #[tokio::test]
    async fn the_gate_hands_out_small_pieces_and_counts_only_while_armed() {
        let big = Bytes::from(vec![b'x'; 3 * PIECE + 10]);
        let inner = futures_util::stream::iter(vec![Ok::<_, axum::Error>(big)]);
        let gate = Arc::new(Gate::default());
        let mut s = PartGate {
            inner,
            rest: None,
            gave: false,
            gate: gate.clone(),
        };
        let mut sizes = Vec::new();
        while let Some(piece) = s.next().await {
            sizes.push(piece.unwrap().len());
        }
        assert_eq!(sizes, vec![PIECE, PIECE, PIECE, 10]);
        assert_eq!(gate.passed.load(Ordering::Relaxed), 0);

        let endless = futures_util::stream::repeat_with(|| Ok(Bytes::from(vec![b'h'; 1000])));
        gate.arm();
        let mut s = PartGate {
            inner: endless,
            rest: None,
            gave: false,
            gate: gate.clone(),
        };
        let mut n = 0u64;
        let err = loop {
            match s.next().await.unwrap() {
                Ok(p) => n += p.len() as u64,
                Err(e) => break e,
            }
        };
        assert!(err.to_string().contains("longer than"));
        assert!(n <= HEADERS_LIMIT + PIECE as u64);
    }

    #[test]
    fn text_limits() {
        assert_eq!(text_limit("label"), 1024);
        assert_eq!(text_limit("options"), 65536);
        assert_eq!(text_limit("priority"), 64);
    }
}
