//! Streaming, parallel ingest of numeric CSV files (rig records of vibration and
//! encoder data).
//!
//! [`read_columns`] extracts a few named columns of a CSV file as `Vec<f64>`. The
//! file is read in blocks (see [`ReadOptions::block_size`]) cut at line ends; worker
//! threads parse the blocks in parallel and the results are merged in file order,
//! so memory stays bounded by the decoded selected columns plus a few blocks.
//! Every error carries the file name, the 1-based line (the header is line 1) and,
//! where it applies, the column ([`IngestError`]).
//!
//! Format accepted:
//! - the first line is the header (a UTF-8 BOM is stripped; names may be quoted
//!   as in any CSV file and are trimmed);
//! - every data line has as many fields as the header;
//! - cells of the selected columns are numbers as accepted by `str::parse::<f64>`,
//!   finite, optionally surrounded by spaces/tabs and optionally wrapped in double
//!   quotes; cells of the other columns are not looked at;
//! - line ends are `\n` or `\r\n`; blank lines are allowed only at the end.
//!
//! [`uniform_time`] then checks that a time column is a uniform sampling grid.

mod block;
mod cell;
mod error;
mod header;
mod numeric_csv;
mod pipeline;
mod time_base;

pub use error::{ColumnRef, IngestError, IngestErrorKind};
pub use header::{read_header, read_header_from};
pub use numeric_csv::{read_columns, read_columns_from, Column, ColumnTable};
pub use time_base::{uniform_time, TimeBase};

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
    fn validate(&self) -> Result<(), IngestErrorKind> {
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
    fn worker_count(&self) -> usize {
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
    fn effective_block_size(&self) -> usize {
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
