//! The service's data directory: where each kind of file lives, what is still referenced,
//! and the upkeep that keeps it bounded.
//!
//! ```text
//! motorgear.db (+ -wal, -shm)   the store
//! uploads/{record}.csv          an uploaded record (and {record}.encoder.csv)
//! uploads/*.part                an upload being received (locked by its writer)
//! spectra/{record}-a{attempt}-{position}.json   a channel's spectra
//! simulations/{job}.csv         a simulation's series (*.partial while it is written)
//! campaigns/{job}/              left by earlier versions (a campaign writes no file)
//! scratch/{uuid}/               a shared file fetched for one reader (PostgreSQL only)
//! ```
//!
//! With PostgreSQL the files another process needs live in the database ([`shared`]), and
//! this directory holds only scratch files: each is removed once published or read.
//!
//! [`sweep`] removes what no row references (left by `kill -9`, a crash, or a delete whose
//! file removal failed); [`retention`] removes the uploads of records whose analysis failed
//! or was cancelled, after a while; [`free_space`] refuses uploads before the disk fills.

pub mod file_lock;
pub mod free_space;
mod layout;
mod orphan_rules;
pub mod retention;
pub mod shared;
mod shared_sweep;
pub mod sweep;

pub use layout::DataDir;

/// Starts the upkeep: every `interval`, the retention rule then the orphan sweep.
pub fn spawn_upkeep(
    store: crate::store::Store,
    dir: DataDir,
    keep: retention::Retention,
    interval: std::time::Duration,
    mut shutdown: tokio::sync::watch::Receiver<bool>,
) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(interval);
        // The start-up sweep has just run.
        tick.tick().await;
        loop {
            tokio::select! {
                _ = tick.tick() => {}
                _ = shutdown.changed() => break,
            }
            match retention::apply(&store, keep).await {
                Ok(r) if r.records > 0 || r.jobs > 0 => tracing::info!(
                    records = r.records,
                    bytes = r.bytes,
                    jobs = r.jobs,
                    "removed uploads of failed or cancelled records, and finished jobs without a record, past their retention"
                ),
                Ok(_) => {}
                Err(e) => tracing::error!(error = %e, "the retention rule failed"),
            }
            match sweep::sweep(&store, &dir).await {
                Ok(report) => sweep::log_report(&report),
                Err(e) => tracing::error!(error = %e, "the data directory's sweep failed"),
            }
        }
    })
}
