//! Streaming an upload to a file under the data directory: chunks are written as they come
//! (memory stays bounded whatever the size), counted against the body limit, hashed for the
//! Idempotency-Key fingerprint, fsynced, and renamed into place only when complete.

use std::path::{Path, PathBuf};

use axum::body::Bytes;
use futures_util::{Stream, StreamExt};
use sha2::{Digest, Sha256};
use tokio::io::AsyncWriteExt;

use super::problem::Problem;

/// Why an upload was not stored.
#[derive(Debug)]
pub enum UploadError {
    /// Over the limit (bytes).
    TooLarge(u64),
    /// The client's body broke off.
    Body(String),
    /// The server could not write.
    Io(std::io::Error),
}

impl From<UploadError> for Problem {
    fn from(e: UploadError) -> Problem {
        match e {
            UploadError::TooLarge(limit) => Problem::too_large(limit),
            UploadError::Body(m) => {
                Problem::bad_request(format!("the request body could not be read: {m}"))
            }
            UploadError::Io(e) => Problem::internal(e),
        }
    }
}

/// A file being written; removed on drop unless finished.
pub struct PartFile {
    part: PathBuf,
    done: bool,
}

impl Drop for PartFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.part);
        }
    }
}

/// Writes `stream` to `dest` (via `dest.part`), at most `limit` bytes in total counting
/// `already` bytes of earlier parts; feeds `hasher`. Returns the byte count.
pub async fn store_stream<S, E>(
    mut stream: S,
    dest: &Path,
    limit: u64,
    already: u64,
    hasher: &mut Sha256,
) -> Result<u64, UploadError>
where
    S: Stream<Item = Result<Bytes, E>> + Unpin,
    E: std::fmt::Display,
{
    let part = dest.with_extension("part");
    let mut guard = PartFile {
        part: part.clone(),
        done: false,
    };
    let file = tokio::fs::File::create(&part)
        .await
        .map_err(UploadError::Io)?;
    let mut out = tokio::io::BufWriter::with_capacity(256 << 10, file);
    let mut bytes = 0u64;
    while let Some(chunk) = stream.next().await {
        let chunk = chunk.map_err(|e| UploadError::Body(e.to_string()))?;
        bytes += chunk.len() as u64;
        if already + bytes > limit {
            return Err(UploadError::TooLarge(limit));
        }
        hasher.update(&chunk);
        out.write_all(&chunk).await.map_err(UploadError::Io)?;
    }
    out.flush().await.map_err(UploadError::Io)?;
    let file = out.into_inner();
    file.sync_all().await.map_err(UploadError::Io)?;
    drop(file);
    tokio::fs::rename(&part, dest)
        .await
        .map_err(UploadError::Io)?;
    guard.done = true;
    Ok(bytes)
}

/// Bodies up to this size (with a declared length) are read whole and written in one
/// blocking call.
pub const SMALL_BODY: u64 = 1 << 20;

/// Writes `bytes` to `dest` via `dest.part`, fsyncs and renames it into place (blocking).
pub fn write_durably(dest: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let part = dest.with_extension("part");
    let result = (|| {
        let mut f = std::fs::File::create(&part)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&part, dest)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&part);
    }
    result
}

/// Hex of a digest.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
