//! The service's durable store: the job queue and the asset records, behind one interface.
//!
//! - [`Backend`] (`backend.rs`) is every operation the rest of the program uses, as one
//!   object-safe trait with boxed futures; a database backend implements it.
//! - `family.rs` decides what a child job's change of state does to its parent (a
//!   fanned-out campaign), for every backend.
//! - [`Store`] (`handle.rs`) is a cheap `Clone` handle over `Arc<dyn Backend>` that
//!   dereferences to the trait. Callers keep writing `store.claim(..).await`, and each
//!   operation's signature and documentation are written once, in the trait, instead of a
//!   third time in forwarding methods on the handle. [`Store::connect`] opens the database
//!   a [`DatabaseUrl`] names (SQLite or PostgreSQL), [`Store::open`] a SQLite file;
//!   [`Store::with_backend`] takes any other backend.
//! - The types the operations take and return ([`jobs`], [`records`], [`files`]), the error
//!   ([`StoreError`]), the clock ([`now_ms`]) and [`Durability`] are backend-neutral: no
//!   module outside `store/` names a database type.
//! - `sqlite/` is the SQLite backend: its pools, its group commit, and all its SQL.
//! - `postgres/` is the PostgreSQL backend: its pool, its migrations' lock, its listener
//!   of new jobs, and all its SQL.
//!
//! The modules import one another in one direction only: the neutral modules nothing of the
//! store, the trait the neutral types, each backend the trait and the neutral types,
//! the handle the trait and the backends; this file only re-exports.

mod backend;
mod clock;
mod database_url;
mod durability;
mod error;
mod family;
pub mod files;
mod handle;
pub mod jobs;
mod postgres;
mod postgres_files;
pub mod records;
mod shared_files;
mod sqlite;

pub use backend::{Backend, StoreFuture};
pub use clock::now_ms;
pub use database_url::{DatabaseUrl, DatabaseUrlError, PostgresUrl};
pub use durability::Durability;
pub use error::StoreError;
pub use handle::Store;
pub use jobs::{
    CancelOutcome, ClaimLanes, Completion, FailAction, Heartbeat, JobFilter, JobRow, JobState,
    NewJob, QueueDepth,
};
pub use postgres_files::PgSharedFiles;
pub use records::{
    AssetRow, BaselineRow, ChannelPlacement, ChannelRow, HistoryPoint, IdempotencyKey, NewRecord,
    Placement, RecordOrder, RecordRow, SubmitOutcome,
};
pub use shared_files::{LocalFiles, SharedFiles};

#[cfg(test)]
mod pg_test_db;
#[cfg(test)]
mod tests;
