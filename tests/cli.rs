//! The command line end to end: frequencies, analysis of synthetic and real records, and
//! every kind of bad input reported with file, line and column and a non-zero exit.

mod common;

use common::{data, motorgear, write, Synthetic};
use serde_json::Value;

fn json(run: &common::Run) -> Value {
    assert_eq!(run.code, 0, "stderr: {}", run.stderr);
    serde_json::from_str(&run.stdout).expect("valid JSON")
}

#[test]
fn frequencies_match_the_paper() {
    let v = json(&motorgear(&["frequencies", "--sun-hz", "14.911", "--json"]));
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("mesh_hz") - 160.24).abs() < 0.005, "{}", f("mesh_hz"));
    assert!((f("carrier_hz") - 2.585).abs() < 0.0005);
    assert!((f("planet_spin_hz") - 6.677).abs() < 0.0005);
    let m = &v["motor"];
    assert!((m["slot_harmonics_hz"][0]["lower_hz"].as_f64().unwrap() - 566.44).abs() < 0.01);
    assert!(
        (m["broken_bar_sidebands_hz"][0]["lower_hz"]
            .as_f64()
            .unwrap()
            - 29.644)
            .abs()
            < 1e-3
    );
    // The table form prints too.
    let t = motorgear(&["frequencies", "--sun-hz", "14.911"]);
    assert_eq!(t.code, 0);
    assert!(t.stdout.contains("160.2435"));
    let bad = motorgear(&["frequencies", "--sun-hz", "0"]);
    assert_ne!(bad.code, 0);
    assert!(bad.stderr.contains("positive"));
}

