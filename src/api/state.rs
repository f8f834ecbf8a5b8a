//! The state every handler shares.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use tokio::sync::Notify;

use crate::data_dir::DataDir;
use crate::metrics::Metrics;
use crate::store::Store;

use super::slow_body::BodyRate;
use super::thresholds::Thresholds;
use super::tokens::Tokens;

/// Shared state of the handlers: one allocation shared by reference count, since axum
/// clones the state for every extractor of every request.
#[derive(Clone)]
pub struct AppState(Arc<AppShared>);

impl AppState {
    /// Wraps the shared state.
    pub fn new(shared: AppShared) -> AppState {
        AppState(Arc::new(shared))
    }
}

impl std::ops::Deref for AppState {
    type Target = AppShared;
    fn deref(&self) -> &AppShared {
        &self.0
    }
}

/// What the handlers share.
pub struct AppShared {
    /// The store.
    pub store: Store,
    /// Data directory (uploads, spectra).
    pub data: DataDir,
    /// Wakes idle workers after a submission.
    pub notify: Arc<Notify>,
    /// Metrics registry.
    pub metrics: Arc<Metrics>,
    /// Bearer tokens.
    pub tokens: Tokens,
    /// Upload body limit (bytes).
    pub body_limit: u64,
    /// The minimum rate of request bodies.
    pub body_rate: BodyRate,
    /// Limits on new work.
    pub admission: Admission,
    /// IRatio levels of an asset's status.
    pub thresholds: Thresholds,
    /// Whether `/v1/test-jobs` is enabled.
    pub test_jobs: bool,
    /// Cleared when shutting down (readiness).
    pub ready: Arc<AtomicBool>,
    /// Most assets `/metrics` exports indicators of.
    pub metrics_max_assets: usize,
    /// Origins allowed to call the API from a browser (CORS).
    pub cors_origins: Vec<axum::http::HeaderValue>,
    /// Whether the API is served; a worker process (`serve --role worker`) serves only
    /// [`super::WORKER_ROUTES`].
    pub api_routes: bool,
}

/// The limits on new work ([`super::admission`]).
#[derive(Debug, Clone, Copy)]
pub struct Admission {
    /// Most queued jobs in all.
    pub max_queued: i64,
    /// Most queued jobs of one asset.
    pub max_queued_per_asset: i64,
    /// Free bytes the disk must keep.
    pub min_free_space: u64,
}
