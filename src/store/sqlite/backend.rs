//! [`SqliteBackend`]: the store's interface on SQLite, each operation handed to the module
//! that holds its statements (the hot writes to the group-commit task).

use std::path::Path;

use futures_util::future::BoxFuture;

use super::batch::Batcher;
use super::pools::Pools;
use super::{family, files, jobs, placement, records};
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

/// The store on one SQLite file.
pub(crate) struct SqliteBackend {
    db: Pools,
    batcher: Batcher,
}

impl SqliteBackend {
    /// Opens (creating if needed) and migrates the database file, and starts the
    /// group-commit task.
    pub(crate) async fn open(
        path: &Path,
        durability: Durability,
        readers: u32,
    ) -> Result<SqliteBackend, StoreError> {
        let db = Pools::open(path, durability, readers).await?;
        let batcher = Batcher::start(db.writer().clone());
        Ok(SqliteBackend { db, batcher })
    }

    /// Runs one statement on the writer (tests inject triggers that make a write fail).
    #[cfg(test)]
    pub(crate) async fn run_sql(&self, sql: &str) -> Result<(), StoreError> {
        sqlx::query(sqlx::AssertSqlSafe(sql.to_string()))
            .execute(self.db.writer())
            .await?;
        Ok(())
    }

    /// The connections, for the tests of their settings.
    #[cfg(test)]
    pub(super) fn pools(&self) -> &Pools {
        &self.db
    }
}

impl Backend for SqliteBackend {
    fn submit<'a>(
        &'a self,
        job: &'a NewJob,
        record: Option<&'a NewRecord>,
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome> {
        Box::pin(self.batcher.submit(job, record, key))
    }

    fn submit_family<'a>(
        &'a self,
        parent: &'a NewJob,
        children: &'a [NewJob],
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome> {
        Box::pin(family::submit_family(&self.db, parent, children, key))
    }

