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
mod options;
mod pipeline;
mod time_base;

pub use error::{ColumnRef, IngestError, IngestErrorKind};
pub use header::{read_header, read_header_from};
pub use numeric_csv::{read_columns, read_columns_from, Column, ColumnTable};
pub use options::{ReadOptions, DEFAULT_BLOCK_SIZE, MAX_LINE_BYTES};
pub use time_base::{uniform_time, TimeBase};
