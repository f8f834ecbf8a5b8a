//! `motorgear campaign --paper`: the paper's nine scenarios (coupled b0g0 … b0g75,
//! decoupled g0, g25, g75) on all cores, tabulated as its tables 3-5 (FM4, M6A, Kurtosis of
//! the faulty planet's sun-planet mesh force with IRatio against b0g0 or g0), plus the motor
//! current signature of every coupled scenario.

use std::path::PathBuf;

use motorgear::scenario::campaign::{
    run_campaign, CampaignReport, CampaignRow, CampaignSpec, PAPER_DURATION_S,
};
use motorgear::scenario::document::Scenario;
use motorgear::scenario::presets::{preset, PRESETS};

/// Arguments of `campaign`.
#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Run the paper's nine scenarios.
    #[arg(long, conflicts_with_all = ["presets", "spec"])]
    paper: bool,
    /// Run these presets instead (comma-separated, e.g. `b0g0,b1g0,b0g25`).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    presets: Vec<String>,
    /// A campaign JSON file (`{"scenarios": [Scenario, ...], "threads": N}`, as
    /// `POST /v1/campaigns`).
    #[arg(long, value_name = "FILE")]
    spec: Option<PathBuf>,
    /// Recorded duration of every scenario (s); default 8 for presets.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Override a field of every scenario, after --duration, as `simulate --set` does:
    /// `--set physics.mesh_damping_ratio=0.1 --set crack.model=fracture` (a crack field set
    /// on a healthy preset makes a crack of level 0, which stays healthy).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: available cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// With --json, also every scenario's summary and spectra.
    #[arg(long)]
    details: bool,
}

fn spec_of(args: &CampaignArgs) -> Result<CampaignSpec, String> {
    let duration = args.duration.unwrap_or(PAPER_DURATION_S);
    let mut spec = if args.paper {
        CampaignSpec::paper(duration)
    } else if let Some(path) = &args.spec {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut spec: CampaignSpec =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if let Some(d) = args.duration {
            spec.scenarios.iter_mut().for_each(|s| s.duration_s = d);
        }
        spec
    } else if !args.presets.is_empty() {
        let scenarios = args
            .presets
            .iter()
            .map(|p| {
                preset(p)
                    .map(|s| Scenario {
                        duration_s: duration,
                        ..s
                    })
                    .ok_or_else(|| format!("unknown preset `{p}`; presets: {}", PRESETS.join(", ")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        CampaignSpec {
            scenarios,
            ..CampaignSpec::paper(duration)
        }
    } else {
        return Err("nothing to run: give --paper, --presets or --spec".into());
    };
    if args.threads.is_some() {
        spec.threads = args.threads;
    }
    for scenario in &mut spec.scenarios {
        *scenario = scenario
            .with_overrides(args.set.iter().map(String::as_str))
            .map_err(|e| format!("{}: {e}", scenario.name))?;
    }
    spec.validate().map_err(|e| e.to_string())?;
    Ok(spec)
}

fn fmt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_string(), |v| format!("{v:.digits$}"))
}

fn print_table(title: &str, rows: &[CampaignRow]) {
    if rows.is_empty() {
        return;
    }
    println!("{title}");
    print!("{:<10}", "");
    for r in rows {
        print!("{:>12}", r.scenario);
    }
    println!();
    let line = |name: &str, f: &dyn Fn(&CampaignRow) -> String| {
        print!("{name:<10}");
        for r in rows {
            print!("{:>12}", f(r));
        }
        println!();
    };
    line("FM4", &|r| fmt(r.fm4, 3));
    line("IRatio %", &|r| fmt(r.iratio_percent.fm4, 2));
    line("M6A", &|r| fmt(r.m6a, 2));
    line("IRatio %", &|r| fmt(r.iratio_percent.m6a, 2));
    line("Kurtosis", &|r| fmt(r.kurtosis, 3));
    line("IRatio %", &|r| fmt(r.iratio_percent.kurtosis, 2));
    if rows.iter().any(|r| r.motor.is_some()) {
        line("f_r Hz", &|r| {
            fmt(r.motor.as_ref().map(|m| m.rotor_speed_hz), 3)
        });
        line("slip %", &|r| {
            fmt(r.motor.as_ref().map(|m| 100.0 * m.slip), 3)
        });
        line("LSB dB", &|r| {
            fmt(r.motor.as_ref().and_then(|m| m.sideband_db[0]), 1)
        });
        line("USB dB", &|r| {
            fmt(r.motor.as_ref().and_then(|m| m.sideband_db[1]), 1)
        });
        line("PSH dB", &|r| {
            fmt(r.motor.as_ref().map(|m| m.principal_slot_harmonic_db), 1)
        });
    }
    println!();
}

/// Runs `campaign`.
pub fn run(args: CampaignArgs) -> Result<(), String> {
    let spec = spec_of(&args)?;
    let bar = super::progress_bar::ProgressBar::start("campaign");
    let result = run_campaign(&spec, bar.progress());
    bar.finish();
    let report: CampaignReport = result.map_err(|e| e.to_string())?;
    if args.json {
        let mut doc = serde_json::to_value(&report).map_err(|e| e.to_string())?;
        if !args.details {
            if let Some(o) = doc.as_object_mut() {
                o.remove("scenarios");
            }
        }
        super::emit(&serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)?;
    } else {
        print_table("Coupled with the motor (tables 3-4)", &report.coupled);
        print_table("Decoupled (table 5)", &report.decoupled);
        println!(
            "{} scenarios on {} threads in {:.1} s",
            report.scenarios.len(),
            report.threads,
            report.wall_s
        );
    }
    Ok(())
}
