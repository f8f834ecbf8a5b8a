//! The HTTP API (axum): jobs, assets, records and trends under `/v1`, problem+json errors,
//! bearer-token scopes, health and metrics. Handlers validate and store; the queue's workers
//! do the computing.
//!
//! Every route is declared once in [`definitions`], which both builds the router and lists
//! the (method, path) pairs that a test compares with `openapi.yaml`. The route of the
//! queue's test-only job kinds (`POST /v1/test-jobs`) is added only when the server runs
//! with `MOTORGEAR_TEST_JOBS=1` ([`AppShared::test_jobs`](state::AppShared::test_jobs)):
//! otherwise it does not exist and is answered as any unknown path (404), and it is described
//! in `tests/openapi-test-jobs.yaml`, not in the public `openapi.yaml`. This module only wires
//! the router: the handlers' shared state is in [`state`], and the route modules import
//! their siblings, never this module.

pub mod admission;
pub mod asset_name;
pub mod assets;
pub mod auth;
pub mod campaigns;
pub mod dashboard;
pub mod health;
pub mod idempotency;
pub mod indicator_metrics;
pub mod jobs;
pub mod json_body;
pub mod latest_point;
pub mod mesh_stiffness;
pub mod multipart_upload;
pub mod plots;
pub mod problem;
pub mod query_options;
pub mod record_upload;
pub mod records;
pub mod simulations;
pub mod slow_body;
pub mod state;
pub mod thresholds;
pub mod time_format;
pub mod tokens;
pub mod trend;
pub mod upload;

use std::time::Instant;

use axum::error_handling::HandleErrorLayer;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, patch, post, MethodRouter};
use axum::Router;
use tower_http::decompression::RequestDecompressionLayer;

use problem::Problem;
use state::AppState;

/// The routes a worker process (`serve --role worker`) serves: its health and metrics.
pub const WORKER_ROUTES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// JSON bodies other than uploads are small.
const JSON_BODY_LIMIT: usize = 1 << 20;

type Def = (
    &'static str,
    &'static [&'static str],
    MethodRouter<AppState>,
);

/// Every route: path, methods, handlers; with `test_jobs`, the test-only job route too.
fn definitions(test_jobs: bool) -> Vec<Def> {
    let mut defs: Vec<Def> = vec![
        ("/", &["GET"], get(dashboard::index)),
        ("/ui/{file}", &["GET"], get(dashboard::file)),
        ("/healthz", &["GET"], get(health::healthz)),
        ("/readyz", &["GET"], get(health::readyz)),
        ("/metrics", &["GET"], get(health::metrics)),
        ("/openapi.yaml", &["GET"], get(health::openapi)),
        ("/v1/auth", &["GET"], get(auth::whoami)),
        ("/v1/jobs", &["GET"], get(jobs::list)),
        ("/v1/jobs/{id}", &["GET"], get(jobs::get_one)),
        ("/v1/jobs/{id}/cancel", &["POST"], post(jobs::cancel)),
        ("/v1/jobs/{id}/result", &["GET"], get(jobs::result)),
        ("/v1/assets", &["GET"], get(assets::list)),
        (
            "/v1/assets/{asset}/records",
            &["GET", "POST"],
            get(records::list)
                .post(record_upload::upload)
                .layer(DefaultBodyLimit::disable())
                .layer(
                    tower::ServiceBuilder::new()
                        // The decompression only fails when the handler does, which it
                        // never does (its errors are responses).
                        .layer(HandleErrorLayer::new(|e: tower::BoxError| async move {
                            Problem::internal(e)
                        }))
                        .layer(RequestDecompressionLayer::new()),
                )
                .layer(middleware::from_fn(record_upload::check_content_encoding)),
        ),
        (
            "/v1/assets/{asset}/records/{id}",
            &["GET", "PATCH", "DELETE"],
            get(records::get_one)
                .merge(patch(records::set_baseline))
                .delete(records::delete),
        ),
        (
            "/v1/assets/{asset}/records/{id}/spectra",
            &["GET"],
            get(records::spectra),
        ),
        (
            "/v1/assets/{asset}/records/{id}/plot.svg",
            &["GET"],
            get(plots::record_plot),
        ),
        ("/v1/assets/{asset}/trend", &["GET"], get(trend::trend)),
        (
            "/v1/assets/{asset}/trend.svg",
            &["GET"],
            get(trend::trend_svg),
        ),
        ("/v1/simulations", &["POST"], post(simulations::submit)),
        ("/v1/campaigns", &["POST"], post(campaigns::submit)),
        (
            "/v1/simulations/{id}/series",
            &["GET"],
            get(simulations::series),
        ),
        (
            "/v1/simulations/{id}/plot.svg",
            &["GET"],
            get(plots::simulation_plot),
        ),
        ("/v1/mesh-stiffness", &["GET"], get(mesh_stiffness::get)),
        (
            "/v1/mesh-stiffness.svg",
            &["GET"],
            get(plots::mesh_stiffness_plot),
        ),
    ];
    if test_jobs {
        defs.push(("/v1/test-jobs", &["POST"], post(jobs::submit_test_job)));
    }
    defs
}

