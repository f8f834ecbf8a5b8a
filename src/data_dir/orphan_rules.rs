//! What makes a file of the data directory (or a shared file, by its key) an orphan: its
//! kind from its place and name, and whether the stored rows still want it (the rules are
//! listed in [`super::sweep`]). Used by the sweep of the data directory and by that of the
//! shared files ([`super::shared_sweep`]).

use crate::store::files::FileReferences;
use crate::store::{JobState, Store, StoreError};

/// Why a file might be an orphan, from its place and name.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Entry {
    /// An upload being written (`uploads/*.part`).
    Partial,
    /// A record's upload.
    Upload { record: String },
    /// A record's spectra.
    Spectra { record: String, name: String },
    /// A simulation's series (`partial`: still being written).
    Series { job: String, partial: bool },
    /// A campaign's scratch directory (earlier versions).
    Campaign { job: String },
}

/// The id before the first `.` (uploads, series, campaigns).
fn stem(name: &str) -> &str {
    name.split('.').next().unwrap_or(name)
}

/// The record id of a spectra file name: a UUID is 36 characters, then `-`.
fn spectra_record(name: &str) -> Option<&str> {
    let id = name.get(..36)?;
    (name.as_bytes().get(36) == Some(&b'-') && name.ends_with(".json")).then_some(id)
}

pub(super) fn classify(dir: &str, name: &str, is_dir: bool) -> Option<Entry> {
    match (dir, is_dir) {
        ("uploads", false) if name.ends_with(".part") => Some(Entry::Partial),
        ("uploads", false) if name.ends_with(".csv") => Some(Entry::Upload {
            record: stem(name).to_string(),
        }),
        ("spectra", false) => spectra_record(name).map(|r| Entry::Spectra {
            record: r.to_string(),
            name: name.to_string(),
        }),
        ("simulations", false) if name.ends_with(".partial") => Some(Entry::Series {
            job: stem(name).to_string(),
            partial: true,
        }),
        ("simulations", false) if name.ends_with(".csv") => Some(Entry::Series {
            job: stem(name).to_string(),
            partial: false,
        }),
        ("campaigns", true) => Some(Entry::Campaign {
            job: name.to_string(),
        }),
        _ => None,
    }
}

/// Whether the snapshot already shows the entry alive (jobs' files are always looked up).
pub(super) fn alive_in(refs: &FileReferences, e: &Entry) -> bool {
    match e {
        Entry::Partial => false,
        Entry::Upload { record } => refs.live_uploads.contains(record),
        Entry::Spectra { record, name } => {
            refs.spectra_names.contains(name) || refs.records_in_flight.contains(record)
        }
        Entry::Series { .. } | Entry::Campaign { .. } => false,
    }
}

/// The second look, just before removing.
pub(super) async fn alive_now(store: &Store, e: &Entry) -> Result<bool, StoreError> {
    let in_flight = |s: Option<JobState>| matches!(s, Some(JobState::Queued | JobState::Running));
    Ok(match e {
        Entry::Partial => false,
        Entry::Upload { record } => store.upload_is_live(record).await?,
        Entry::Spectra { record, name } => store.spectra_is_live(record, name).await?,
        Entry::Series { job, partial } => {
            let s = store.job_state(job).await?;
            in_flight(s) || (!partial && s == Some(JobState::Succeeded))
        }
        Entry::Campaign { job } => in_flight(store.job_state(job).await?),
    })
}
