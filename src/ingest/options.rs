//! The reader's options, and the bounds every reader of the module applies.

use super::error::IngestErrorKind;

/// Default size of the blocks the file is read in: 4 MiB.
pub const DEFAULT_BLOCK_SIZE: usize = 4 << 20;

/// Longest line accepted (header or data), in bytes: 64 MiB.
pub const MAX_LINE_BYTES: usize = 64 << 20;

/// Options of the reader.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadOptions {
    /// Field delimiter: an ASCII byte other than `"`, `\r` and `\n`. Default `b','`.
    pub delimiter: u8,
    /// Number of parsing threads; 0 means `std::thread::available_parallelism()`.
    pub threads: usize,
    /// Size of the blocks the file is read in, in bytes (a block grows to hold a
    /// line longer than this). Default [`DEFAULT_BLOCK_SIZE`]; 0 is taken as 1.
    pub block_size: usize,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            delimiter: b',',
            threads: 0,
            block_size: DEFAULT_BLOCK_SIZE,
        }
    }
}

impl ReadOptions {
    /// Checks the options, returning the reason they are unusable.
    pub(super) fn validate(&self) -> Result<(), IngestErrorKind> {
        let d = self.delimiter;
        if !d.is_ascii() || matches!(d, b'"' | b'\r' | b'\n') {
            return Err(IngestErrorKind::InvalidOptions(format!(
                "the delimiter must be an ASCII character other than a double quote or a \
                 line end, not {:?}",
                char::from(d)
            )));
        }
        Ok(())
    }

    /// The number of worker threads to use.
    pub(super) fn worker_count(&self) -> usize {
        let n = if self.threads == 0 {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        } else {
            self.threads
        };
        n.clamp(1, 256)
    }

    /// The block size to use (at least 1 byte).
    pub(super) fn effective_block_size(&self) -> usize {
        self.block_size.max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_options() {
        let o = ReadOptions::default();
        assert_eq!(o.delimiter, b',');
        assert_eq!(o.threads, 0);
        assert_eq!(o.block_size, 4 * 1024 * 1024);
        assert!(o.worker_count() >= 1);
        assert!(o.validate().is_ok());
    }

    #[test]
    fn invalid_delimiters_are_rejected() {
        for d in [b'"', b'\n', b'\r', 0xC3] {
            let o = ReadOptions {
                delimiter: d,
                ..ReadOptions::default()
            };
            assert!(matches!(
                o.validate(),
                Err(IngestErrorKind::InvalidOptions(_))
            ));
        }
        let o = ReadOptions {
            delimiter: b'\t',
            block_size: 0,
            ..ReadOptions::default()
        };
        assert!(o.validate().is_ok());
        assert_eq!(o.effective_block_size(), 1);
    }
}