#[test]
fn real_records_without_encoder_estimate_the_period_and_separate() {
    let healthy = data("gfd_healthy_30hz_load0.csv");
    let broken = data("gfd_broken_tooth_30hz_load0.csv");
    let v = json(&motorgear(&[
        "analyze",
        &healthy,
        &broken,
        "--signal",
        "a1",
        "--period-samples",
        "2151",
        "--baseline",
        "1",
        "--json",
    ]));
    let recs = v["records"].as_array().unwrap();
    assert_eq!(recs.len(), 2);
    for r in recs {
        let p = r["asa"]["period_samples"].as_f64().unwrap();
        assert!((p - 2151.0).abs() < 2.0, "period {p}");
        assert_eq!(r["asa"]["revolutions"].as_u64().unwrap(), 41);
        assert!(r["asa"]["mean_speed_hz"].is_null(), "no fs, no speed");
        assert_eq!(r["asa"]["source"], "period-estimated");
        // The gearbox is not described: no mesh to estimate the period from, so whole
        // revolutions are compared, and the regular signal is found in the data: the rig's
        // mesh, order 160, among the orders named in the warning.
        assert_eq!(r["asa"]["period_method"], "autocorrelation");
        assert_eq!(r["asa"]["kinematics"], "unknown");
        assert!(r["asa"]["mesh_order"].is_null());
        let orders: Vec<u64> = r["asa"]["dominant_orders"]["orders"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o["order"].as_u64().unwrap())
            .collect();
        assert!(orders.contains(&160), "{orders:?}");
        let warnings = r["warnings"].to_string();
        assert!(
            warnings.contains("the gearbox is unknown") && warnings.contains("160"),
            "{warnings}"
        );
        assert!(!warnings.contains("not from the mesh"), "{warnings}");
    }
    let healthy_with = |method: &str, extra: &[&str]| {
        let mut args = vec![
            "analyze",
            &healthy,
            "--signal",
            "a1",
            "--period-samples",
            "2151",
            "--period-method",
            method,
            "--json",
        ];
        args.extend_from_slice(extra);
        motorgear(&args)
    };
    let healthy_by = |method: &str| healthy_with(method, &[]);
    // Asked for whole revolutions, the same period comes without the fallback warning.
    let explicit = json(&healthy_by("autocorrelation"));
    let r = &explicit["records"][0];
    assert_eq!(
        r["asa"]["period_samples"].as_f64(),
        recs[0]["asa"]["period_samples"].as_f64()
    );
    assert!(!r["warnings"].to_string().contains("not from the mesh"));
    // The mesh method needs a mesh order; without one it refuses, naming the way out.
    let e = healthy_by("mesh");
    assert_eq!(e.code, 1);
    assert!(
        e.stderr.contains("period_method") && e.stderr.contains("autocorrelation"),
        "{}",
        e.stderr
    );
    // With the paper's stage assumed, the default method falls back from its mesh to whole
    // revolutions (nothing repeats at that mesh period on this rig) and says why; the mesh
    // method alone refuses.
    let paper = |method: &str| healthy_with(method, &["--gearbox", "paper"]);
    let r = &json(&paper("auto"))["records"][0];
    assert_eq!(r["asa"]["period_method"], "autocorrelation");
    assert_eq!(r["asa"]["kinematics"], "paper");
    let warnings = r["warnings"].to_string();
    assert!(
        warnings.contains("not from the mesh") && warnings.contains("below 0.3"),
        "{warnings}"
    );
    let e = paper("mesh");
    assert_eq!(e.code, 1);
    assert!(
        e.stderr.contains("mesh does not dominate") && e.stderr.contains("autocorrelation"),
        "{}",
        e.stderr
    );
    assert_eq!(recs[0]["baseline"], true);
    assert_eq!(recs[0]["iratio_percent"]["fm4"].as_f64().unwrap(), 0.0);
    let share = |r: &Value| {
        r["indicators"]["rms"].as_f64().unwrap() / r["indicators"]["rms_raw"].as_f64().unwrap()
    };
    // The broken-tooth record is more synchronous with the shaft than the healthy one.
    assert!(
        share(&recs[1]) > share(&recs[0]) + 0.05,
        "{} {}",
        share(&recs[0]),
        share(&recs[1])
    );
    // IRatio is eq 14 against the one baseline record.
    let fm4 = |r: &Value| r["indicators"]["fm4"].as_f64().unwrap();
    let ir = recs[1]["iratio_percent"]["fm4"].as_f64().unwrap();
    assert!((ir - (fm4(&recs[1]) - fm4(&recs[0])) / fm4(&recs[0]) * 100.0).abs() < 1e-9);
    // With an assumed sample rate the speed follows from the period: 64.5 kHz / 2151 ≈ 30 Hz.
    let v = json(&motorgear(&[
        "analyze",
        &healthy,
        "--signal",
        "a1",
        "--fs",
        "64500",
        "--shaft-hz",
        "30",
        "--json",
    ]));
    let s = v["records"][0]["asa"]["mean_speed_hz"].as_f64().unwrap();
    assert!((s - 30.0).abs() < 0.1, "{s}");
    assert!(v["records"][0]["iratio_percent"]["fm4"].is_null());
    assert!(v["records"][0]["iratio_undefined"]["fm4"]
        .as_str()
        .unwrap()
        .contains("no baseline"));
}

