//! `/healthz` (the process answers), `/readyz` (the store answers and the server is not
//! shutting down), `/metrics` (OpenMetrics text), `/openapi.yaml` (the API description).

use std::sync::atomic::Ordering;

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::problem::Problem;
use super::state::AppState;

/// Liveness.
pub async fn healthz() -> Json<Status> {
    Json(Status { status: "ok" })
}

/// The body of `/healthz` (`ok`) and of a ready `/readyz` (`ready`).
#[derive(Serialize)]
pub struct Status {
    status: &'static str,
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
    Json(Status { status: "ready" }).into_response()
}

/// Prometheus metrics.
pub async fn metrics(State(state): State<AppState>) -> Response {
    match super::indicator_metrics::snapshot(&state).await {
        Ok(snap) => (
            [(header::CONTENT_TYPE, crate::metrics::CONTENT_TYPE)],
            state.metrics.render(&snap),
        )
            .into_response(),
        Err(p) => p.into_response(),
    }
}

/// The OpenAPI description.
pub async fn openapi() -> Response {
    (
        [(header::CONTENT_TYPE, "application/yaml")],
        include_str!("../../openapi.yaml"),
    )
        .into_response()
}
