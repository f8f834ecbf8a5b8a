//! The store's interface: every operation the queue, the job kinds, the API and the data
//! directory use, as one object-safe trait that a database backend implements.
//!
//! The methods return boxed futures (`Pin<Box<dyn Future + Send>>`) rather than being
//! `async fn`s, because a trait with `async fn`s cannot be a `dyn` object; one allocation per
//! call is nothing beside a statement's round trip. Each future borrows its arguments for
//! `'a` and must be `Send`, so handlers and spawned tasks can hold it across `.await`.
//!
//! What a method promises is the backend-neutral part: the states a job moves through, the
//! fence by lease owner and attempt, what is written together (atomically) and what is read
//! from one snapshot. How (statements, locks, batching) is the backend's.

use std::sync::Arc;

use futures_util::future::BoxFuture;
use tokio::sync::Notify;

use super::error::StoreError;
use super::files::{FileReferences, PurgeableUpload};
use super::jobs::{
    CancelOutcome, ClaimLanes, Completion, FailAction, Heartbeat, JobFilter, JobRow, JobState,
    NewJob, QueueDepth,
};
use super::records::{
    AssetRow, ChannelRow, HistoryPoint, IdempotencyKey, NewRecord, Placement, RecordOrder,
    RecordRow, SubmitOutcome,
};

/// The answer of a store operation, once the backend has it.
pub type StoreFuture<'a, T> = BoxFuture<'a, Result<T, StoreError>>;

