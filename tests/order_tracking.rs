//! Records without an encoder through the whole analysis: a speed that wobbles is order
//! tracked (and the indicators match the encoder-driven ones), a track that cannot work
//! falls back to one constant period with a warning, and on the steady real records the
//! constant period is the one of largest synchronous energy.

mod common;

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

use common::{data, motorgear, write};
use motorgear::analysis::{analyze_records, AnalysisOptions, Outputs};
use motorgear::diagnostics::sync_energy::synchronous_energy;
use motorgear::ingest::{read_columns, ReadOptions};
use motorgear::progress::Silent;
use serde_json::Value;

fn json(run: &common::Run) -> Value {
    assert_eq!(run.code, 0, "stderr: {}", run.stderr);
    serde_json::from_str(&run.stdout).expect("valid JSON")
}

/// A sun-shaft record of the paper's stage at 10 kHz, 4 s, the sun at 15 Hz ± 6 % (0.5 Hz):
/// mesh and second harmonic, a sun fault once per revolution, a tone fixed in time, a little
/// deterministic noise; columns `time,vib,theta` (the true sun angle, rad).
fn wobbling_record() -> String {
    let fs = 10_000.0;
    let mesh = 13.0 * 62.0 / 75.0;
    let mut s = String::from("time,vib,theta\n");
    let mut state = 7u64;
    for i in 0..40_000 {
        let t = i as f64 / fs;
        let th = TAU * 15.0 * t + 15.0 * 0.06 / 0.5 * (1.0 - (TAU * 0.5 * t).cos());
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.5;
        let bump = (-((th.rem_euclid(TAU) - 2.0) / 0.05).powi(2)).exp();
        let v = (mesh * th).sin()
            + 0.4 * (2.0 * mesh * th + 0.3).cos()
            + bump
            + 0.4 * (TAU * 310.0 * t).sin()
            + noise;
        let _ = writeln!(s, "{t:.5},{v:.6},{th:.9}");
    }
    s
}

#[test]
fn a_wobbling_speed_is_tracked_like_an_encoder() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "wobble.csv", &wobbling_record());
    let p = p.to_str().unwrap();
    let stage = ["--zs", "13", "--zp", "24", "--zr", "62", "--planets", "4"];
    let run = |extra: &[&str]| {
        let mut args = vec!["analyze", p, "--signal", "vib", "--time", "time", "--json"];
        args.extend_from_slice(&stage);
        args.extend_from_slice(extra);
        json(&motorgear(&args))["records"][0].clone()
    };
    let encoder = run(&["--encoder", "theta", "--encoder-kind", "angle"]);
    let auto = run(&["--shaft-hz", "15", "--waveforms"]);
    let constant = run(&["--shaft-hz", "15", "--period-method", "mesh"]);
    let fm4 = |r: &Value| r["indicators"]["fm4"].as_f64().unwrap();
    let m6a = |r: &Value| r["indicators"]["m6a"].as_f64().unwrap();
    // `auto` sees the speed vary and tracks.
    assert_eq!(auto["asa"]["source"], "order-tracked", "{}", auto["asa"]);
    assert_eq!(auto["asa"]["period_method"], "track");
    let w = auto["warnings"].to_string();
    assert!(
        w.contains("speed varies") && w.contains("follows the order-tracked angle"),
        "{w}"
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(
        rel(fm4(&auto), fm4(&encoder)) < 0.03 && rel(m6a(&auto), m6a(&encoder)) < 0.05,
        "tracked FM4 {} M6A {}, encoder {} {}",
        fm4(&auto),
        m6a(&auto),
        fm4(&encoder),
        m6a(&encoder)
    );
    // The constant period smears the fault.
    assert!(fm4(&constant) < 0.5 * fm4(&encoder), "{}", fm4(&constant));
    assert!(constant["warnings"]
        .to_string()
        .contains("use period_method track"));
    // Quality figures and the speed profile: 15 Hz ± 6 % (means over one revolution).
    let q = &auto["asa"]["order_tracking"];
    let f = |k: &str| q[k].as_f64().unwrap();
    assert!(
        f("band_snr_db") > 20.0 && f("phase_jitter_rad") < 0.1,
        "{q}"
    );
    assert!((f("mean_speed_hz") - 15.0).abs() < 0.2, "{q}");
    assert!(
        (f("min_speed_hz") - 15.0 * 0.94).abs() < 0.1
            && (f("max_speed_hz") - 15.0 * 1.06).abs() < 0.1,
        "{q}"
    );
    let curve = &auto["waveforms"]["speed"];
    let times = curve["time_s"].as_array().unwrap();
    let speeds = curve["speed_hz"].as_array().unwrap();
    assert_eq!(times.len(), speeds.len());
    // Inside the ends, where the final band-pass (±0.087 orders) rings over a few revolutions.
    for (t, v) in times.iter().zip(speeds).step_by(37) {
        let t = t.as_f64().unwrap();
        if !(0.5..3.5).contains(&t) {
            continue;
        }
        // The mean speed over one revolution of a sinusoid of 0.5 Hz: the amplitude keeps
        // sinc(0.5 Hz / 15 Hz) ≈ 0.998 of itself.
        let truth = 15.0 * (1.0 + 0.06 * (TAU * 0.5 * t).sin());
        assert!(
            (v.as_f64().unwrap() - truth).abs() < 0.05,
            "{t}: {v} vs {truth}"
        );
    }
}