#[test]
fn synthetic_record_with_encoder_detects_the_planet_fault() {
    let dir = tempfile::tempdir().unwrap();
    let mk = |impulse: f64, seed: u64| Synthetic {
        fs: 20_000.0,
        seconds: 6.0,
        sun_hz: 14.911,
        fluct: 0.05,
        impulse,
        seed,
    };
    let h = write(dir.path(), "healthy.csv", &mk(0.0, 1).csv());
    let f = write(dir.path(), "faulty.csv", &mk(2.0, 2).csv());
    let (h, f) = (h.to_str().unwrap(), f.to_str().unwrap());
    let v = json(&motorgear(&[
        "analyze",
        h,
        f,
        "--signal",
        "vib",
        "--time",
        "time",
        "--encoder",
        "enc",
        "--encoder-kind",
        "pulses",
        "--ppr",
        "60",
        "--target",
        "planet",
        "--gearbox",
        "paper",
        "--baseline",
        "1",
        "--json",
        "--spectra",
    ]));
    let r = &v["records"].as_array().unwrap();
    let asa = &r[0]["asa"];
    assert_eq!(asa["target"], "planet");
    assert_eq!(asa["mesh_order"].as_f64().unwrap(), 24.0);
    assert_eq!(asa["mesh_order_is_integer"], true);
    let pulses = asa["pulses"].as_f64().unwrap();
    let expect = mk(0.0, 1).sun_angle(6.0) / std::f64::consts::TAU * 60.0;
    assert!((pulses - expect).abs() < 2.0, "{pulses} vs {expect}");
    let planet_hz = asa["mean_speed_hz"].as_f64().unwrap();
    assert!((planet_hz - 6.6768).abs() < 0.05, "{planet_hz}");
    assert!((asa["encoder_mean_speed_hz"].as_f64().unwrap() - 14.911).abs() < 0.1);
    // Healthy: the difference signal is a sine plus noise (FM4 near 1.5); the impulse lifts it.
    let fm4h = r[0]["indicators"]["fm4"].as_f64().unwrap();
    let fm4f = r[1]["indicators"]["fm4"].as_f64().unwrap();
    assert!(fm4h < 2.0, "{fm4h}");
    assert!(fm4f > 4.0 * fm4h, "{fm4h} {fm4f}");
    assert!(
        r[1]["iratio_percent"]["m6a"].as_f64().unwrap()
            > r[1]["iratio_percent"]["fm4"].as_f64().unwrap()
    );
    // The order spectrum's largest peak is the mesh order, labelled.
    let peaks = r[0]["peaks"].as_array().unwrap();
    let top_order = peaks.iter().find(|p| p["spectrum"] == "order").unwrap();
    assert_eq!(top_order["order"].as_f64().unwrap(), 24.0);
    assert_eq!(top_order["label"], "mesh_order×1");
    // In the amplitude spectrum the ±5 % speed fluctuation spreads the mesh line over
    // sidebands (that is why the ASA is needed), but the planet's spin stands out, labelled.
    let spin = peaks
        .iter()
        .find(|p| p["spectrum"] == "amplitude" && p["label"] == "planet_spin_hz×1")
        .expect("planet spin peak");
    assert!((spin["frequency_hz"].as_f64().unwrap() - 6.677).abs() < 0.1);
    let spectra = &r[0]["spectra"];
    assert!(
        spectra["amplitude"]["frequency_hz"]
            .as_array()
            .unwrap()
            .len()
            > 1000
    );
    assert_eq!(
        spectra["order"]["order"].as_array().unwrap().len(),
        asa["samples_per_rev"].as_u64().unwrap() as usize / 2 + 1
    );
    assert!(spectra["psd"]["psd_per_hz"].is_array());
}

#[test]
fn separate_encoder_file_with_pulse_times() {
    let dir = tempfile::tempdir().unwrap();
    let fs = 10_000.0;
    let n = 50_000;
    let mut sig = String::from("vib\n");
    let mut enc = String::from("pulse_s\n");
    let period = 0.05; // 20 Hz shaft, one pulse per revolution
    for i in 0..n {
        let t = i as f64 / fs;
        let th = std::f64::consts::TAU * t / period;
        sig.push_str(&format!(
            "{:.6}\n",
            (10.0 * th).sin() + 0.2 * (3.0 * th).cos()
        ));
    }
    for k in 0..100 {
        enc.push_str(&format!("{:.7}\n", k as f64 * period));
    }
    let s = write(dir.path(), "sig.csv", &sig);
    let e = write(dir.path(), "enc.csv", &enc);
    let v = json(&motorgear(&[
        "analyze",
        s.to_str().unwrap(),
        "--signal",
        "vib",
        "--fs",
        "10000",
        "--encoder-file",
        e.to_str().unwrap(),
        "--encoder",
        "pulse_s",
        "--encoder-kind",
        "pulse-times",
        "--mesh-order",
        "10",
        "--json",
    ]));
    let r = &v["records"][0];
    assert_eq!(r["asa"]["source"], "pulse-times");
    // Pulses at 0, 0.05, ..., 4.95 s span 99 whole revolutions.
    assert_eq!(r["asa"]["revolutions"].as_u64().unwrap(), 99);
    assert!((r["asa"]["mean_speed_hz"].as_f64().unwrap() - 20.0).abs() < 1e-6);
    // Order 10 is the mesh: the difference is the order-3 cosine, FM4 = 1.5.
    assert!((r["indicators"]["fm4"].as_f64().unwrap() - 1.5).abs() < 1e-3);
}

