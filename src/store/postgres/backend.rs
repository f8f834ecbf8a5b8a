//! [`PgBackend`]: the store's interface on PostgreSQL, each operation handed to the module
//! that holds its statements.

use std::sync::{Arc, Mutex};

use futures_util::future::BoxFuture;
use sqlx::postgres::PgPool;
use tokio::sync::Notify;
use tokio::task::AbortHandle;

use super::{
    claim, completion, connect, family, files, jobs, listener, placement, records, submission,
};
use crate::store::backend::{Backend, StoreFuture};
use crate::store::durability::Durability;
use crate::store::error::StoreError;
use crate::store::files::{FileReferences, PurgeableUpload};
use crate::store::jobs::{
    CancelOutcome, ClaimLanes, Completion, FailAction, Heartbeat, JobFilter, JobRow, JobState,
    NewJob, QueueDepth,
};
use crate::store::records::{
    AssetRow, ChannelRow, HistoryPoint, IdempotencyKey, NewRecord, Placement, RecordOrder,
    RecordRow, SubmitOutcome,
};

/// Answers whether a connection is alive.
const PING: &str = "SELECT 1";

/// The store on one PostgreSQL database.
pub(crate) struct PgBackend {
    /// The operations' connections.
    pool: PgPool,
    /// The listeners' connection ([`listener::pool`]).
    listen_pool: PgPool,
    /// The wake-up tasks started ([`Backend::wake_on_new_jobs`]), stopped at close.
    listeners: Mutex<Vec<AbortHandle>>,
}

impl PgBackend {
    /// Connects to the database of `url` (a `postgres://` or `postgresql://` URL), migrates
    /// it (under an advisory lock, so processes starting together are safe) and opens a
    /// pool of `connections` (at least one). An unreachable server fails within a few
    /// seconds, naming its address and the cause.
    pub(crate) async fn connect(
        url: &str,
        durability: Durability,
        connections: u32,
    ) -> Result<PgBackend, StoreError> {
        let options = connect::options(url, durability)?;
        connect::migrate(&options).await?;
        Ok(PgBackend {
            pool: connect::pool(options.clone(), connections),
            listen_pool: listener::pool(options),
            listeners: Mutex::new(Vec::new()),
        })
    }

    /// The operations' pool: the shared files' ([`crate::store::PgSharedFiles`]), and the
    /// tests' that look at the rows themselves.
    pub(crate) fn pool(&self) -> &PgPool {
        &self.pool
    }
}

impl Backend for PgBackend {
    fn submit<'a>(
        &'a self,
        job: &'a NewJob,
        record: Option<&'a NewRecord>,
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome> {
        Box::pin(submission::submit(&self.pool, job, record, key))
    }

    fn submit_family<'a>(
        &'a self,
        parent: &'a NewJob,
        children: &'a [NewJob],
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome> {
        Box::pin(family::submit_family(&self.pool, parent, children, key))
    }