/// The (method, path) pairs the router serves, with or without the test-only job route. Part
/// of the library's API: the server does not call it, `tests/openapi.rs` compares it with
/// `openapi.yaml`.
pub fn route_table(test_jobs: bool) -> Vec<(String, String)> {
    definitions(test_jobs)
        .into_iter()
        .flat_map(|(path, methods, _)| {
            methods
                .iter()
                .map(move |m| (m.to_string(), path.to_string()))
        })
        .collect()
}

/// Builds the router. The token check wraps every route and the fallbacks (so a request
/// without a token learns nothing about which routes and methods exist), except
/// [`auth::OPEN_PATHS`]; the body rate applies to every request.
pub fn router(state: AppState) -> Router {
    let mut app = Router::new();
    for (path, _, handler) in definitions(state.test_jobs) {
        if state.api_routes || WORKER_ROUTES.contains(&path) {
            app = app.route(path, handler);
        }
    }
    let app = app
        .fallback(|| async { Problem::not_found("no such route; see /openapi.yaml") })
        .method_not_allowed_fallback(|| async {
            Problem::new(
                axum::http::StatusCode::METHOD_NOT_ALLOWED,
                "Method not allowed",
                "this route does not take that method; see /openapi.yaml",
            )
        })
        .layer(DefaultBodyLimit::max(JSON_BODY_LIMIT))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ))
        .layer(middleware::from_fn_with_state(
            state.body_rate,
            slow_body::enforce,
        ))
        .layer(middleware::from_fn_with_state(state.clone(), observe))
        // JSON, CSV and SVG answers compressed for clients that accept zstd, brotli or
        // gzip (zstd first when several are accepted alike, as browsers do), at the fastest
        // level: on the fly, for pages of up to a megabyte of JSON, brotli's level 1 takes
        // half the time of its default (4) for 0.5 to 4 % more bytes; zstd's level 1 gives
        // the asset trend 4 % fewer bytes than brotli's, in a time within the noise of it
        // (docs/bench-dashboard.md).
        .layer(
            tower_http::compression::CompressionLayer::new()
                .quality(tower_http::CompressionLevel::Precise(1)),
        );
    // Outermost, so that a browser's preflight is answered before the token check.
    let app = match cors(&state.cors_origins) {
        Some(layer) => app.layer(layer),
        None => app,
    };
    app.with_state(state)
}

/// The CORS policy for `--cors-origin`: those origins may read every route with a bearer
/// token (no cookies are used, so no credentials mode).
fn cors(origins: &[axum::http::HeaderValue]) -> Option<tower_http::cors::CorsLayer> {
    use axum::http::{header, HeaderName, Method};
    if origins.is_empty() {
        return None;
    }
    Some(
        tower_http::cors::CorsLayer::new()
            .allow_origin(tower_http::cors::AllowOrigin::list(origins.iter().cloned()))
            .allow_methods([Method::GET, Method::POST, Method::PATCH, Method::DELETE])
            .allow_headers([
                header::AUTHORIZATION,
                header::CONTENT_TYPE,
                header::CONTENT_ENCODING,
                HeaderName::from_static("idempotency-key"),
            ])
            .expose_headers([header::LOCATION, header::RETRY_AFTER])
            .max_age(std::time::Duration::from_secs(3600)),
    )
}

/// Records latency per route and logs each request.
async fn observe(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let start = Instant::now();
    let method = req.method().clone();
    let matched = req.extensions().get::<MatchedPath>().cloned();
    let route = matched.as_ref().map_or("unmatched", MatchedPath::as_str);
    let resp = next.run(req).await;
    let status = resp.status().as_u16();
    let seconds = start.elapsed().as_secs_f64();
    let method = method.as_str();
    state.metrics.observe_http(method, route, status, seconds);
    tracing::debug!(%method, %route, status, seconds, "request");
    resp.into_response()
}
