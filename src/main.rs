//! The `motorgear` command line: `analyze` rig records, `frequencies` of the motor-gear
//! system, `mesh-stiffness` of the planetary gear, `simulate` the gear alone or driven by
//! the induction motor, `campaign` of fault scenarios, `serve` the API. Exit
//! status: 0 on success, 1 when the input cannot be processed (the message names file, line,
//! column, option or field), 2 for usage errors.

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
    /// Time-varying mesh stiffness of a planet's mesh (potential energy method, eqs 6-7),
    /// with an optional tooth root crack.
    MeshStiffness(cli::mesh_stiffness::MeshStiffnessArgs),
    /// Simulate the planetary gear (lateral-torsional model, eqs 4-7), alone or driven by the
    /// induction motor's permeance network (eqs 1-3), and write its time series as CSV.
    Simulate(Box<cli::simulate::SimulateArgs>),
    /// A fault campaign: FM4, M6A, Kurtosis and IRatio per scenario (paper tables 3-5), with
    /// the motor current signature.
    Campaign(Box<cli::campaign::CampaignArgs>),
    /// The motor's steady torque-speed curve: permeance network beside the equivalent
    /// circuit of the same geometry.
    TorqueSpeed(cli::torque_speed::TorqueSpeedArgs),
    /// The HTTP service: analysis jobs on a durable SQLite queue, assets, records, trends,
    /// plots and the dashboard at `/`.
    Serve(motorgear::serve::ServeArgs),
    /// Exit 0 when a running service's /healthz answers 200 (Docker's HEALTHCHECK).
    Healthcheck(cli::healthcheck::HealthcheckArgs),
}

fn serve(args: motorgear::serve::ServeArgs) -> Result<(), String> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        // Colours only on a terminal, not in log files and journals.
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the runtime: {e}"))?;
    let result = runtime.block_on(motorgear::serve::run(args));
    // Blocking job threads still running after the grace period were released to the queue;
    // do not wait for them.
    runtime.shutdown_timeout(std::time::Duration::from_secs(1));
    result
}

/// Restores the default action of SIGPIPE (Rust ignores it), so that a command whose reader
/// closed the pipe early (`motorgear frequencies | head`) ends quietly, as Unix tools do,
/// instead of a panic in `println!`. Not for `serve`, which writes to sockets whose peers
/// may go away at any time.
fn default_sigpipe() {
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !matches!(cli.command, Command::Serve(_)) {
        default_sigpipe();
    }
    let result = match cli.command {
        Command::Analyze(a) => cli::analyze::run(*a),
        Command::Frequencies(f) => cli::frequencies::run(f),
        Command::MeshStiffness(m) => cli::mesh_stiffness::run(m),
        Command::Simulate(s) => cli::simulate::run(*s),
        Command::Campaign(c) => cli::campaign::run(*c),
        Command::TorqueSpeed(t) => cli::torque_speed::run(t),
        Command::Serve(s) => serve(s),
        Command::Healthcheck(h) => cli::healthcheck::run(h),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}
