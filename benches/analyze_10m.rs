//! Benchmark of the issue-2 target: `analyze` of a 10-million-row CSV (time, vibration,
//! 60-pulse encoder; about 300 MB) in at most 2 s wall and 1 GB peak memory on a 2-core
//! machine, and CSV parsing at 300 MB/s or more.
//!
//! `cargo bench --bench analyze_10m` generates the file once under `target/bench-data/`, then
//! times (1) the CSV reader alone with 1 and 2 threads and (2) the whole analysis (read,
//! encoder edges, spline angle, ASA over planet revolutions, difference signal, indicators,
//! amplitude spectrum and peaks) in this process, and (3) the `motorgear analyze` binary itself
//! as a user runs it, with its wall time and its peak resident memory (`ru_maxrss` from
//! `wait4`). Timings are printed, never asserted.

use std::f64::consts::TAU;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use motorgear::analysis::{
    analyze_records, AnalysisOptions, EncoderKind, Gearbox, Outputs, Target,
};
use motorgear::ingest::{read_columns, ReadOptions};
use motorgear::progress::Silent;

const ROWS: usize = 10_000_000;
const FS: f64 = 20_000.0;

fn generate(path: &Path) -> std::io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
    writeln!(w, "time,vibration,encoder")?;
    let ratio = 13.0 * 62.0 / (24.0 * 75.0);
    let mut state: u64 = 12345;
    for i in 0..ROWS {
        let t = i as f64 / FS;
        let a = TAU * 14.911 * t + 14.911 * 0.03 / 0.5 * (1.0 - (TAU * 0.5 * t).cos());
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

/// Runs the release `motorgear` binary with `args`, output discarded, and returns its wall
/// time (s) and peak resident memory (MB).
// The child is reaped by `wait4` (for its rusage), which clippy cannot see.
#[allow(clippy::zombie_processes)]
fn run_cli(args: &[&str]) -> (f64, f64) {
    use std::os::unix::process::ExitStatusExt;
    let t = Instant::now();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("start motorgear");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value, and wait4 only writes into the two
    // out-parameters, which live for the call.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = t.elapsed().as_secs_f64();
    assert_eq!(waited, pid, "wait4 failed");
    let status = std::process::ExitStatus::from_raw(status);
    assert!(status.success(), "motorgear analyze failed: {status}");
    // ru_maxrss is in kilobytes on Linux.
    (wall, usage.ru_maxrss as f64 / 1024.0)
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

    for threads in [1, 2] {
        let opts = ReadOptions {
            threads,
            ..ReadOptions::default()
        };
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let table = read_columns(
                &path,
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

    let options = AnalysisOptions {
        signal: vec!["vibration".into()],
        time: Some("time".into()),
        encoder: Some("encoder".into()),
        encoder_kind: Some(EncoderKind::Pulses),
        ppr: Some(60),
        target: Target::Planet,
        gearbox: Some(Gearbox::Paper),
        ..AnalysisOptions::default()
    };
    let label = path.to_string_lossy().into_owned();
    let files = [(path.as_path(), label.as_str())];
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..3 {
        let t = Instant::now();
        let report =
            analyze_records(&files, &options, 0, Outputs::default(), &Silent).expect("analysis");
        times.push(t.elapsed().as_secs_f64());
        last = Some(report);
    }
    let report = last.expect("ran");
    let r = &report.records[0];
    println!(
        "analyze (read + encoder + ASA over {} planet revolutions at {} points + indicators + spectrum + peaks): runs {:?} s, best {:.3} s",
        r.asa.revolutions,
        r.asa.samples_per_rev,
        times.iter().map(|t| (t * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        times.iter().copied().fold(f64::INFINITY, f64::min)
    );
    println!(
        "  fm4 {:.3}, m6a {:.3}, kurtosis {:.3}",
        r.indicators.fm4.unwrap_or(f64::NAN),
        r.indicators.m6a.unwrap_or(f64::NAN),
        r.indicators.kurtosis.unwrap_or(f64::NAN)
    );
    if let Some(mb) = peak_rss_mb() {
        println!("peak resident memory of this process: {mb:.0} MB");
    }

    // The binary, as a user runs it (JSON report to /dev/null).
    let path_arg = path.to_string_lossy().into_owned();
    let args = [
        "analyze",
        path_arg.as_str(),
        "--signal",
        "vibration",
        "--time",
        "time",
        "--encoder",
        "encoder",
        "--encoder-kind",
        "pulses",
        "--ppr",
        "60",
        "--target",
        "planet",
        "--gearbox",
        "paper",
        "--json",
    ];
    let runs: Vec<(f64, f64)> = (0..3).map(|_| run_cli(&args)).collect();
    println!(
        "motorgear analyze (process): wall {:?} s, peak RSS {:?} MB",
        runs.iter()
            .map(|r| (r.0 * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>(),
        runs.iter().map(|r| r.1.round()).collect::<Vec<_>>()
    );
}