#[test]
fn a_track_that_cannot_work_falls_back_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "wobble.csv", &wobbling_record());
    // Order 7.3 holds no line.
    let r = json(&motorgear(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--time",
        "time",
        "--shaft-hz",
        "15",
        "--period-method",
        "track",
        "--track-order",
        "7.3",
        "--speed-range",
        "0.05",
        "--json",
    ]))["records"][0]
        .clone();
    assert_eq!(r["asa"]["source"], "period-estimated");
    assert_ne!(r["asa"]["period_method"], "track");
    let w = r["warnings"].to_string();
    assert!(
        w.contains("order tracking failed (no line of order 7.3000"),
        "{w}"
    );
    // Options that make no sense are refused before reading.
    let bad = motorgear(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--time",
        "time",
        "--shaft-hz",
        "15",
        "--speed-range",
        "0.7",
    ]);
    assert_ne!(bad.code, 0);
    assert!(bad.stderr.contains("speed_range"), "{}", bad.stderr);
}

/// On the steady real records the refined period is the one of largest synchronous energy,
/// found here by an exhaustive scan at 0.01 samples over ±1 sample of the unrefined one.
#[test]
fn the_refined_period_holds_the_most_synchronous_energy() {
    for name in [
        "gfd_healthy_30hz_load0.csv",
        "gfd_broken_tooth_30hz_load0.csv",
    ] {
        let path = data(name);
        let opts = AnalysisOptions {
            signal: vec!["a1".into()],
            period_samples: Some(2151.0),
            ..Default::default()
        };
        let report = analyze_records(
            &[(Path::new(&path), name)],
            &opts,
            0,
            Outputs::default(),
            &Silent,
        )
        .unwrap();
        let asa = &report.records[0].asa;
        let refined = asa.period_samples.unwrap();
        let start = asa.period_unrefined_samples.unwrap();
        let gain = asa.period_refinement_gain_percent.unwrap();
        let table = read_columns(
            Path::new(&path),
            name,
            &["a1"],
            &ReadOptions::default(),
            &|| false,
        )
        .unwrap();
        let x = table.column("a1").unwrap().values.as_slice();
        let (mut best, mut e_best) = (start, f64::NEG_INFINITY);
        for k in -100..=100 {
            let p = start + 0.01 * f64::from(k);
            let e = synchronous_energy(&[x], p, 1.0, None).unwrap();
            if e > e_best {
                (best, e_best) = (p, e);
            }
        }
        eprintln!(
            "{name}: estimate {start:.3}, refined {refined:.3}, scan {best:.3}, gain {gain:.3} %"
        );
        assert!(
            (refined - best).abs() <= 0.05,
            "{name}: refined {refined}, best of the scan {best} (estimate {start})"
        );
        assert!(gain >= 0.0, "{name}: {gain}");
        // And it holds at least as much as the scan's best.
        let e_refined = synchronous_energy(&[x], refined, 1.0, None).unwrap();
        assert!(
            e_refined >= e_best * (1.0 - 1e-4),
            "{name}: {e_refined} < {e_best}"
        );
    }
}

