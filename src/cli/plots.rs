//! `--plot DIR` of `analyze` and `simulate`, `--plot FILE.svg` of `mesh-stiffness`: the same
//! figures the API serves (one rendering module, [`motorgear::plot`]), written as files.

use std::path::{Path, PathBuf};

use motorgear::analysis::report::{AnalysisReport, RecordReport};
use motorgear::diagnostics::indicators::indicator_name;
use motorgear::gear::outputs::SimulationTable;
use motorgear::plot::figures::{
    record_figure, record_plot_data, series_figure, RecordFigure, RecordFigureOptions,
};
use motorgear::plot::{render_trend, Size, TrendAxis, TrendPlot, TrendPoint};

/// The figures `analyze --plot` draws per record.
const RECORD_FIGURES: [RecordFigure; 3] = [
    RecordFigure::Waveforms,
    RecordFigure::Amplitude,
    RecordFigure::Order,
];

/// The indicators `analyze --plot` draws a trend of when several records are given.
const TREND_INDICATORS: [&str; 4] = ["fm4", "m6a", "kurtosis", "na4"];

/// Writes one SVG, creating its directory.
pub fn write_svg(path: &Path, svg: &str) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(path, svg).map_err(|e| format!("{}: {e}", path.display()))
}

/// A file-name stem for a record: its file's stem and its channel (`healthy-a1`), made of
/// characters that are safe in a file name.
fn stem(r: &RecordReport) -> String {
    let file = Path::new(&r.file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "record".into());
    format!("{file}-{}", r.channel)
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `analyze --plot DIR`: per record `<file>-<channel>-{waveforms,amplitude,order}.svg` (and
/// `-speed.svg` when its angle was order-tracked from the vibration), and
/// with several records of a channel `trend-<indicator>[-<channel>].svg` (the records in
/// the order given, baseline marked, its mean ±3σ band, IRatio on the right axis). The
/// report must carry spectra and waveforms. Returns the files written.
pub fn write_analysis_plots(dir: &Path, report: &AnalysisReport) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    // Figures a record cannot have (no amplitude spectrum without fs), said once per reason.
    let mut skipped: Vec<(String, usize)> = Vec::new();
    for r in &report.records {
        let data = record_plot_data(r.spectra.as_ref(), r.waveforms.as_ref());
        let summary = serde_json::to_value(r).map_err(|e| e.to_string())?;
        let opts = RecordFigureOptions {
            title: format!("{} · {}", r.file, r.channel),
            log: false,
            x_max: None,
        };
        // The tracked speed, for the records whose angle was tracked from the vibration.
        let tracked = r.waveforms.as_ref().is_some_and(|w| w.speed.is_some());
        let speed = tracked.then_some(RecordFigure::Speed);
        for fig in RECORD_FIGURES.into_iter().chain(speed) {
            let path = dir.join(format!("{}-{}.svg", stem(r), fig.name()));
            match record_figure(fig, &summary, &data, &opts) {
                Ok(svg) => {
                    write_svg(&path, &svg)?;
                    written.push(path);
                }
                // A record without fs has no amplitude spectrum: say so, draw the rest.
                Err(e) => {
                    let why = format!("no {} plot: {e}", fig.name());
                    match skipped.iter_mut().find(|(w, _)| *w == why) {
                        Some((_, n)) => *n += 1,
                        None => skipped.push((why, 1)),
                    }
                }
            }
        }
    }
    for (why, n) in skipped {
        eprintln!("{why} ({n} record{})", if n == 1 { "" } else { "s" });
    }
    let mut channels: Vec<&str> = report.records.iter().map(|r| r.channel.as_str()).collect();
    channels.sort_unstable();
    channels.dedup();
    for channel in &channels {
        let records: Vec<&RecordReport> = report
            .records
            .iter()
            .filter(|r| r.channel == *channel)
            .collect();
        if records.len() < 2 {
            continue;
        }
        for key in TREND_INDICATORS {
            let name = if channels.len() == 1 {
                format!("trend-{key}.svg")
            } else {
                format!("trend-{key}-{channel}.svg")
            };
            let path = dir.join(name);
            write_svg(&path, &trend_svg(report, channel, &records, key)?)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// One indicator's trend over the records of a channel.
fn trend_svg(
    report: &AnalysisReport,
    channel: &str,
    records: &[&RecordReport],
    key: &str,
) -> Result<String, String> {
    let stats = report
        .baseline
        .channels
        .iter()
        .find(|c| c.channel == channel)
        .and_then(|c| c.indicators.get(key).copied());
    let plot = TrendPlot {
        title: format!("{} records · {channel}", records.len()),
        indicator: indicator_name(key).to_string(),
        axis: TrendAxis::Order,
        points: records
            .iter()
            .enumerate()
            .map(|(i, r)| TrendPoint {
                x: (i + 1) as f64,
                value: r.indicators.get(key),
                baseline: r.baseline,
            })
            .collect(),
        baseline_mean: stats.and_then(|s| s.mean),
        baseline_std: stats.and_then(|s| s.std),
        size: Size::default(),
    };
    render_trend(&plot).map_err(|e| format!("trend of {key}: {e}"))
}

/// `simulate --plot DIR`: one `<column>.svg` per simulated column against time.
pub fn write_series_plots(
    dir: &Path,
    scenario: &str,
    table: &SimulationTable,
) -> Result<Vec<PathBuf>, String> {
    let Some(time) = table.column("time") else {
        return Err("the simulated table has no time column".into());
    };
    let mut written = Vec::new();
    for c in table.columns.iter().filter(|c| c.name != "time") {
        let svg = series_figure(
            &format!("simulation {scenario}: {}", c.name),
            time.to_vec(),
            &c.name,
            c.unit,
            c.values.clone(),
        )
        .map_err(|e| format!("plot of {}: {e}", c.name))?;
        let path = dir.join(format!("{}.svg", c.name));
        write_svg(&path, &svg)?;
        written.push(path);
    }
    Ok(written)
}
