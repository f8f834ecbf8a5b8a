//! Where each kind of file of the data directory lives.

use std::path::{Path, PathBuf};

/// The layout of a data directory.
#[derive(Debug, Clone)]
pub struct DataDir {
    root: PathBuf,
}

impl DataDir {
    /// The layout under `root`.
    pub fn new(root: impl Into<PathBuf>) -> DataDir {
        DataDir { root: root.into() }
    }

    /// The directory itself.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The database file.
    pub fn database(&self) -> PathBuf {
        self.root.join("motorgear.db")
    }

    /// Uploaded records.
    pub fn uploads(&self) -> PathBuf {
        self.root.join("uploads")
    }

    /// Spectra of analysed channels.
    pub fn spectra(&self) -> PathBuf {
        self.root.join("spectra")
    }

    /// Simulated series.
    pub fn simulations(&self) -> PathBuf {
        self.root.join("simulations")
    }

    /// The campaigns' scratch directories of earlier versions, which a kill could leave and
    /// only [`super::sweep`] still looks at: a campaign now analyses its scenarios in memory
    /// and writes nothing here, so the directory is no longer created.
    pub fn campaigns(&self) -> PathBuf {
        self.root.join("campaigns")
    }

    /// Copies of shared files fetched for one reader (`shared.rs`), when files are not
    /// local.
    pub fn scratch(&self) -> PathBuf {
        self.root.join("scratch")
    }

    /// Creates the directory and its sub-directories.
    pub fn create(&self) -> std::io::Result<()> {
        for d in [
            self.uploads(),
            self.spectra(),
            self.simulations(),
            self.scratch(),
        ] {
            std::fs::create_dir_all(d)?;
        }
        Ok(())
    }
}
