//! The `Idempotency-Key` request header (IETF httpapi draft): same key and same request
//! replay the first job; the same key with another request is refused (422).

use axum::http::HeaderMap;

use crate::store::IdempotencyKey;

use super::problem::Problem;

/// The key of a POST to `route`, with the request's fingerprint; `None` without the header.
pub fn idempotency_key(
    headers: &HeaderMap,
    route: &str,
    fingerprint: String,
) -> Result<Option<IdempotencyKey>, Problem> {
    let Some(v) = headers.get("idempotency-key") else {
        return Ok(None);
    };
    let key = v
        .to_str()
        .ok()
        .map(str::trim)
        .filter(|s| !s.is_empty() && s.len() <= 255)
        .ok_or_else(|| {
            Problem::bad_request("Idempotency-Key must be 1 to 255 visible ASCII characters")
        })?;
    Ok(Some(IdempotencyKey {
        key: key.to_string(),
        route: route.to_string(),
        fingerprint,
    }))
}
