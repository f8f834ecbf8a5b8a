//! Benchmark of `analyze` on a 10-million-row CSV (time, vibration, 60-pulse encoder; about
//! 300 MB; the sun's speed wobbles ±3 %), with and without its encoder. Targets: with the
//! encoder at most 0.75 s wall, without it (order tracking from the nominal speed) at most
//! 3 s, both at most 1 GB peak memory on a 2-core machine, and the tracked FM4 within 3 % of
//! the encoder's.
//!
//! `cargo bench --bench analyze_10m` generates the file once under `target/bench-data/`, then
//! times (1) the CSV reader alone with 1 and 2 threads, (2) the whole analysis with the
//! encoder (read, encoder edges, spline angle, ASA over planet revolutions, difference signal,
//! indicators, amplitude spectrum and peaks) in this process, with the time of each stage,
//! (3) the same without the encoder column, from the nominal sun speed (`period_method`
//! auto), and (4) the `motorgear analyze` binary itself as a user runs it, both ways, with
//! its wall time and its peak resident memory (`ru_maxrss` from `wait4`). Each timing is the
//! median of `MOTORGEAR_BENCH_RUNS` runs (default 5). Timings are printed, never asserted.

use std::f64::consts::TAU;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use motorgear::analysis::{
    analyze_records, AnalysisOptions, EncoderKind, Gearbox, Outputs, Target,
};
use motorgear::ingest::{read_columns, ReadOptions};
use motorgear::progress::Progress;

const ROWS: usize = 10_000_000;
const FS: f64 = 20_000.0;
/// Mean speed of the sun (the encoder's shaft) in the generated record, Hz.
const SUN_HZ: f64 = 14.911;

fn generate(path: &Path) -> std::io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
    writeln!(w, "time,vibration,encoder")?;
    let ratio = 13.0 * 62.0 / (24.0 * 75.0);
    let mut state: u64 = 12345;
    for i in 0..ROWS {
        let t = i as f64 / FS;
        let a = TAU * SUN_HZ * t + SUN_HZ * 0.03 / 0.5 * (1.0 - (TAU * 0.5 * t).cos());
        let th = ratio * a;
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2;
        let v = (24.0 * th).sin()
            + 0.4 * (48.0 * th).cos()
            + 1.5 * (-((th.rem_euclid(TAU) - 3.0) / 0.02).powi(2)).exp()
            + noise;
        let enc = u8::from((a / TAU * 60.0).fract() < 0.5);
        writeln!(w, "{t:.8},{v:.9},{enc}")?;
    }
    w.flush()
}

fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn warm_page_cache(path: &Path) {
    use std::io::Read;
    let mut file = std::fs::File::open(path).expect("bench file");
    let mut buf = vec![0u8; 1 << 20];
    while file.read(&mut buf).expect("read bench file") > 0 {}
}

