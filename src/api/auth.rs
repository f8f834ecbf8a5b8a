//! The token check of every route but [`OPEN_PATHS`], and `GET /v1/auth`. The tokens and
//! their scopes are in [`super::tokens`]. Without configured tokens the server accepts
//! everyone but refuses to listen on anything but loopback.

use axum::extract::{Request, State};
use axum::http::{header, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::problem::Problem;
use super::state::AppState;
use super::tokens::Scope;

/// Paths served without a token (and the dashboard's files under `/ui/`).
pub const OPEN_PATHS: [&str; 5] = ["/", "/healthz", "/readyz", "/openapi.yaml", "/v1/auth"];

/// Whether a path is served without a token.
pub fn is_open(path: &str) -> bool {
    OPEN_PATHS.contains(&path) || path.starts_with("/ui/")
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
) -> axum::Json<WhoAmI> {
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
    axum::Json(WhoAmI {
        scope,
        tokens_required: state.tokens.enabled(),
    })
}

/// The body of `GET /v1/auth`: the scope of the caller's token (null without a valid one;
/// `write` when the server requires no tokens) and whether tokens are required. Keys in
/// alphabetical order, as the `serde_json` map it was built as wrote them.
#[derive(serde::Serialize)]
pub struct WhoAmI {
    scope: Option<&'static str>,
    tokens_required: bool,
}
