//! A claimed job's input with its files where this process can read them
//! ([`crate::jobs::relocate`]): when files are not local (PostgreSQL), each file the job
//! reads is fetched into the scratch directory for the attempt's duration, and each file it
//! writes goes to this process's own data directory (published by the settler).

use std::collections::HashMap;

use crate::data_dir::shared::{self, LocalCopy, SharedError};
use crate::data_dir::DataDir;
use crate::jobs::relocate::{input_files, relocate};
use crate::jobs::{JobError, JobKind};
use crate::store::Store;

/// The input to run, and the copies it reads (removed when dropped, after the attempt).
pub(crate) struct LocalInput {
    pub input: String,
    /// Held for the attempt's duration.
    pub copies: Vec<LocalCopy>,
}

/// The input of a job as this process runs it.
pub(crate) async fn local_input(
    store: &Store,
    dir: &DataDir,
    kind: JobKind,
    input: &str,
) -> Result<LocalInput, JobError> {
    if store.shared_files().is_local() {
        return Ok(LocalInput {
            input: input.to_string(),
            copies: Vec::new(),
        });
    }
    let mut fetched = HashMap::new();
    let mut copies = Vec::new();
    for stored in input_files(kind, input) {
        let copy = shared::local_copy(store, dir, &stored)
            .await
            .map_err(|e| match e {
                SharedError::Missing(f) => JobError::Invalid(format!(
                    "the uploaded file {f} is gone (deleted with its record?)"
                )),
                e => JobError::Transient(format!("fetching the upload: {e}")),
            })?;
        fetched.insert(stored, copy.path().to_string_lossy().into_owned());
        copies.push(copy);
    }
    let root = dir.root().to_path_buf();
    let local = |p: &str| -> String {
        if let Some(f) = fetched.get(p) {
            return f.clone();
        }
        // A file the job writes: in this process's own data directory, same key.
        match shared::key_of(p) {
            Some(key) => root.join(key).to_string_lossy().into_owned(),
            None => p.to_string(),
        }
    };
    Ok(LocalInput {
        input: relocate(kind, input, &local)?,
        copies,
    })
}
