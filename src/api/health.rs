//! `/healthz` (the process answers), `/readyz` (the store answers and the server is not
//! shutting down), `/metrics` (Prometheus text), `/openapi.yaml` (the API description).

use std::sync::atomic::Ordering;

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::json;

use super::problem::Problem;
use super::AppState;

/// Liveness.
pub async fn healthz() -> Json<serde_json::Value> {
    Json(json!({ "status": "ok" }))
}

/// Readiness.
pub async fn readyz(State(state): State<AppState>) -> Response {
    if !state.ready.load(Ordering::Relaxed) {
        return Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "Not ready",
            "the server is shutting down",
        )
        .into_response();
    }
    if !state.store.ping().await {
        return Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "Not ready",
            "the database does not answer",
        )
        .into_response();
    }
    Json(json!({ "status": "ready" })).into_response()
}

/// Prometheus metrics.
pub async fn metrics(State(state): State<AppState>) -> Response {
    let counts = match state.store.count_by_state().await {
        Ok(c) => c,
        Err(e) => return Problem::from(e).into_response(),
    };
    let named: Vec<(&str, i64)> = counts.iter().map(|(s, n)| (s.as_str(), *n)).collect();
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        state.metrics.render(&named),
    )
        .into_response()
}

/// The OpenAPI description.
pub async fn openapi() -> Response {
    (
        [(header::CONTENT_TYPE, "application/yaml")],
        include_str!("../../openapi.yaml"),
    )
        .into_response()
}