/// A database backend of the store.
///
/// The fenced operations (`heartbeat`, `fail`, `mark_cancelled`, `release`, `complete`)
/// apply only while the job is `running` under the lease of `owner` for attempt `attempt`:
/// a late worker (its lease expired, its job re-claimed) changes nothing.
pub trait Backend: Send + Sync + 'static {
    // The queue.

    /// Submits a job, optionally with its record (and the record's asset), under an optional
    /// Idempotency-Key, all in one transaction: the same key with the same fingerprint
    /// replays the first job, with another fingerprint it is a conflict.
    fn submit<'a>(
        &'a self,
        job: &'a NewJob,
        record: Option<&'a NewRecord>,
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome>;

    /// Submits a parent job with its children, under an optional Idempotency-Key (for the
    /// parent), in one transaction (a campaign fanned out into its scenarios).
    ///
    /// The parent is stored `running` without a lease: no claim takes it and no rescue
    /// touches it while it waits ([`JobRow::waits_for_children`]). The children are queued
    /// jobs naming it (`parent_id`). From then on every change of a child's state moves the
    /// parent in the same transaction:
    /// - its progress is the mean of the children's (a succeeded child counts 1), its
    ///   message the latest child's;
    /// - when the last child succeeds, the parent is queued, to be claimed like any job
    ///   and join its children's results ([`Backend::children_results`]);
    /// - when a child fails for good or ends cancelled, the parent ends the same way (a
    ///   failure with the child's error and `job_id`), and its other children are
    ///   cancelled (queued ones at once, running ones by request).
    ///
    /// Cancelling the waiting parent ([`Backend::request_cancel`]) cancels it at once, and
    /// its children as above. A parent and its children are deleted together.
    fn submit_family<'a>(
        &'a self,
        parent: &'a NewJob,
        children: &'a [NewJob],
        key: Option<&'a IdempotencyKey>,
    ) -> StoreFuture<'a, SubmitOutcome>;

    /// The inputs and results (JSON text; None for a child without a result) of the
    /// children of `parent`, oldest first, read from one snapshot.
    fn children_results<'a>(
        &'a self,
        parent: &'a str,
    ) -> StoreFuture<'a, Vec<(String, Option<String>)>>;

    /// Claims the next due job of the allowed lanes (highest priority, then earliest due,
    /// then oldest) under a lease of `lease_ms` for `owner`, counting an attempt; no two
    /// claims get the same job.
    fn claim<'a>(
        &'a self,
        owner: &'a str,
        lease_ms: i64,
        lanes: ClaimLanes,
    ) -> StoreFuture<'a, Option<JobRow>>;

    /// Completes a job (fenced) with its result and, for analyses, the record channels, in
    /// one transaction. Writes nothing when the lease was lost (a job never has two
    /// results), and cancels the job instead when a cancel was requested meanwhile (a
    /// deleted record's job ends there); channels of a deleted record are not written.
    fn complete<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        result: &'a serde_json::Value,
        channels: &'a [ChannelRow],
    ) -> StoreFuture<'a, Completion>;

    /// Extends the lease to `lease_ms` from now and records progress (clamped to [0, 1];
    /// `None` keeps the stored one), fenced; reports whether a cancel was requested.
    fn heartbeat<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        lease_ms: i64,
        progress: Option<(f64, &'a str)>,
    ) -> StoreFuture<'a, Heartbeat>;

    /// Fails an attempt (fenced): back to the queue or failed for good, with `error`. A job
    /// whose cancel was requested is cancelled instead of retried. False if the lease was
    /// lost.
    fn fail<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
        error: &'a serde_json::Value,
        action: FailAction,
    ) -> StoreFuture<'a, bool>;

    /// Marks a running job cancelled (fenced), after its worker stopped it.
    fn mark_cancelled<'a>(
        &'a self,
        id: &'a str,
        owner: &'a str,
        attempt: i64,
    ) -> StoreFuture<'a, bool>;

    /// Gives a running job back to the queue without counting the attempt (fenced; graceful
    /// shutdown).
    fn release<'a>(&'a self, id: &'a str, owner: &'a str, attempt: i64) -> StoreFuture<'a, bool>;

    /// Re-queues running jobs whose lease expired (their worker died), in one transaction:
    /// jobs out of attempts fail (kind `lease`), jobs whose cancel was requested are
    /// cancelled. Returns how many jobs were rescued.
    fn requeue_expired(&self) -> StoreFuture<'_, u64>;

    /// Cancels a queued job at once, or asks a running one to stop; the job as it is after.
    fn request_cancel<'a>(&'a self, id: &'a str) -> StoreFuture<'a, CancelOutcome>;

    /// Reads a job.
    fn get_job<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobRow>>;

    /// The state of a job, if it exists.
    fn job_state<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<JobState>>;

    /// Lists jobs newest first (by id), after the cursor (an id), at most `limit`.
    fn list_jobs<'a>(
        &'a self,
        filter: &'a JobFilter,
        before: Option<&'a str>,
        limit: i64,
    ) -> StoreFuture<'a, Vec<JobRow>>;

    /// Job counts of every state (zero for a state without jobs), in [`JobState::ALL`]'s
    /// order.
    fn count_by_state(&self) -> StoreFuture<'_, Vec<(JobState, i64)>>;

    /// Queued jobs in all and of `asset`, counting at most `cap` of each (the queue limits
    /// only need to know whether a limit is reached).
    fn queue_depth<'a>(&'a self, asset: Option<&'a str>, cap: i64) -> StoreFuture<'a, QueueDepth>;

    /// The result (JSON text) of a succeeded job.
    fn job_result<'a>(&'a self, id: &'a str) -> StoreFuture<'a, Option<String>>;

    // Assets and records.

    /// Assets with their record counts, by name.
    fn list_assets(&self) -> StoreFuture<'_, Vec<AssetRow>>;

    /// Whether the asset exists.
    fn asset_exists<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, bool>;

    /// Records of an asset in measurement order (oldest first, or newest first with
    /// [`RecordOrder::Newest`]), past the cursor (measurement time and record id) in that
    /// order, at most `limit`, with their channels but not the channels' reports (a
    /// listing shows none), which are `null`.
    fn list_records<'a>(
        &'a self,
        asset: &'a str,
        after: Option<(i64, String)>,
        limit: i64,
        order: RecordOrder,
    ) -> StoreFuture<'a, Vec<RecordRow>>;

    /// One record with its channels (and their reports), in position order.
    fn get_record<'a>(&'a self, asset: &'a str, id: &'a str) -> StoreFuture<'a, Option<RecordRow>>;

    /// Sets the baseline flag; false when there is no such record.
    fn set_baseline<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
        baseline: bool,
    ) -> StoreFuture<'a, bool>;

    /// Deletes a record (its channels and its job's result with it) and cancels its job if
    /// it has not finished (a queued one at once, a running one by request), in one
    /// transaction. Returns the files to remove, or None when there is no such record.
    fn delete_record<'a>(
        &'a self,
        asset: &'a str,
        id: &'a str,
    ) -> StoreFuture<'a, Option<Vec<String>>>;

    /// The analysed history of one channel of an asset, in (measured_at, id) order.
    fn history<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Vec<HistoryPoint>>;

    /// The latest analysed record of one channel of an asset (the last point of
    /// [`Backend::history`]).
    fn latest_point<'a>(
        &'a self,
        asset: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<HistoryPoint>>;

    /// Channels analysed for an asset, in first-seen (measurement) order.
    fn asset_channels<'a>(&'a self, asset: &'a str) -> StoreFuture<'a, Vec<String>>;

    /// Where a record being finished stands in one channel of its asset's stored history
    /// (in [`Backend::history`]'s order, the record itself left out): the variance prefix
    /// of the records before it, and the baseline records with their own prefixes. None
    /// when the record was deleted.
    fn placement<'a>(
        &'a self,
        asset: &'a str,
        record_id: &'a str,
        channel: &'a str,
    ) -> StoreFuture<'a, Option<Placement>>;

    // The data directory's files.

    /// Every reference a sweep needs, read from one snapshot.
    fn file_references(&self) -> StoreFuture<'_, FileReferences>;

    /// Whether a record exists with its upload kept.
    fn upload_is_live<'a>(&'a self, record_id: &'a str) -> StoreFuture<'a, bool>;

    /// Whether a spectra file of a record is referenced by one of its channels, or may still
    /// be (the record's analysis is queued or running).
    fn spectra_is_live<'a>(&'a self, record_id: &'a str, name: &'a str) -> StoreFuture<'a, bool>;

    /// Uploads of records whose analysis failed or was cancelled before `before_ms`, not yet
    /// removed, oldest first, at most `limit`.
    fn purgeable_uploads(
        &self,
        before_ms: i64,
        limit: i64,
    ) -> StoreFuture<'_, Vec<PurgeableUpload>>;

    /// Deletes jobs that finished before `before_ms` and have no record (their results and
    /// Idempotency-Keys go with them), at most `limit`; returns how many.
    fn delete_finished_jobs(&self, before_ms: i64, limit: i64) -> StoreFuture<'_, u64>;

    /// Marks a record's upload removed (before its files are: a crash in between leaves
    /// files that the sweep then removes).
    fn mark_upload_purged<'a>(&'a self, record_id: &'a str, at_ms: i64) -> StoreFuture<'a, ()>;

    // The backend itself.

    /// Whether the database answers (every connection set the backend keeps).
    fn ping(&self) -> BoxFuture<'_, bool>;

    /// Backend upkeep, run every 30 s by the queue's maintenance task (SQLite folds its
    /// write-ahead log back into the database). A no-op is a valid implementation.
    fn checkpoint(&self) -> StoreFuture<'_, ()>;

    /// Closes the connections (after any upkeep due at shutdown); later calls fail.
    fn close(&self) -> BoxFuture<'_, ()>;

    /// Wakes every waiter of `wake` (`notify_waiters`) whenever a job may have become
    /// claimable, by this process or another one using the same database (a submission, a
    /// retry, a release, the rescue of an expired lease), until the store is closed; an
    /// error if that cannot be started. A backend whose writers all live in this process
    /// has nothing to add to the queue's own wake-ups: the default does nothing (SQLite).
    /// The wake-ups may be spurious or late; the queue still polls.
    fn wake_on_new_jobs(&self, wake: Arc<Notify>) -> StoreFuture<'_, ()> {
        let _ = wake;
        Box::pin(async { Ok(()) })
    }
}
