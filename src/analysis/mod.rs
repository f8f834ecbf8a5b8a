//! One analysis end to end: options → files → report. Shared by the CLI (`motorgear
//! analyze`) and the service's analysis jobs; it does file I/O (reading CSVs) but nothing
//! async, no SQL and no HTTP.

pub mod error;
pub mod gearbox;
pub mod history;
pub mod options;
pub mod record;
pub mod regular_signal;
pub mod report;
pub mod shaft_angle;
pub mod tacholess;
pub mod trend;

pub use error::AnalysisError;
pub use history::analyze_records;
pub use options::{
    AnalysisOptions, AngleSource, EncoderKind, EncoderShaft, Gearbox, Kinematics, PeriodMethod,
    Target,
};
pub use record::Outputs;
pub use report::AnalysisReport;
