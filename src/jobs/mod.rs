//! Job kinds: each is a pure function from a validated input to an output, run on a blocking
//! thread by a worker with a progress sink that can also cancel it, and finished into its
//! stored result ([`attempt`]: the run and finish steps the queue calls for every kind).
//! Adding a kind means adding a variant to [`JobKind`] (`kind.rs`) and its module; the
//! queue, the worker and the API's job routes do not change.

pub mod analyze;
pub mod asset_history;
pub mod attempt;
mod attempt_files;
pub mod campaign;
pub mod finite;
mod kind;
mod output;
mod record_result;
pub mod relocate;
pub mod simulate;
pub mod test_kinds;

pub use attempt::Computed;
pub use attempt_files::AttemptFiles;
pub use kind::{JobKind, Lane};
pub use output::{Document, FinishError, Finished, JobError, JobOutput};