/// Runs an analysis expected to fail and returns its message.
fn failure(args: &[&str]) -> String {
    let run = motorgear(args);
    assert_eq!(run.code, 1, "expected failure, stdout {}", run.stdout);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run.stderr
}

fn encoder_record(rows: usize) -> String {
    let mut s = String::from("time,vib,enc\n");
    for i in 0..rows {
        let enc = if (i / 10) % 2 == 0 { 0 } else { 1 };
        s.push_str(&format!(
            "{:.4},{:.4},{}\n",
            i as f64 * 0.001,
            (i as f64 * 0.3).sin(),
            enc
        ));
    }
    s
}

#[test]
fn bad_input_is_reported_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let base = encoder_record(2000);
    let analyze = |name: &str, text: &str, extra: &[&str]| {
        let p = write(dir.path(), name, text);
        let path = p.to_str().unwrap().to_string();
        let mut args = vec!["analyze", &path, "--signal", "vib", "--time", "time"];
        if !extra.contains(&"--encoder") {
            args.extend_from_slice(&["--encoder", "enc"]);
        }
        args.extend_from_slice(extra);
        failure(&args.iter().map(|s| &**s).collect::<Vec<_>>())
    };
    let with_line = |line: usize, new: &str| {
        let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
        lines[line - 1] = new.to_string();
        lines.join("\n") + "\n"
    };
    let e = analyze("nonnum.csv", &with_line(5, "0.0030,abc,0"), &[]);
    assert!(
        e.contains("nonnum.csv")
            && e.contains("line 5")
            && e.contains("column 2")
            && e.contains("vib")
            && e.contains("abc"),
        "{e}"
    );
    let e = analyze("nan.csv", &with_line(7, "0.0050,NaN,0"), &[]);
    assert!(e.contains("line 7") && e.contains("NaN"), "{e}");
    let e = analyze("inf.csv", &with_line(8, "0.0060,1,inf"), &[]);
    assert!(
        e.contains("line 8") && e.contains("column 3") && e.contains("enc"),
        "{e}"
    );
    let e = analyze("count.csv", &with_line(9, "0.0070,1"), &[]);
    assert!(
        e.contains("line 9") && e.contains('3') && e.contains('2'),
        "{e}"
    );
    let e = analyze("missing.csv", &base.replacen("enc", "tach", 1), &[]);
    assert!(
        e.contains("enc") && e.contains("not found") && e.contains("tach"),
        "{e}"
    );
    let e = analyze(
        "dup.csv",
        &base.replacen("time,vib,enc", "time,vib,vib", 1),
        &["--encoder", "time"],
    );
    assert!(e.contains("vib") && e.contains("twice"), "{e}");
    let e = analyze("backwards.csv", &with_line(12, "0.0001,1,0"), &[]);
    assert!(e.contains("line 12") && e.contains("time"), "{e}");
    let mut gap: Vec<String> = base.lines().map(str::to_string).collect();
    gap.remove(100);
    let e = analyze("gap.csv", &(gap.join("\n") + "\n"), &[]);
    assert!(e.contains("line 101") && e.contains("uniform"), "{e}");
    let flat = encoder_record(2000).replace(",1\n", ",0\n");
    let e = analyze("flat.csv", &flat, &[]);
    assert!(e.contains("enc") && e.contains("pulses"), "{e}");
    // 2000 rows at 1 kHz with a pulse every 20 ms is 1.9 revolutions at 1 ppr... of 5 ppr: 19.
    let e = analyze("short.csv", &base, &["--ppr", "100"]);
    assert!(e.contains("revolutions") && e.contains("short.csv"), "{e}");
    let e = analyze("empty.csv", "", &[]);
    assert!(e.contains("empty.csv") && e.contains("header"), "{e}");
    let e = analyze("header_only.csv", "time,vib,enc\n", &[]);
    assert!(e.contains("no data rows"), "{e}");
    // Options: contradictions and absurd values name the option.
    let e = analyze("opts.csv", &base, &["--fs", "1000"]);
    assert!(e.contains("fs") && e.contains("not both"), "{e}");
    let e = analyze("opts2.csv", &base, &["--samples-per-rev", "1000"]);
    assert!(
        e.contains("samples_per_rev") && e.contains("power of two"),
        "{e}"
    );
    let e = failure(&[
        "analyze",
        "/nonexistent/x.csv",
        "--signal",
        "vib",
        "--fs",
        "1",
        "--period-samples",
        "100",
    ]);
    assert!(e.contains("/nonexistent/x.csv"), "{e}");
    // A speed encoder must not run backwards.
    let speed = base.replace(",0\n", ",30\n").replace(",1\n", ",30\n");
    let mut lines: Vec<&str> = speed.lines().collect();
    lines[9] = "0.0080,0.5,-30";
    let e = analyze(
        "speed.csv",
        &(lines.join("\n") + "\n"),
        &["--encoder", "enc", "--encoder-kind", "speed"],
    );
    assert!(
        e.contains("line 10") && e.contains("enc") && e.contains("-30"),
        "{e}"
    );
}