    fn children_results<'a>(
        &'a self,
        parent: &'a str,
    ) -> StoreFuture<'a, Vec<(String, Option<String>)>> {
        Box::pin(family::children_results(&self.pool, parent))
    }

    fn claim<'a>(
        &'a self,
        owner: &'a str,
        lease_ms: i64,
        lanes: ClaimLanes,
    ) -> StoreFuture<'a, Option<JobRow>> {
        Box::pin(claim::claim(&self.pool, owner, lease_ms, lanes))
    }

    fn complete<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        result: &'a serde_json::Value,
        channels: &'a [ChannelRow],
    ) -> StoreFuture<'a, Completion> {
        Box::pin(completion::complete(
            &self.pool, id, owner, attempt, result, channels,
        ))
    }

    fn heartbeat<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        lease_ms: i64,
        progress: Option<(f64, &'a str)>,
    ) -> StoreFuture<'a, Heartbeat> {
        Box::pin(jobs::heartbeat(
            &self.pool, id, owner, attempt, lease_ms, progress,
        ))
    }

    fn fail<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        error: &'a serde_json::Value,
        action: FailAction,
    ) -> StoreFuture<'a, bool> {
        Box::pin(jobs::fail(&self.pool, id, owner, attempt, error, action))
    }

    fn mark_cancelled<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
    ) -> StoreFuture<'a, bool> {
        Box::pin(jobs::mark_cancelled(&self.pool, id, owner, attempt))
    }

    fn release<'a>(&'a self, id: &'a str, owner: &'a str, attempt: i64) -> StoreFuture<'a, bool> {
        Box::pin(jobs::release(&self.pool, id, owner, attempt))
    }

    fn requeue_expired(&self) -> StoreFuture<'_, u64> {
        Box::pin(jobs::requeue_expired(&self.pool))
    }

    fn request_cancel<'a>(&'a self, id: &'a str) -> StoreFuture<'a, CancelOutcome> {
        Box::pin(jobs::request_cancel(&self.pool, id))
    }

    fn get_job<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobRow>> {
        Box::pin(jobs::get_job(&self.pool, id))
    }

    fn job_state<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobState>> {
        Box::pin(jobs::job_state(&self.pool, id))
    }

    fn list_jobs<'a>(
        &'a self,
        filter: &'a JobFilter,
        before: Option<&'a str>,
        limit: i64,
    ) -> StoreFuture<'a, Vec<JobRow>> {
        Box::pin(jobs::list_jobs(&self.pool, filter, before, limit))
    }

    fn count_by_state(&self) -> StoreFuture<'_, Vec<(JobState, i64)>> {
        Box::pin(jobs::count_by_state(&self.pool))
    }

    fn queue_depth<'a>(&'a self, asset: Option<&'a str>, cap: i64) -> StoreFuture<'a, QueueDepth> {
        Box::pin(jobs::queue_depth(&self.pool, asset, cap))
    }

    fn job_result<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<String>> {
        Box::pin(jobs::job_result(&self.pool, id))
    }

    fn list_assets(&self) -> StoreFuture<'_, Vec<AssetRow>> {
        Box::pin(records::list_assets(&self.pool))
    }

    fn asset_exists<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(records::asset_exists(&self.pool, asset))
    }

    fn list_records<'a>(
        &'a self,
        asset: &'a str,
        after: Option<(i64, String)>,
        limit: i64,
        order: RecordOrder,
    ) -> StoreFuture<'a, Vec<RecordRow>> {
        Box::pin(records::list_records(
            &self.pool, asset, after, limit, order,
        ))
    }

    fn get_record<'a>(&'a self, asset: &'a str, id: &'a str) -> StoreFuture<'a, Option<RecordRow>> {
        Box::pin(records::get_record(&self.pool, asset, id))
    }

    fn set_baseline<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
        baseline: bool,
    ) -> StoreFuture<'a, bool> {
        Box::pin(records::set_baseline(&self.pool, asset, id, baseline))
    }

    fn delete_record<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
    ) -> StoreFuture<'a, Option<Vec<String>>> {
        Box::pin(records::delete_record(&self.pool, asset, id))
    }

    fn history<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Vec<HistoryPoint>> {
        Box::pin(records::history(&self.pool, asset, channel))
    }

    fn latest_point<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<HistoryPoint>> {
        Box::pin(records::latest_point(&self.pool, asset, channel))
    }

    fn asset_channels<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, Vec<String>> {
        Box::pin(records::asset_channels(&self.pool, asset))
    }

    fn placement<'a>(
        &'a self,
        asset: &'a str,
        record_id: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<Placement>> {
        Box::pin(placement::placement(&self.pool, asset, record_id, channel))
    }

    fn file_references(&self) -> StoreFuture<'_, FileReferences> {
        Box::pin(files::file_references(&self.pool))
    }

    fn upload_is_live<'a>(&'a self, record_id: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(files::upload_is_live(&self.pool, record_id))
    }

    fn spectra_is_live<'a>(&'a self, record_id: &'a str, name: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(files::spectra_is_live(&self.pool, record_id, name))
    }

    fn purgeable_uploads(
        &self,
        before_ms: i64,
        limit: i64,
    ) -> StoreFuture<'_, Vec<PurgeableUpload>> {
        Box::pin(files::purgeable_uploads(&self.pool, before_ms, limit))
    }

    fn delete_finished_jobs(&self, before_ms: i64, limit: i64) -> StoreFuture<'_, u64> {
        Box::pin(files::delete_finished_jobs(&self.pool, before_ms, limit))
    }

    fn mark_upload_purged<'a>(&'a self, record_id: &'a str, at_ms: i64) -> StoreFuture<'a, ()> {
        Box::pin(files::mark_upload_purged(&self.pool, record_id, at_ms))
    }

    fn ping(&self) -> BoxFuture<'_, bool> {
        Box::pin(async move { sqlx::query(PING).execute(&self.pool).await.is_ok() })
    }

    /// Nothing to do: PostgreSQL's own background processes checkpoint and vacuum.
    fn checkpoint(&self) -> StoreFuture<'_, ()> {
        Box::pin(async { Ok(()) })
    }

    fn close(&self) -> BoxFuture<'_, ()> {
        Box::pin(async move {
            let listeners =
                std::mem::take(&mut *self.listeners.lock().unwrap_or_else(|e| e.into_inner()));
            for l in listeners {
                l.abort();
            }
            self.listen_pool.close().await;
            self.pool.close().await;
        })
    }

    fn wake_on_new_jobs(&self, wake: Arc<Notify>) -> StoreFuture<'_, ()> {
        Box::pin(async move {
            let task = listener::start(self.listen_pool.clone(), wake).await?;
            self.listeners
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(task);
            Ok(())
        })
    }
}
