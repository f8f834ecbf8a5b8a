//! The `motorgear` command line: `analyze` rig records and `frequencies` of the motor-gear
//! system. Exit status: 0 on success, 1 when the input cannot be analysed (the message names
//! file, line, column or option), 2 for usage errors.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(
    name = "motorgear",
    version,
    about = "Simulation and vibration diagnostics of motor-driven planetary gearboxes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Angular-synchronous average, difference signal, indicators (FM4, M6A, ...), IRatio
    /// against a baseline, spectra and labelled peaks of one or more rig records (CSV).
    Analyze(Box<cli::analyze::AnalyzeArgs>),
    /// Characteristic frequencies of the stage and the motor (paper eqs 8-12).
    Frequencies(cli::frequencies::FrequenciesArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(a) => cli::analyze::run(*a),
        Command::Frequencies(f) => cli::frequencies::run(f),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}