#[test]
fn time_in_milliseconds_is_caught_by_the_nominal_speed() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = String::from("time_ms,vib\n");
    for i in 0..5000 {
        s.push_str(&format!("{},{:.4}\n", i, (i as f64 * 0.1).sin()));
    }
    let p = write(dir.path(), "ms.csv", &s);
    let e = failure(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--time",
        "time_ms",
        "--shaft-hz",
        "30",
    ]);
    assert!(e.contains("shaft_hz") && e.contains("seconds"), "{e}");
}

#[test]
fn angle_file_at_its_own_rate_and_speed_column_give_the_same_average() {
    let dir = tempfile::tempdir().unwrap();
    let fs = 10_000.0;
    let n = 60_000;
    // Sun shaft at 12.5 Hz ± 4 % (0.9 Hz), a carrier-periodic vibration (mesh order 62).
    let sun = |t: f64| {
        std::f64::consts::TAU * 12.5 * t
            + 12.5 * 0.04 / 0.9 * (1.0 - (std::f64::consts::TAU * 0.9 * t).cos())
    };
    let speed = |t: f64| 12.5 * (1.0 + 0.04 * (std::f64::consts::TAU * 0.9 * t).sin());
    let c = 13.0 / 75.0;
    let mut sig = String::from("time,vib,speed\n");
    for i in 0..n {
        let t = i as f64 / fs;
        let th = c * sun(t);
        let v = (62.0 * th).sin() + 0.5 * (2.0 * th).cos() + 0.25 * (5.0 * th).sin();
        sig.push_str(&format!("{t:.6},{v:.7},{:.7}\n", speed(t)));
    }
    // The angle logged at 1 kHz, wrapped to [0, 2π).
    let mut enc = String::from("t_enc,angle\n");
    for k in 0..=6000 {
        let t = k as f64 / 1000.0;
        enc.push_str(&format!(
            "{t:.4},{:.8}\n",
            sun(t).rem_euclid(std::f64::consts::TAU)
        ));
    }
    let s = write(dir.path(), "sig.csv", &sig);
    let e = write(dir.path(), "angle.csv", &enc);
    let (s, e) = (s.to_str().unwrap(), e.to_str().unwrap());
    let common = [
        "--signal",
        "vib",
        "--time",
        "time",
        "--target",
        "carrier",
        "--gearbox",
        "paper",
        "--json",
        "--waveforms",
    ];
    let mut a: Vec<&str> = vec![
        "analyze",
        s,
        "--encoder-file",
        e,
        "--encoder",
        "angle",
        "--encoder-kind",
        "angle",
        "--encoder-time",
        "t_enc",
    ];
    a.extend_from_slice(&common);
    let by_angle = json(&motorgear(&a));
    let mut b: Vec<&str> = vec![
        "analyze",
        s,
        "--encoder",
        "speed",
        "--encoder-kind",
        "speed",
    ];
    b.extend_from_slice(&common);
    let by_speed = json(&motorgear(&b));
    for v in [&by_angle, &by_speed] {
        let r = &v["records"][0];
        assert_eq!(r["asa"]["mesh_order"].as_f64().unwrap(), 62.0);
        assert!((r["asa"]["mean_speed_hz"].as_f64().unwrap() - 12.5 * c).abs() < 0.02);
        // Difference = the order 2 and 5 components: FM4 of 0.5cos2θ + 0.25sin5θ.
        let asa: Vec<f64> = r["waveforms"]["asa"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let nn = asa.len() as f64;
        for (k, x) in asa.iter().enumerate() {
            let th = std::f64::consts::TAU * k as f64 / nn;
            let expect = (62.0 * th).sin() + 0.5 * (2.0 * th).cos() + 0.25 * (5.0 * th).sin();
            assert!((x - expect).abs() < 0.02, "{k}: {x} vs {expect}");
        }
    }
    assert_eq!(by_angle["records"][0]["asa"]["source"], "angle");
    assert_eq!(by_speed["records"][0]["asa"]["source"], "speed");
}

#[test]
fn constant_speed_mesh_line_is_labelled_with_eq_8() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Synthetic {
        fs: 20_000.0,
        seconds: 4.0,
        sun_hz: 14.911,
        fluct: 0.0,
        impulse: 0.0,
        seed: 3,
    };
    let p = write(dir.path(), "steady.csv", &rec.csv());
    let v = json(&motorgear(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--time",
        "time",
        "--encoder",
        "enc",
        "--ppr",
        "60",
        "--target",
        "planet",
        "--gearbox",
        "paper",
        "--json",
    ]));
    let peaks = v["records"][0]["peaks"].as_array().unwrap();
    let top = peaks.iter().find(|p| p["spectrum"] == "amplitude").unwrap();
    assert_eq!(top["label"], "mesh_hz×1");
    assert!(
        (top["frequency_hz"].as_f64().unwrap() - 160.2435).abs() < 0.05,
        "{top}"
    );
    assert!(
        (top["amplitude"].as_f64().unwrap() - 1.0).abs() < 0.02,
        "{top}"
    );
    assert!(peaks.iter().any(|p| p["label"] == "mesh_hz×2"));
}

