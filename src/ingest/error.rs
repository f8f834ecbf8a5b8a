//! Errors of the CSV ingest, with the file, line and column where they occur.

use std::fmt;

/// A column of the file: its 1-based position in the header and its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnRef {
    /// 1-based position of the column in the header.
    pub index: usize,
    /// Name of the column as written in the header (trimmed).
    pub name: String,
}

impl fmt::Display for ColumnRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "column {} ({:?})", self.index, self.name)
    }
}

/// An error while reading a CSV file, located as precisely as possible.
///
/// Displays like `run.csv, line 1234, column 3 ("vib"): non-numeric cell "abc"; ...`,
/// leaving out the parts that are unknown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{kind}", Location { file, line: *line, column: column.as_ref() })]
pub struct IngestError {
    /// The name of the file, as given by the caller.
    pub file: String,
    /// 1-based line number in the file (the header is line 1), when known.
    pub line: Option<u64>,
    /// The column concerned, when known.
    pub column: Option<ColumnRef>,
    /// What went wrong.
    pub kind: IngestErrorKind,
}

impl IngestError {
    /// An error of `kind` in `file`, without line or column.
    pub fn new(file: &str, kind: IngestErrorKind) -> Self {
        IngestError {
            file: file.to_string(),
            line: None,
            column: None,
            kind,
        }
    }

    /// The same error located at the 1-based `line`.
    pub fn at_line(mut self, line: u64) -> Self {
        self.line = Some(line);
        self
    }

    /// The same error located in `column`.
    pub fn in_column(mut self, column: ColumnRef) -> Self {
        self.column = Some(column);
        self
    }
}

/// The `file, line N, column I ("name"): ` prefix of an error message.
struct Location<'a> {
    file: &'a str,
    line: Option<u64>,
    column: Option<&'a ColumnRef>,
}

impl fmt::Display for Location<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = Vec::with_capacity(3);
        if !self.file.is_empty() {
            parts.push(self.file.to_string());
        }
        if let Some(line) = self.line {
            parts.push(format!("line {line}"));
        }
        if let Some(column) = self.column {
            parts.push(column.to_string());
        }
        if parts.is_empty() {
            Ok(())
        } else {
            write!(f, "{}: ", parts.join(", "))
        }
    }
}

/// What went wrong while reading a CSV file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IngestErrorKind {
    /// Reading the file failed.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// The file is empty or its first line is blank.
    #[error(
        "no header line: the file must start with a line naming the columns, \
         e.g. \"time,vibration,encoder\""
    )]
    NoHeader,
    /// The bytes are not valid UTF-8 text.
    #[error("the text is not valid UTF-8; export the file as UTF-8 or plain ASCII text")]
    NotUtf8,
    /// A requested column is not in the header.
    #[error(
        "column {name:?} not found; the header has: {}",
        quoted_list(available)
    )]
    MissingColumn {
        /// The requested name.
        name: String,
        /// All names of the header, in file order.
        available: Vec<String>,
    },
    /// A requested column name appears more than once in the header.
    #[error(
        "column {name:?} appears twice in the header, as columns {first} and {second}; \
         rename one of them so that the column to read is unambiguous"
    )]
    DuplicateColumn {
        /// The ambiguous name.
        name: String,
        /// 1-based position of its first occurrence.
        first: usize,
        /// 1-based position of its second occurrence.
        second: usize,
    },
    /// A data line has a different number of fields than the header.
    #[error(
        "expected {expected} fields as in the header, found {found}{}",
        field_count_hint(*expected, *found)
    )]
    FieldCount {
        /// Number of fields of the header.
        expected: usize,
        /// Number of fields of the line.
        found: usize,
    },
    /// A cell of a selected column is not a number (`cell` is empty for an empty cell).
    #[error("{}", non_numeric_message(cell))]
    NonNumeric {
        /// The text of the cell, truncated to about 40 characters.
        cell: String,
    },
    /// A cell of a selected column is NaN or infinite.
    #[error("non-finite value {cell:?}; the selected columns must hold finite numbers")]
    NonFinite {
        /// The text of the cell, truncated to about 40 characters.
        cell: String,
    },
    /// A cell of a selected column is finite but beyond ±[`super::cell::MAX_ABS_VALUE`].
    #[error(
        "value {cell:?} is beyond ±1e30, the largest magnitude accepted (the indicators' \
         eighth powers must stay finite); no measurement is that large in any unit: is it \
         an overflow marker or a corrupted cell?"
    )]
    OutOfRange {
        /// The text of the cell, truncated to about 40 characters.
        cell: String,
    },
    /// A double quote opens a cell but the line ends before the closing quote.
    #[error(
        "a double quote opens a cell but is not closed on the same line; quoted fields \
         spanning several lines are not supported for numeric data"
    )]
    UnterminatedQuote,
    /// A blank line is followed by more data.
    #[error(
        "blank line inside the data; blank lines are allowed only at the end of the file, \
         remove this one"
    )]
    BlankLine,
    /// The file has a header but no data rows.
    #[error("the file has a header but no data rows")]
    NoRows,
    /// Too few rows to derive a sampling grid from a time column.
    #[error(
        "only {rows} data row(s): at least 2 time samples are needed to derive the sampling \
         rate; give the sampling rate with --fs"
    )]
    TooFewRows {
        /// Number of data rows of the file.
        rows: usize,
    },
    /// A time is not greater than the previous one.
    #[error(
        "time is not strictly increasing: {value} s follows {previous} s; sort the record, \
         or ignore the time column by giving the sampling rate with --fs"
    )]
    TimeNotIncreasing {
        /// The time of the previous row, in seconds.
        previous: f64,
        /// The time of this row, in seconds.
        value: f64,
    },
    /// A time is more than half a sample period off the uniform grid.
    #[error(
        "time is not uniformly sampled: {deviation_samples:+.2} sample periods off the grid \
         of dt = {dt_s} s (a gap, drift or jitter); resample the record, or ignore the time \
         column by giving the sampling rate with --fs"
    )]
    TimeNotUniform {
        /// The mean sample period of the whole record, in seconds.
        dt_s: f64,
        /// Signed distance of this time from the grid, in sample periods.
        deviation_samples: f64,
    },
    /// The caller cancelled the read.
    #[error("reading was cancelled")]
    Cancelled,
    /// A line is longer than the reader accepts.
    #[error("line longer than {limit_bytes} bytes; is this a CSV file with one record per line?")]
    LineTooLong {
        /// The longest line accepted, in bytes.
        limit_bytes: usize,
    },
    /// The read options are not usable.
    #[error("invalid read options: {0}")]
    InvalidOptions(String),
}

