//! What a job produces: its output or its error, and, once finished, the result stored
//! with its completion. Shared by every kind's module and by [`super::attempt`].

use serde::Serialize;

use crate::store::ChannelRow;

use super::finite::{self, NonFinite};

/// Why a job did not produce an output.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JobError {
    /// The input cannot be processed (bad CSV, bad options): retrying will not help.
    #[error("{0}")]
    Invalid(String),
    /// A problem of the environment (I/O): worth retrying.
    #[error("{0}")]
    Transient(String),
    /// The computation produced a non-finite number (see [`finite`]): the input is out of
    /// the model's range, and retrying will not help.
    #[error("the computation produced a non-finite number: {0}")]
    NonFinite(String),
    /// Stopped on request.
    #[error("cancelled")]
    Cancelled,
}

/// A JSON document whose numbers are all finite: made only by [`Document::of`].
#[derive(Debug, Clone, PartialEq)]
pub struct Document(serde_json::Value);

impl Document {
    /// Converts `value`, refusing a non-finite number with its path.
    pub fn of<T: Serialize + ?Sized>(value: &T) -> Result<Document, JobError> {
        finite::to_value(value).map(Document).map_err(|e| match e {
            finite::StrictJsonError::NonFinite(n) => JobError::NonFinite(n.to_string()),
            finite::StrictJsonError::Json(e) => {
                JobError::Transient(format!("serialising the result: {e}"))
            }
        })
    }

    /// The document.
    pub fn into_value(self) -> serde_json::Value {
        self.0
    }
}

/// The output of a job.
#[derive(Debug, Clone, PartialEq)]
pub enum JobOutput {
    /// An analysis: one result per signal channel, finished ([`super::attempt`]) against the
    /// asset's history, with an optional document added to the result (a simulation's
    /// summary when the analysed record was simulated).
    Analysis(
        Vec<crate::analysis::record::ChannelResult>,
        Option<Document>,
    ),
    /// Any other kind: its result document.
    Document(Document),
}

impl JobOutput {
    /// Checks that an analysis's channel results are finite (documents are by
    /// construction); the path names the record and field as in the result.
    pub fn check_finite(&self) -> Result<(), JobError> {
        let JobOutput::Analysis(results, _) = self else {
            return Ok(());
        };
        for (i, r) in results.iter().enumerate() {
            finite::check(&r.report)
                .and_then(|()| finite::check(&r.residual))
                .map_err(|mut n| {
                    n.path = format!("records[{i}].{}", n.path);
                    JobError::NonFinite(n.to_string())
                })?;
        }
        Ok(())
    }
}

/// A finished attempt, ready to be committed with the job's completion.
#[derive(Debug)]
pub struct Finished {
    /// The job's result document.
    pub result: serde_json::Value,
    /// The record channels written with it (analysed records; empty otherwise).
    pub channels: Vec<ChannelRow>,
}

/// Why a computed output could not be finished.
#[derive(Debug, thiserror::Error)]
pub enum FinishError {
    /// Reading what the finish step needs failed: worth retrying (the message is the job's
    /// error detail).
    #[error("{0}")]
    Transient(String),
    /// A number of the finished result is not finite: retrying will not help.
    #[error("{0}")]
    NonFinite(NonFinite),
}