#[test]
fn encoder_problems_are_explained() {
    let dir = tempfile::tempdir().unwrap();
    let mut two = String::from("time,vib,enc\n");
    for i in 0..3000 {
        let enc = u8::from(i == 1000 || i == 2000);
        two.push_str(&format!(
            "{:.4},{:.4},{}\n",
            i as f64 * 0.001,
            (i as f64).sin(),
            enc
        ));
    }
    let p = write(dir.path(), "two.csv", &two);
    let e = failure(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--time",
        "time",
        "--encoder",
        "enc",
    ]);
    assert!(e.contains("two.csv") && e.contains("only 2 pulses"), "{e}");
    let mut deg = String::from("vib,angle_deg\n");
    for i in 0..3000 {
        deg.push_str(&format!("{:.4},{}\n", (i as f64).sin(), (i * 7) % 360));
    }
    let p = write(dir.path(), "deg.csv", &deg);
    let e = failure(&[
        "analyze",
        p.to_str().unwrap(),
        "--signal",
        "vib",
        "--fs",
        "1000",
        "--encoder",
        "angle_deg",
        "--encoder-kind",
        "angle",
    ]);
    assert!(e.contains("radians") && e.contains("line"), "{e}");
}

#[test]
fn frequencies_from_the_carrier_speed() {
    let v = json(&motorgear(&[
        "frequencies",
        "--carrier-hz",
        "2.58457",
        "--json",
    ]));
    assert!((v["sun_hz"].as_f64().unwrap() - 14.911).abs() < 1e-3);
    assert!((v["ring_fault_hz"].as_f64().unwrap() - 4.0 * 2.58457).abs() < 1e-6);
}

