//! The `simulate` job: runs a scenario, stores its time series as CSV under the data
//! directory, and passes that CSV through the diagnostics pipeline unchanged (ASA over
//! planet revolutions, indicators, spectra of every mesh force and the housing
//! acceleration).
//!
//! A simulation attached to an asset also makes a record of it (created with the job), so
//! simulated records form a trend like uploaded ones: the job's input then carries the
//! fields of an analysis job's input (`record_id`, `asset`, `upload_path`, `file_label`,
//! `options`) and its output is finished against the asset's history like an analysis.

use std::io::{BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::output::{Document, JobError, JobOutput};
use crate::analysis::record::{analyze_file, Outputs};
use crate::analysis::{AnalysisError, AnalysisOptions};
use crate::progress::{Progress, Scaled};
use crate::scenario::document::Scenario;
use crate::scenario::run::{simulate, SimulateError};

/// Input of a simulation job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulateInput {
    /// The scenario.
    pub scenario: Scenario,
    /// Where the series CSV is written.
    pub upload_path: String,
    /// Name of the series in reports.
    pub file_label: String,
    /// Analysis of the series.
    pub options: AnalysisOptions,
    /// The record made of this simulation, when attached to an asset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record_id: Option<String>,
    /// The asset it is attached to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asset: Option<String>,
}

fn write_series(path: &Path, table: &crate::gear::outputs::SimulationTable) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::File::create(path)?;
    let mut w = BufWriter::new(file);
    table.write_csv(&mut w)?;
    w.flush()?;
    w.into_inner().map_err(|e| e.into_error())?.sync_all()
}

/// Runs the job. The series is written and analysed under a name of this run's own, and
/// moved to `upload_path` only when everything succeeded: a failed or cancelled run removes
/// its file and never touches the series of another attempt of the same job (one whose
/// lease this worker lost; the simulation being deterministic, both write the same series).
pub fn run(input: &SimulateInput, progress: &dyn Progress) -> Result<JobOutput, JobError> {
    let path = Path::new(&input.upload_path);
    let scratch = path.with_extension(format!("{}.partial", uuid::Uuid::now_v7().simple()));
    let out = simulate_and_analyse(input, &scratch, progress).and_then(|out| {
        std::fs::rename(&scratch, path)
            .map(|()| out)
            .map_err(|e| JobError::Transient(format!("storing the series: {e}")))
    });
    if out.is_err() {
        let _ = std::fs::remove_file(&scratch);
    }
    out
}

/// A scenario that did not run, as a job error: cancelled, or invalid with the message
/// (an invalid scenario and a run that diverged are both the input's fault).
pub fn job_error(e: SimulateError) -> JobError {
    match e {
        SimulateError::Cancelled => JobError::Cancelled,
        SimulateError::Invalid(e) => JobError::Invalid(e.to_string()),
        SimulateError::Failed(m) => JobError::Invalid(m),
    }
}

fn simulate_and_analyse(
    input: &SimulateInput,
    path: &Path,
    progress: &dyn Progress,
) -> Result<JobOutput, JobError> {
    let sim = simulate(&input.scenario, &Scaled::new(progress, 0.0, 0.8)).map_err(job_error)?;
    progress.report(0.8, "writing the series");
    write_series(path, &sim.table)
        .map_err(|e| JobError::Transient(format!("writing the series: {e}")))?;
    let source = input
        .options
        .validate()
        .map_err(|e| JobError::Invalid(e.to_string()))?;
    let results = analyze_file(
        path,
        &input.file_label,
        &input.options,
        &source,
        // An attached record keeps its waveforms with its spectra, for the plots.
        Outputs {
            spectra: true,
            waveforms: input.record_id.is_some(),
        },
        &Scaled::new(progress, 0.85, 1.0),
    )
    .map_err(|e| match e {
        AnalysisError::Cancelled => JobError::Cancelled,
        e if e.is_input_error() => JobError::Invalid(e.to_string()),
        e => JobError::Transient(e.to_string()),
    })?;
    let columns: Vec<Column<'_>> = sim
        .table
        .columns
        .iter()
        .map(|c| Column {
            name: &c.name,
            unit: c.unit,
        })
        .collect();
    let simulation = Simulation {
        summary: &sim.summary,
        series: Series {
            samples: sim.table.len(),
            columns,
        },
    };
    if input.record_id.is_some() {
        Ok(JobOutput::Analysis(
            results,
            Some(Document::of(&simulation)?),
        ))
    } else {
        let records: Vec<_> = results.iter().map(|r| &r.report).collect();
        Document::of(&Unattached {
            simulation,
            records,
        })
        .map(JobOutput::Document)
    }
}

/// A series column in the result.
#[derive(Serialize)]
struct Column<'a> {
    name: &'a str,
    unit: &'a str,
}

/// The series as described in the result.
#[derive(Serialize)]
struct Series<'a> {
    samples: usize,
    columns: Vec<Column<'a>>,
}

/// The `simulation` member of the result.
#[derive(Serialize)]
struct Simulation<'a, S: Serialize> {
    summary: &'a S,
    series: Series<'a>,
}

/// The result of a simulation attached to no asset.
#[derive(Serialize)]
struct Unattached<'a, S: Serialize, R: Serialize> {
    simulation: Simulation<'a, S>,
    records: Vec<&'a R>,
}
