//! `motorgear analyze FILE... [options]`.

use std::io::Write;
use std::path::Path;

use motorgear::analysis::{analyze_records, AnalysisOptions, AnalysisReport, Outputs};
use motorgear::diagnostics::indicators::INDICATOR_KEYS;

/// Arguments of `analyze`.
#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// CSV files in chronological order (one header row; columns chosen by name).
    #[arg(required = true, value_name = "FILE")]
    files: Vec<String>,
    /// The first K files are the healthy baseline for IRatio (eq 14).
    #[arg(long, default_value_t = 0, value_name = "K")]
    baseline: usize,
    /// Print the JSON report (the output contract in docs/cli.md) instead of a table.
    #[arg(long)]
    json: bool,
    /// Include the amplitude spectrum, Welch PSD and order spectrum in the JSON.
    #[arg(long)]
    spectra: bool,
    /// Include the ASA, difference, residual and regular waveforms in the JSON.
    #[arg(long)]
    waveforms: bool,
    /// Write SVG plots into this directory: per record its waveforms (ASA and difference
    /// signal), amplitude and order spectra with the labelled peaks; with several records,
    /// `trend-<indicator>.svg` of FM4, M6A, Kurtosis and NA4.
    #[arg(long, value_name = "DIR")]
    plot: Option<std::path::PathBuf>,
    #[command(flatten)]
    options: AnalysisOptions,
}

/// Runs the analysis and prints the report.
pub fn run(args: AnalyzeArgs) -> Result<(), String> {
    let files: Vec<(&Path, &str)> = args
        .files
        .iter()
        .map(|f| (Path::new(f.as_str()), f.as_str()))
        .collect();
    let plotting = args.plot.is_some();
    let outputs = Outputs {
        spectra: args.spectra || plotting,
        waveforms: args.waveforms || plotting,
    };
    let bar = super::progress_bar::for_files(&args.files);
    let mut report = analyze_records(
        &files,
        &args.options,
        args.baseline,
        outputs,
        bar.progress(),
    )
    .map_err(|e| e.to_string())?;
    bar.finish();
    if let Some(dir) = &args.plot {
        let written = super::plots::write_analysis_plots(dir, &report)?;
        eprintln!("wrote {} plots to {}", written.len(), dir.display());
        for r in &mut report.records {
            if !args.spectra {
                r.spectra = None;
            }
            if !args.waveforms {
                r.waveforms = None;
            }
        }
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let written = if args.json {
        serde_json::to_writer_pretty(&mut out, &report)
            .map_err(|e| e.to_string())
            .and_then(|_| writeln!(out).map_err(|e| e.to_string()))
    } else {
        write_table(&mut out, &report).map_err(|e| e.to_string())
    };
    written.and_then(|_| out.flush().map_err(|e| e.to_string()))
}

fn fmt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.abs() >= 1e5 || (x != 0.0 && x.abs() < 1e-3) => format!("{x:.4e}"),
        Some(x) => format!("{x:.4}"),
        None => "null".into(),
    }
}

fn write_table(out: &mut impl Write, report: &AnalysisReport) -> std::io::Result<()> {
    for r in &report.records {
        let a = &r.asa;
        writeln!(
            out,
            "{} [{}]{}",
            r.file,
            r.channel,
            if r.baseline { " (baseline)" } else { "" }
        )?;
        let speed = a
            .mean_speed_hz
            .map_or(String::from("speed unknown (no fs)"), |s| {
                format!("{s:.4} Hz")
            });
        writeln!(
            out,
            "  ASA over {} {} revolutions ({} points/rev, source {}, mean {}){}",
            a.revolutions,
            a.target,
            a.samples_per_rev,
            a.source,
            speed,
            a.period_samples
                .map_or(String::new(), |p| format!(", period {p:.3} samples"))
        )?;
        writeln!(
            out,
            "  {:<14} {:>14} {:>14}",
            "indicator", "value", "IRatio %"
        )?;
        for k in INDICATOR_KEYS {
            let iratio = r.iratio_percent.get(k).copied().flatten();
            writeln!(
                out,
                "  {:<14} {:>14} {:>14}",
                k,
                fmt(r.indicators.get(k)),
                fmt(iratio)
            )?;
        }
        for p in r.peaks.iter().take(6) {
            let at = match (p.spectrum, p.frequency_hz, p.order) {
                ("amplitude", Some(f), _) => format!("{f:.3} Hz"),
                (_, _, Some(o)) => format!("order {o:.2}"),
                _ => String::new(),
            };
            writeln!(
                out,
                "  peak {:<9} {:>16} amplitude {:<12} {}",
                p.spectrum,
                at,
                fmt(Some(p.amplitude)),
                p.label.as_deref().unwrap_or("")
            )?;
        }
        for w in &r.warnings {
            writeln!(out, "  warning: {w}")?;
        }
    }
    Ok(())
}