/// The peak resident memory (MB) of process `pid` so far, from `/proc/PID/status`.
fn hwm_mb_of(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Runs the release `motorgear` binary with `args`, output discarded, and returns its wall
/// time (s) and peak resident memory (MB). The peak is the child's own `VmHWM`, read every
/// 2 ms while it runs: `ru_maxrss` from `wait4` would count this process's peak too, since
/// the child is spawned sharing this process's memory until its `exec`.
fn run_cli(args: &[&str]) -> (f64, f64) {
    let t = Instant::now();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("start motorgear");
    let pid = child.id();
    let mut peak = 0.0f64;
    let status = loop {
        if let Some(mb) = hwm_mb_of(pid) {
            peak = peak.max(mb);
        }
        if let Some(status) = child.try_wait().expect("wait for motorgear") {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    let wall = t.elapsed().as_secs_f64();
    assert!(status.success(), "motorgear analyze failed: {status}");
    (wall, peak)
}

/// Runs of each timing (`MOTORGEAR_BENCH_RUNS`, default 5).
fn runs() -> usize {
    std::env::var("MOTORGEAR_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(5)
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn rounded(values: &[f64]) -> Vec<f64> {
    values
        .iter()
        .map(|t| (t * 1000.0).round() / 1000.0)
        .collect()
}

/// Records when the analysis reports each stage, to time the stages of one run.
struct StageClock {
    start: Instant,
    marks: Mutex<Vec<(f64, String)>>,
}

impl StageClock {
    fn new() -> Self {
        Self {
            start: Instant::now(),
            marks: Mutex::new(Vec::new()),
        }
    }

    /// Each stage's phrase and duration (s), up to the end mark.
    fn stages(&self) -> Vec<(String, f64)> {
        let marks = self.marks.lock().expect("marks").clone();
        marks
            .windows(2)
            .map(|w| (w[0].1.clone(), w[1].0 - w[0].0))
            .collect()
    }
}

impl Progress for StageClock {
    fn report(&self, _fraction: f64, phrase: &str) {
        let t = self.start.elapsed().as_secs_f64();
        self.marks
            .lock()
            .expect("marks")
            .push((t, phrase.to_string()));
    }
}

fn parse_bench(path: &Path, bytes: f64) {
    for threads in [1, 2] {
        let opts = ReadOptions {
            threads,
            ..ReadOptions::default()
        };
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let table = read_columns(
                path,
                "rig_10m.csv",
                &["time", "vibration", "encoder"],
                &opts,
                &|| false,
            )
            .expect("parse");
            best = best.min(t.elapsed().as_secs_f64());
            assert_eq!(table.rows, ROWS);
        }
        println!(
            "csv parse, {threads} thread(s): best of 3 {:.3} s = {:.0} MB/s",
            best,
            bytes / 1e6 / best
        );
    }
}

/// What one in-process case measured.
struct Case {
    fm4: f64,
    m6a: f64,
}

/// Runs the analysis `runs()` times in this process and prints the times, the median stage
/// durations, and the indicators of the last run.
fn in_process(path: &Path, name: &str, options: &AnalysisOptions) -> Case {
    let label = path.to_string_lossy().into_owned();
    let files = [(path, label.as_str())];
    let mut times = Vec::new();
    let mut stages: Vec<Vec<(String, f64)>> = Vec::new();
    let mut last = None;
    for _ in 0..runs() {
        let clock = StageClock::new();
        let t = Instant::now();
        let report =
            analyze_records(&files, options, 0, Outputs::default(), &clock).expect("analysis");
        times.push(t.elapsed().as_secs_f64());
        stages.push(clock.stages());
        last = Some(report);
    }
    let report = last.expect("ran");
    let r = &report.records[0];
    println!(
        "analyze {name} ({} over {} planet revolutions at {} points): runs {:?} s, median {:.3} s",
        r.asa.source,
        r.asa.revolutions,
        r.asa.samples_per_rev,
        rounded(&times),
        median(&times)
    );
    for (k, (phrase, _)) in stages[0].iter().enumerate() {
        let per_run: Vec<f64> = stages
            .iter()
            .filter_map(|s| s.get(k).map(|x| x.1))
            .collect();
        println!("  stage {phrase:<32} median {:.3} s", median(&per_run));
    }
    let fm4 = r.indicators.fm4.unwrap_or(f64::NAN);
    let m6a = r.indicators.m6a.unwrap_or(f64::NAN);
    println!(
        "  fm4 {fm4:.3}, m6a {m6a:.3}, kurtosis {:.3}",
        r.indicators.kurtosis.unwrap_or(f64::NAN)
    );
    if let Some(t) = &r.asa.order_tracking {
        println!(
            "  order tracking: {} iterations, band SNR {:.1} dB, jitter {:.4} rad, speed {:.3}-{:.3} Hz",
            t.iterations,
            t.band_snr_db,
            t.phase_jitter_rad,
            t.min_speed_hz.unwrap_or(f64::NAN),
            t.max_speed_hz.unwrap_or(f64::NAN)
        );
    }
    for w in &r.warnings {
        println!("  warning: {w}");
    }
    Case { fm4, m6a }
}

/// Runs the binary `runs()` times with `args` and prints the wall times and peak RSS
/// (polled, so the wall times include up to 2 ms of polling granularity).
fn cli_case(name: &str, args: &[&str]) {
    let runs: Vec<(f64, f64)> = (0..runs()).map(|_| run_cli(args)).collect();
    let walls: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let rss: Vec<f64> = runs.iter().map(|r| r.1).collect();
    println!(
        "motorgear analyze {name} (process): wall {:?} s, median {:.3} s; peak RSS {:?} MB, median {:.0} MB",
        rounded(&walls),
        median(&walls),
        rss.iter().map(|r| r.round()).collect::<Vec<_>>(),
        median(&rss)
    );
}

fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).expect("bench data dir");
    let path = dir.join("rig_10m.csv");
    if !path.exists() {
        let t = Instant::now();
        generate(&path).expect("generate the benchmark CSV");
        eprintln!(
            "generated {} in {:.1} s",
            path.display(),
            t.elapsed().as_secs_f64()
        );
    }
    let bytes = std::fs::metadata(&path).expect("bench file").len() as f64;
    // Warm the page cache so that the figures are about parsing, not the disk. Read in small
    // chunks: one 270 MB buffer would raise this process's peak memory above the analysis's.
    warm_page_cache(&path);
    println!(
        "file: {} ({:.1} MB, {ROWS} rows)",
        path.display(),
        bytes / 1e6
    );
    parse_bench(&path, bytes);

    let with_encoder = AnalysisOptions {
        signal: vec!["vibration".into()],
        time: Some("time".into()),
        encoder: Some("encoder".into()),
        encoder_kind: Some(EncoderKind::Pulses),
        ppr: Some(60),
        target: Target::Planet,
        gearbox: Some(Gearbox::Paper),
        ..AnalysisOptions::default()
    };
    let encoder = in_process(&path, "with the encoder", &with_encoder);
    if let Some(mb) = peak_rss_mb() {
        println!("peak resident memory of this process: {mb:.0} MB");
    }
    // The same record from its nominal sun speed alone: the encoder column is not read.
    let without_encoder = AnalysisOptions {
        encoder: None,
        encoder_kind: None,
        ppr: None,
        shaft_hz: Some(SUN_HZ),
        ..with_encoder.clone()
    };
    let tracked = in_process(&path, "without the encoder", &without_encoder);
    let rel = |a: f64, b: f64| 100.0 * (a - b) / b;
    println!(
        "  without/with the encoder: fm4 {:.3} vs {:.3} ({:+.2} %), m6a {:.3} vs {:.3} ({:+.2} %)",
        tracked.fm4,
        encoder.fm4,
        rel(tracked.fm4, encoder.fm4),
        tracked.m6a,
        encoder.m6a,
        rel(tracked.m6a, encoder.m6a)
    );

    // The binary, as a user runs it (JSON report to /dev/null).
    let path_arg = path.to_string_lossy().into_owned();
    let common = [
        "analyze",
        path_arg.as_str(),
        "--signal",
        "vibration",
        "--time",
        "time",
        "--target",
        "planet",
        "--gearbox",
        "paper",
        "--json",
    ];
    let encoder_args = [
        "--encoder",
        "encoder",
        "--encoder-kind",
        "pulses",
        "--ppr",
        "60",
    ];
    let sun = SUN_HZ.to_string();
    let nominal_args = ["--shaft-hz", sun.as_str()];
    cli_case(
        "with the encoder",
        &[&common[..], &encoder_args[..]].concat(),
    );
    cli_case(
        "without the encoder",
        &[&common[..], &nominal_args[..]].concat(),
    );
}
