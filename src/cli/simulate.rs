//! `motorgear simulate --preset g75 --duration 3 --out run.csv`: runs a scenario of the
//! planetary gear, decoupled (the sun driven at a prescribed speed: `g…` presets) or coupled
//! with the induction motor (`b…g…` presets), and writes its time series as CSV, readable by
//! `motorgear analyze` unchanged.

use std::io::{BufWriter, Write};
use std::path::PathBuf;

use motorgear::progress::Silent;
use motorgear::scenario::document::Scenario;
use motorgear::scenario::presets::{preset, PRESETS};
use motorgear::scenario::record_analysis::analyze_record;
use motorgear::scenario::run::{faulty_planet, simulate};

/// Arguments of `simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// A preset scenario: g0, g25, g50, g75 (decoupled: crack level 0, 25, 50, 75 % on tooth
    /// 0 of planet 1) or b0g0, b1g0, b1g25, b1g75, b0g25, b0g75 (coupled with the motor on a
    /// 30 Hz supply; bK = K broken rotor bars).
    #[arg(long, conflicts_with = "scenario")]
    preset: Option<String>,
    /// A scenario JSON file (fields as in openapi.yaml `Scenario`; omitted fields default).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Override any scenario field: `--set operating.load_torque_n_m=200 --set crack.level=0.5`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Recorded duration (s); shorthand for `--set duration_s=...`.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Output sample rate (Hz); shorthand for `--set sample_rate_hz=...`.
    #[arg(long, value_name = "HZ")]
    sample_rate: Option<f64>,
    /// Write the time series here (CSV with a header row).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write one SVG per simulated column (against time) into this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Print the scenario that would run (after presets and overrides) as JSON and stop.
    #[arg(long)]
    print_scenario: bool,
    /// Print a JSON summary (geometry, mesh stiffness, modes, step; with --out also the
    /// diagnostics of the faulty planet's sun-planet mesh force).
    #[arg(long)]
    json: bool,
}

fn load(args: &SimulateArgs) -> Result<Scenario, String> {
    let base = match (&args.preset, &args.scenario) {
        (Some(p), _) => preset(p)
            .ok_or_else(|| format!("unknown preset `{p}`; presets: {}", PRESETS.join(", ")))?,
        (None, Some(path)) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        (None, None) => Scenario::default(),
    };
    let mut sets: Vec<String> = args.set.clone();
    if let Some(d) = args.duration {
        sets.push(format!("duration_s={d}"));
    }
    if let Some(f) = args.sample_rate {
        sets.push(format!("sample_rate_hz={f}"));
    }
    base.with_overrides(sets.iter().map(String::as_str))
        .map_err(|e| e.to_string())
}

/// Runs `simulate`.
pub fn run(args: SimulateArgs) -> Result<(), String> {
    let scenario = load(&args)?;
    if args.print_scenario {
        super::emit(&serde_json::to_string_pretty(&scenario).map_err(|e| e.to_string())?)?;
        return Ok(());
    }
    if args.out.is_none() && !args.json && args.plot.is_none() {
        return Err("nothing to do: give --out FILE.csv, --plot DIR and/or --json".into());
    }
    let bar = super::progress_bar::ProgressBar::start("simulating");
    let run = simulate(&scenario, bar.progress()).map_err(|e| e.to_string())?;
    bar.finish();
    if let Some(dir) = &args.plot {
        let written = super::plots::write_series_plots(dir, &scenario.name, &run.table)?;
        eprintln!("wrote {} plots to {}", written.len(), dir.display());
    }
    let mut diagnostics = None;
    if let Some(path) = &args.out {
        let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut w = BufWriter::new(file);
        run.table
            .write_csv(&mut w)
            .and_then(|_| w.flush())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if args.json {
            let reports = analyze_record(path, &scenario, &Silent).map_err(|e| e.to_string())?;
            let wanted = format!("f_sp{}", faulty_planet(&scenario));
            diagnostics = reports.into_iter().find(|r| r.channel == wanted);
        }
    }
    if args.json {
        let mut doc = serde_json::to_value(&run.summary).map_err(|e| e.to_string())?;
        if let (Some(d), Some(obj)) = (diagnostics, doc.as_object_mut()) {
            let mut d = serde_json::to_value(d).map_err(|e| e.to_string())?;
            if let Some(o) = d.as_object_mut() {
                o.remove("spectra");
            }
            obj.insert("faulty_planet_sun_mesh_force".into(), d);
        }
        super::emit(&serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)?;
    } else {
        let s = &run.summary;
        eprintln!(
            "{}: {} samples at {} Hz; step {:.3e} s ({} per sample, highest mode {:.0} Hz); mesh frequency {:.4} Hz; integration {:.2} s",
            s.scenario,
            s.samples,
            scenario.sample_rate_hz,
            s.step.step_s,
            s.step.substeps,
            s.step.max_natural_frequency_hz,
            s.frequencies.mesh_hz,
            s.integration_wall_s
        );
    }
    Ok(())
}
