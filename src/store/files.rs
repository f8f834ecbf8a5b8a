//! What the stored rows say about the data directory's files: which are still referenced
//! (for the orphan sweep) and which uploads the retention rule may remove.

use std::collections::HashSet;

/// The references of the stored rows, read at once for a sweep.
#[derive(Debug, Clone, Default)]
pub struct FileReferences {
    /// Records whose upload is kept (not removed by the retention rule).
    pub live_uploads: HashSet<String>,
    /// File names (without directory) of the spectra the channels reference.
    pub spectra_names: HashSet<String>,
    /// Records whose analysis is queued or running (their spectra are being written).
    pub records_in_flight: HashSet<String>,
}

/// An upload the retention rule may remove.
#[derive(Debug, Clone, PartialEq)]
pub struct PurgeableUpload {
    /// The record.
    pub record_id: String,
    /// Its files.
    pub files: Vec<String>,
}

/// The file name of a stored path, as text.
pub fn file_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_of_stored_paths() {
        assert_eq!(file_name("data/spectra/r-a1-0.json"), "r-a1-0.json");
        assert_eq!(file_name("/abs/x.csv"), "x.csv");
        assert_eq!(file_name("bare"), "bare");
    }
}