    fn children_results<'a>(
        &'a self,
        parent: &'a str,
    ) -> StoreFuture<'a, Vec<(String, Option<String>)>> {
        Box::pin(family::children_results(&self.db, parent))
    }

    fn claim<'a>(
        &'a self,
        owner: &'a str,
        lease_ms: i64,
        lanes: ClaimLanes,
    ) -> StoreFuture<'a, Option<JobRow>> {
        Box::pin(self.batcher.claim(owner, lease_ms, lanes))
    }

    fn complete<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        result: &'a serde_json::Value,
        channels: &'a [ChannelRow],
    ) -> StoreFuture<'a, Completion> {
        Box::pin(self.batcher.complete(id, owner, attempt, result, channels))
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
            &self.db, id, owner, attempt, lease_ms, progress,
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
        Box::pin(jobs::fail(&self.db, id, owner, attempt, error, action))
    }

    fn mark_cancelled<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
    ) -> StoreFuture<'a, bool> {
        Box::pin(jobs::mark_cancelled(&self.db, id, owner, attempt))
    }

    fn release<'a>(&'a self, id: &'a str, owner: &'a str, attempt: i64) -> StoreFuture<'a, bool> {
        Box::pin(jobs::release(&self.db, id, owner, attempt))
    }

    fn requeue_expired(&self) -> StoreFuture<'_, u64> {
        Box::pin(jobs::requeue_expired(&self.db))
    }

    fn request_cancel<'a>(&'a self, id: &'a str) -> StoreFuture<'a, CancelOutcome> {
        Box::pin(jobs::request_cancel(&self.db, id))
    }

    fn get_job<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobRow>> {
        Box::pin(jobs::get_job(&self.db, id))
    }

    fn job_state<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobState>> {
        Box::pin(jobs::job_state(&self.db, id))
    }

    fn list_jobs<'a>(
        &'a self,
        filter: &'a JobFilter,
        before: Option<&'a str>,
        limit: i64,
    ) -> StoreFuture<'a, Vec<JobRow>> {
        Box::pin(jobs::list_jobs(&self.db, filter, before, limit))
    }

    fn count_by_state(&self) -> StoreFuture<'_, Vec<(JobState, i64)>> {
        Box::pin(jobs::count_by_state(&self.db))
    }

    fn queue_depth<'a>(&'a self, asset: Option<&'a str>, cap: i64) -> StoreFuture<'a, QueueDepth> {
        Box::pin(jobs::queue_depth(&self.db, asset, cap))
    }

    fn job_result<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<String>> {
        Box::pin(jobs::job_result(&self.db, id))
    }

    fn list_assets(&self) -> StoreFuture<'_, Vec<AssetRow>> {
        Box::pin(records::list_assets(&self.db))
    }

    fn asset_exists<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(records::asset_exists(&self.db, asset))
    }

    fn list_records<'a>(
        &'a self,
        asset: &'a str,
        after: Option<(i64, String)>,
        limit: i64,
        order: RecordOrder,
    ) -> StoreFuture<'a, Vec<RecordRow>> {
        Box::pin(records::list_records(&self.db, asset, after, limit, order))
    }

    fn get_record<'a>(&'a self, asset: &'a str, id: &'a str) -> StoreFuture<'a, Option<RecordRow>> {
        Box::pin(records::get_record(&self.db, asset, id))
    }

    fn set_baseline<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
        baseline: bool,
    ) -> StoreFuture<'a, bool> {
        Box::pin(records::set_baseline(&self.db, asset, id, baseline))
    }

    fn delete_record<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
    ) -> StoreFuture<'a, Option<Vec<String>>> {
        Box::pin(records::delete_record(&self.db, asset, id))
    }

    fn history<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Vec<HistoryPoint>> {
        Box::pin(records::history(&self.db, asset, channel))
    }

    fn latest_point<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<HistoryPoint>> {
        Box::pin(records::latest_point(&self.db, asset, channel))
    }

    fn asset_channels<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, Vec<String>> {
        Box::pin(records::asset_channels(&self.db, asset))
    }

    fn placement<'a>(
        &'a self,
        asset: &'a str,
        record_id: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<Placement>> {
        Box::pin(placement::placement(&self.db, asset, record_id, channel))
    }

    fn file_references(&self) -> StoreFuture<'_, FileReferences> {
        Box::pin(files::file_references(&self.db))
    }

    fn upload_is_live<'a>(&'a self, record_id: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(files::upload_is_live(&self.db, record_id))
    }

    fn spectra_is_live<'a>(&'a self, record_id: &'a str, name: &'a str) -> StoreFuture<'a, bool> {
        Box::pin(files::spectra_is_live(&self.db, record_id, name))
    }

    fn purgeable_uploads(
        &self,
        before_ms: i64,
        limit: i64,
    ) -> StoreFuture<'_, Vec<PurgeableUpload>> {
        Box::pin(files::purgeable_uploads(&self.db, before_ms, limit))
    }

    fn delete_finished_jobs(&self, before_ms: i64, limit: i64) -> StoreFuture<'_, u64> {
        Box::pin(files::delete_finished_jobs(&self.db, before_ms, limit))
    }

    fn mark_upload_purged<'a>(&'a self, record_id: &'a str, at_ms: i64) -> StoreFuture<'a, ()> {
        Box::pin(files::mark_upload_purged(&self.db, record_id, at_ms))
    }

    fn ping(&self) -> BoxFuture<'_, bool> {
        Box::pin(self.db.ping())
    }

    /// Folds the WAL back into the database and truncates it (long-lived readers can starve
    /// SQLite's passive auto-checkpoint).
    fn checkpoint(&self) -> StoreFuture<'_, ()> {
        Box::pin(self.db.checkpoint())
    }

    fn close(&self) -> BoxFuture<'_, ()> {
        Box::pin(self.db.close())
    }
}