/// Most header names listed in a message.
const MAX_LISTED: usize = 50;

/// Longest cell text kept in an error message, in characters.
const MAX_CELL_CHARS: usize = 40;

/// The cell text to show in an error message: at most [`MAX_CELL_CHARS`]
/// characters, with `…` when cut.
pub(crate) fn truncate_cell(cell: &str) -> String {
    match cell.char_indices().nth(MAX_CELL_CHARS) {
        Some((cut, _)) => {
            let mut s = cell.get(..cut).unwrap_or_default().to_string();
            s.push('…');
            s
        }
        None => cell.to_string(),
    }
}

/// `"a", "b", "c"`, or `(no columns)`: each name cut to [`MAX_CELL_CHARS`] characters and at most
/// [`MAX_LISTED`] of them, so that a malformed header (a whole file on one line) does not
/// end up in the message.
fn quoted_list(names: &[String]) -> String {
    if names.is_empty() {
        return "(no columns)".to_string();
    }
    let mut list: Vec<String> = names
        .iter()
        .take(MAX_LISTED)
        .map(|n| format!("{:?}", truncate_cell(n)))
        .collect();
    if names.len() > MAX_LISTED {
        list.push(format!("and {} more", names.len() - MAX_LISTED));
    }
    list.join(", ")
}

fn field_count_hint(expected: usize, found: usize) -> &'static str {
    if found == 1 && expected > 1 {
        "; is the delimiter right?"
    } else {
        ""
    }
}

fn non_numeric_message(cell: &str) -> String {
    if cell.is_empty() {
        "empty cell; every row must have a number in each selected column".to_string()
    } else {
        format!(
            "non-numeric cell {cell:?}; the selected columns must hold plain numbers \
             such as 0.125 or -1.5e-3"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_cells_are_truncated() {
        let long = "é".repeat(100);
        let t = truncate_cell(&long);
        assert_eq!(t.chars().count(), MAX_CELL_CHARS + 1);
        assert!(t.ends_with('…'));
        assert_eq!(truncate_cell("short"), "short");
    }

    #[test]
    fn display_full_location() {
        let e = IngestError::new(
            "run.csv",
            IngestErrorKind::NonNumeric { cell: "abc".into() },
        )
        .at_line(1234)
        .in_column(ColumnRef {
            index: 3,
            name: "vib".into(),
        });
        let s = e.to_string();
        assert!(
            s.starts_with(r#"run.csv, line 1234, column 3 ("vib"): non-numeric cell "abc""#),
            "{s}"
        );
    }

    #[test]
    fn display_omits_missing_parts() {
        let e = IngestError::new("", IngestErrorKind::NoRows);
        assert_eq!(e.to_string(), "the file has a header but no data rows");
        let e = IngestError::new("a.csv", IngestErrorKind::BlankLine).at_line(7);
        assert!(e.to_string().starts_with("a.csv, line 7: blank line"));
        let e = IngestError::new("a.csv", IngestErrorKind::NoHeader);
        assert!(e.to_string().starts_with("a.csv: no header line"));
    }

    #[test]
    fn display_hints() {
        let k = IngestErrorKind::FieldCount {
            expected: 4,
            found: 3,
        };
        assert_eq!(k.to_string(), "expected 4 fields as in the header, found 3");
        let k = IngestErrorKind::MissingColumn {
            name: "enc".into(),
            available: vec!["time".into(), "vib".into()],
        };
        assert_eq!(
            k.to_string(),
            r#"column "enc" not found; the header has: "time", "vib""#
        );
        let k = IngestErrorKind::NonNumeric { cell: "".into() };
        assert!(k.to_string().starts_with("empty cell"));
        // A huge header is not echoed whole.
        let k = IngestErrorKind::MissingColumn {
            name: "a1".into(),
            available: (0..1000)
                .map(|i| format!("{i}{}", "x".repeat(10_000)))
                .collect(),
        };
        let m = k.to_string();
        assert!(m.len() < 5000 && m.ends_with("and 950 more"), "{}", m.len());
        let k = IngestErrorKind::TimeNotUniform {
            dt_s: 1e-3,
            deviation_samples: 2.0,
        };
        assert!(k.to_string().contains("--fs"));
        let k = IngestErrorKind::TimeNotIncreasing {
            previous: 1.0,
            value: 0.5,
        };
        assert!(k.to_string().contains("--fs"));
        assert!(IngestErrorKind::UnterminatedQuote
            .to_string()
            .contains("not supported"));
    }
}
