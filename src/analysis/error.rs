//! Errors of an analysis: invalid options, unreadable files, and data that cannot be analysed,
//! each saying what is wrong and where (file, line, column, option).

use crate::ingest::IngestError;

/// Why an analysis failed. Every variant except [`AnalysisError::Io`] is a problem with the
/// input, which retrying will not fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// An option is invalid or contradicts another.
    #[error("invalid option {field}: {message}")]
    Options {
        /// Option name (snake_case; the CLI flag is the same with dashes).
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A CSV file cannot be read or parsed.
    #[error(transparent)]
    Ingest(#[from] IngestError),
    /// The data were read but cannot be analysed (encoder, too few revolutions, ...).
    #[error("{}", location(file, *line, column.as_deref(), message))]
    Data {
        /// File label.
        file: String,
        /// 1-based line, where one applies.
        line: Option<u64>,
        /// Column name, where one applies.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// The caller cancelled the analysis.
    #[error("the analysis was cancelled")]
    Cancelled,
}

fn location(file: &str, line: Option<u64>, column: Option<&str>, message: &str) -> String {
    let mut s = file.to_string();
    if let Some(l) = line {
        s.push_str(&format!(", line {l}"));
    }
    if let Some(c) = column {
        s.push_str(&format!(", column {c:?}"));
    }
    format!("{s}: {message}")
}

impl AnalysisError {
    /// A data error without a line.
    pub fn data(file: &str, column: Option<&str>, message: impl Into<String>) -> Self {
        AnalysisError::Data {
            file: file.to_string(),
            line: None,
            column: column.map(str::to_string),
            message: message.into(),
        }
    }

    /// Whether the error lies in the input (options or data), as opposed to the environment
    /// (I/O) or a cancellation: input errors must not be retried.
    pub fn is_input_error(&self) -> bool {
        match self {
            AnalysisError::Ingest(e) => !matches!(e.kind, crate::ingest::IngestErrorKind::Io(_)),
            AnalysisError::Cancelled => false,
            _ => true,
        }
    }
}
