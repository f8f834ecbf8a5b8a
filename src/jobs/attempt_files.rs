//! The files an attempt wrote for its result, which the queue removes without knowing what
//! they are.

/// The files an attempt wrote for its result. The queue removes them without knowing what
/// they are: all of them when the job ends without this attempt's result stored, only the
/// attempt's own ones when the job belongs to another attempt now.
#[derive(Debug, Default)]
pub struct AttemptFiles {
    /// Files of this attempt only, by channel position (the spectra of an analysed record):
    /// another attempt of the same job never writes or removes them.
    pub(super) own: Vec<Option<String>>,
    /// Files every attempt of the job writes alike ([`super::shared_files`]).
    pub(super) shared: Vec<String>,
}

impl AttemptFiles {
    /// Removes every file of the attempt (its result was not stored).
    pub fn remove_all(&self) {
        remove_files(self.own.iter().flatten().chain(self.shared.iter()));
    }

    /// Every file of the attempt (to publish them once written).
    pub fn all(&self) -> impl Iterator<Item = &String> {
        self.own.iter().flatten().chain(self.shared.iter())
    }

    /// Removes the files of this attempt only: the job belongs to another attempt, which
    /// owns the shared ones.
    pub fn remove_own(&self) {
        remove_files(self.own.iter().flatten());
    }
}

/// Removes files (missing ones are fine), logging other failures: a file left behind is
/// swept by the data directory's orphan sweep, so it is worth a warning, not a failed job.
pub(super) fn remove_files<'a>(paths: impl IntoIterator<Item = &'a String>) {
    for p in paths {
        match std::fs::remove_file(p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => tracing::warn!(file = %p, error = %e, "could not remove a file"),
        }
    }
}
