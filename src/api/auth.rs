//! Bearer tokens with read and write scopes, from `MOTORGEAR_TOKENS="write:S1,read:S2"`.
//! A write token may also read. Without configured tokens the server accepts everyone but
//! refuses to listen on anything but loopback.
//!
//! Tokens are kept and compared as SHA-256 digests, in constant time over every configured
//! token: neither the length of a guess nor how many of its bytes match changes the time
//! the comparison takes.

use axum::extract::{Request, State};
use axum::http::{header, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

use super::problem::Problem;
use super::{is_open, AppState};

/// A token's scope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// GET requests.
    Read,
    /// Everything.
    Write,
}

/// Configured tokens (their digests).
#[derive(Debug, Clone, Default)]
pub struct Tokens(Vec<(Scope, [u8; 32])>);

fn digest(token: &str) -> [u8; 32] {
    Sha256::digest(token.as_bytes()).into()
}

impl Tokens {
    /// Parses `scope:token,scope:token`.
    pub fn parse(spec: &str) -> Result<Tokens, String> {
        let mut out = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (scope, token) = item
                .split_once(':')
                .ok_or_else(|| format!("token entry {item:?} is not scope:token"))?;
            let scope = match scope.trim() {
                "read" => Scope::Read,
                "write" => Scope::Write,
                other => return Err(format!("unknown token scope {other:?} (read or write)")),
            };
            let token = token.trim();
            if token.len() < 8 {
                return Err("tokens must be at least 8 characters".into());
            }
            out.push((scope, digest(token)));
        }
        Ok(Tokens(out))
    }

    /// Whether any token is configured.
    pub fn enabled(&self) -> bool {
        !self.0.is_empty()
    }

    fn scope_of(&self, token: &str) -> Option<Scope> {
        let given = digest(token);
        // Every entry is compared, whatever matched before.
        let mut read = subtle::Choice::from(0);
        let mut write = subtle::Choice::from(0);
        for (scope, d) in &self.0 {
            let same = d.ct_eq(&given);
            match scope {
                Scope::Read => read |= same,
                Scope::Write => write |= same,
            }
        }
        if bool::from(write) {
            Some(Scope::Write)
        } else if bool::from(read) {
            Some(Scope::Read)
        } else {
            None
        }
    }
}

/// The scope a request was granted, for handlers that say what the caller may do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Granted(pub Scope);

fn needs_write(method: &Method) -> bool {
    !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS)
}

/// Middleware: 401 without a valid token, 403 with a read token on a write.
pub async fn require_token(State(state): State<AppState>, req: Request, next: Next) -> Response {
    if !state.tokens.enabled() || is_open(req.uri().path()) {
        return next.run(req).await;
    }
    let token = bearer(req.headers());
    let Some(scope) = token.and_then(|t| state.tokens.scope_of(t)) else {
        let mut resp = Problem::new(
            StatusCode::UNAUTHORIZED,
            "Unauthorized",
            "send a valid token: Authorization: Bearer <token>",
        )
        .into_response();
        resp.headers_mut().insert(
            header::WWW_AUTHENTICATE,
            header::HeaderValue::from_static("Bearer"),
        );
        return resp;
    };
    if needs_write(req.method()) && scope != Scope::Write {
        return Problem::new(
            StatusCode::FORBIDDEN,
            "Forbidden",
            "this token has the read scope; writes need a write token",
        )
        .into_response();
    }
    let mut req = req;
    req.extensions_mut().insert(Granted(scope));
    next.run(req).await
}

/// The bearer token of a request, if any.
fn bearer(headers: &axum::http::HeaderMap) -> Option<&str> {
    headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim)
}

/// `GET /v1/auth` (open, like `/healthz`): whether tokens are required and the scope this
/// request's token has (`write` when no tokens are configured, null without a valid
/// token), so a client such as the dashboard asks for a token, or shows only the controls
/// the caller may use, without first provoking a 401.
pub async fn whoami(
    axum::extract::State(state): axum::extract::State<AppState>,
    headers: axum::http::HeaderMap,
) -> axum::Json<serde_json::Value> {
    let scope = if !state.tokens.enabled() {
        Some("write")
    } else {
        bearer(&headers)
            .and_then(|t| state.tokens.scope_of(t))
            .map(|s| match s {
                Scope::Read => "read",
                Scope::Write => "write",
            })
    };
    axum::Json(serde_json::json!({
        "tokens_required": state.tokens.enabled(),
        "scope": scope,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_scopes() {
        let t = Tokens::parse("write:abcdefgh1, read:ijklmnop2").unwrap();
        assert_eq!(t.scope_of("abcdefgh1"), Some(Scope::Write));
        assert_eq!(t.scope_of("ijklmnop2"), Some(Scope::Read));
        assert_eq!(t.scope_of("nope"), None);
        assert!(Tokens::parse("admin:abcdefgh1").is_err());
        assert!(Tokens::parse("write:short").is_err());
        assert!(Tokens::parse("justatoken").is_err());
        assert!(!Tokens::parse("").unwrap().enabled());
        // The same secret with both scopes is a write token.
        let t = Tokens::parse("read:samesecret,write:samesecret").unwrap();
        assert_eq!(t.scope_of("samesecret"), Some(Scope::Write));
        assert_eq!(t.scope_of("samesecre"), None);
        assert_eq!(t.scope_of(""), None);
    }
}