/// The rows of a CSV whose `time` (first column) lies in `[t0, t1]`, with the header.
fn rows_between(text: &str, t0: f64, t1: f64) -> String {
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let t: f64 = l.split(',').next().unwrap().parse().unwrap();
        if (t0..=t1).contains(&t) {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

/// The simulator's coupled record with a broken rotor bar (`b1g0`: the motor's 2sf₁ torque
/// ripple moves the speed) analysed from the planet-sun mesh force alone, with only a
/// nominal sun speed: the indicators are close to the ones its true sun angle gives over the
/// same span (the tracked angle is trusted where the tracker's band-pass has settled, so the
/// tracked average leaves out the record's ends; the encoder's is taken on those rows).
#[test]
fn a_coupled_broken_bar_record_without_its_sun_angle_matches_the_encoder() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("b1g0.csv");
    let csv = csv.to_str().unwrap();
    let sim = motorgear(&[
        "simulate",
        "--preset",
        "b1g0",
        "--duration",
        "3",
        "--out",
        csv,
        "--json",
    ]);
    let doc = json(&sim);
    // The nominal speed a user would give: the motor's predicted operating point, to 0.1 Hz
    // (the analysis finds the true mean within its tolerance).
    let predicted = doc["motor"]["operating_point"]["rotor_speed_hz"]
        .as_f64()
        .unwrap();
    let nominal = format!("{predicted:.1}");
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec![
            "analyze",
            file,
            "--signal",
            "f_sp1",
            "--time",
            "time",
            "--gearbox",
            "paper",
            "--json",
        ];
        args.extend_from_slice(extra);
        json(&motorgear(&args))["records"][0].clone()
    };
    let encoder_args = ["--encoder", "sun_angle", "--encoder-kind", "angle"];
    let encoder = run(csv, &encoder_args);
    let auto = run(csv, &["--shaft-hz", &nominal]);
    let tracked = run(csv, &["--shaft-hz", &nominal, "--period-method", "track"]);
    assert_eq!(
        tracked["asa"]["source"], "order-tracked",
        "{}",
        tracked["asa"]
    );
    // The encoder's average over the tracked average's span.
    let span = |k: &str| tracked["asa"][k].as_f64().unwrap();
    let text = std::fs::read_to_string(csv).unwrap();
    let part = write(
        dir.path(),
        "span.csv",
        &rows_between(&text, span("start_s") - 1e-3, span("end_s") + 1e-3),
    );
    let encoder_span = run(part.to_str().unwrap(), &encoder_args);
    let rel = |a: &Value, b: &Value, k: &str| {
        let (x, y) = (
            a["indicators"][k].as_f64().unwrap(),
            b["indicators"][k].as_f64().unwrap(),
        );
        (x - y).abs() / y
    };
    // `auto` sees no drift in the mesh period's halves here and averages over one constant
    // period; shown, not asserted (see docs/order-tracking.md).
    eprintln!(
        "auto: source {}, FM4 {} M6A {} (encoder over the whole record {} {})",
        auto["asa"]["source"],
        auto["indicators"]["fm4"],
        auto["indicators"]["m6a"],
        encoder["indicators"]["fm4"],
        encoder["indicators"]["m6a"]
    );
    let (name, r, truth) = ("track", &tracked, &encoder_span);
    let (fm4, m6a, kurtosis) = (
        rel(r, truth, "fm4"),
        rel(r, truth, "m6a"),
        rel(r, truth, "kurtosis"),
    );
    eprintln!(
        "{name}: source {}, FM4 {} (encoder {}), M6A {} ({}), kurtosis {} ({})",
        r["asa"]["source"],
        r["indicators"]["fm4"],
        truth["indicators"]["fm4"],
        r["indicators"]["m6a"],
        truth["indicators"]["m6a"],
        r["indicators"]["kurtosis"],
        truth["indicators"]["kurtosis"],
    );
    // The healthy simulated gear's difference signal is mostly the high modes' ringing
    // at the stiffness jumps, hundreds of orders up, where an angle error of 10⁻⁴ of a
    // revolution already moves the phase by a tenth of a cycle; M6A, a sixth moment,
    // moves about six times as much as the residual's peaks do. Measured: track FM4
    // 0.3 %, M6A 16 %, kurtosis 7 % off.
    assert!(
        fm4 < 0.06 && m6a < 0.25 && kurtosis < 0.10,
        "{name}: FM4 off by {fm4:.3}, M6A by {m6a:.3}, kurtosis by {kurtosis:.3}: {}",
        r["asa"]
    );
    // The tracked speed is the sun's: its mean within 0.1 % of the simulated one.
    let mean = tracked["asa"]["order_tracking"]["mean_speed_hz"]
        .as_f64()
        .unwrap();
    let truth = encoder["asa"]["encoder_mean_speed_hz"].as_f64().unwrap();
    assert!((mean / truth - 1.0).abs() < 1e-3, "{mean} vs {truth}");
}