/// A planetary sun-shaft record without an encoder, mesh-dominated, whose sun speed ramps by
/// `ramp` (relative) over the record: `time,vib` at 20 kHz.
fn planetary_without_encoder(rows: usize, ramp: f64) -> String {
    let fs = 20_000.0;
    let mesh_order = 13.0 * 62.0 / 75.0;
    let duration = rows as f64 / fs;
    let mut s = String::from("time,vib\n");
    for i in 0..rows {
        let t = i as f64 / fs;
        // Sun at 14.911 Hz · (1 + ramp · t / duration): its angle in revolutions.
        let revs = 14.911 * (t + ramp * t * t / (2.0 * duration));
        let mesh = std::f64::consts::TAU * mesh_order * revs;
        let v = mesh.sin() + 0.4 * (2.0 * mesh).cos() + 0.1 * (std::f64::consts::TAU * revs).sin();
        s.push_str(&format!("{t:.6},{v:.6}\n"));
    }
    s
}

#[test]
fn a_speed_that_varies_along_a_record_without_encoder_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let analyze = |name: &str, ramp: f64| {
        let p = write(dir.path(), name, &planetary_without_encoder(60_000, ramp));
        json(&motorgear(&[
            "analyze",
            p.to_str().unwrap(),
            "--signal",
            "vib",
            "--time",
            "time",
            "--shaft-hz",
            "14.5",
            "--target",
            "planet",
            // The paper's stage, said explicitly (no warning about defaults).
            "--zs",
            "13",
            "--zp",
            "24",
            "--zr",
            "62",
            "--planets",
            "4",
            "--json",
        ]))["records"][0]
            .clone()
    };
    let steady = analyze("steady.csv", 0.0);
    assert_eq!(steady["asa"]["period_method"], "mesh");
    let p = steady["asa"]["period_samples"].as_f64().unwrap();
    assert!((p - 20_000.0 / 14.911).abs() < 1e-4, "{p}");
    assert_eq!(steady["warnings"], serde_json::json!([]));
    // 0.06 % faster by the end: the halves' mean speeds differ by 0.03 %, a slip of
    // 3e-4 · 60000 / (4 · 124.8) = 0.036 mesh cycles at the ends, where the 8th harmonic
    // keeps sin(2πφ)/(2πφ) = 0.68 of its amplitude (φ = 8 · 0.036).
    let ramped = analyze("ramped.csv", 0.0006);
    let w = ramped["warnings"].to_string();
    assert!(
        w.contains("speed varies along the record")
            && w.contains("first half")
            && w.contains("slips by 0.03")
            && w.contains("8th mesh harmonic keeps"),
        "{w}"
    );
    // 0.5 % by the end: each half is beyond the refinement's reach from the whole.
    let fast = analyze("fast.csv", 0.005);
    let w = fast["warnings"].to_string();
    assert!(w.contains("more than the estimate can follow"), "{w}");
}
