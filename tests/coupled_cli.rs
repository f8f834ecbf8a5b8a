//! The coupled motor-gear system through the real binary: a coupled preset's CSV carries the
//! motor's columns and reaches the steady state the physics requires, `analyze` reads it,
//! and `campaign` tabulates indicators with their IRatio against the healthy case.

mod common;

use common::motorgear;
use motorgear::scenario::document::PAPER_LOAD_TORQUE_N_M;
use serde_json::Value;

fn json(run: &common::Run) -> Value {
    assert_eq!(run.code, 0, "stderr: {}", run.stderr);
    serde_json::from_str(&run.stdout).expect("valid JSON")
}

fn column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse::<f64>().unwrap())
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn coupled_preset_reaches_the_loaded_steady_state_and_analyze_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("b1g0.csv");
    let run = motorgear(&[
        "simulate",
        "--preset",
        "b1g0",
        "--duration",
        "0.6",
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let doc = json(&run);
    let motor = &doc["motor"];
    assert_eq!(motor["broken_bars"], serde_json::json!([0]));
    assert!((motor["line_voltage_v"].as_f64().unwrap() - 249.0).abs() < 1e-9);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.ends_with(",sun_torque,i_a,i_b,i_c,torque_em,motor_speed_hz"),
        "{header}"
    );
    // Torque balance: the motor's mean torque carries the carrier load through the stage
    // ratio 13/75 (the viscous part of the load is about the predicted speed, so small).
    let te = mean(&column(&text, "torque_em"));
    let needed = PAPER_LOAD_TORQUE_N_M * 13.0 / 75.0;
    assert!((te / needed - 1.0).abs() < 0.01, "T_e {te} vs {needed}");
    // The rotor and the sun turn together (the shaft only twists), near the predicted
    // speed; the line currents are balanced.
    let fm = mean(&column(&text, "motor_speed_hz"));
    let fs = mean(&column(&text, "sun_speed_hz"));
    assert!((fm - fs).abs() < 1e-3 * fm, "{fm} vs {fs}");
    let predicted = motor["operating_point"]["rotor_speed_hz"].as_f64().unwrap();
    assert!((fm / predicted - 1.0).abs() < 2e-3, "{fm} vs {predicted}");
    assert!(fm < 15.0 && fm > 14.5);
    let ia = column(&text, "i_a");
    let ib = column(&text, "i_b");
    let ic = column(&text, "i_c");
    let sum = ia
        .iter()
        .zip(&ib)
        .zip(&ic)
        .map(|((a, b), c)| (a + b + c).abs())
        .fold(0.0, f64::max);
    let peak = ia.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(sum < 1e-9 * peak && peak > 5.0, "sum {sum}, peak {peak}");
    // The diagnostics pipeline reads the coupled record unchanged.
    let run = motorgear(&[
        "analyze",
        csv.to_str().unwrap(),
        "--signal",
        "f_sp1,i_a",
        "--time",
        "time",
        "--encoder",
        "sun_angle",
        "--encoder-kind",
        "angle",
        "--target",
        "planet",
        "--gearbox",
        "paper",
        "--json",
    ]);
    let doc = json(&run);
    assert!(doc.to_string().contains("\"fm4\""), "{doc}");
}

#[test]
fn campaign_tabulates_iratio_against_the_healthy_case() {
    let run = motorgear(&[
        "campaign",
        "--presets",
        "b0g0,b1g0,g0,g75",
        "--duration",
        "0.6",
        "--json",
    ]);
    let doc = json(&run);
    let coupled = doc["coupled"].as_array().unwrap();
    let decoupled = doc["decoupled"].as_array().unwrap();
    assert_eq!(coupled.len(), 2);
    assert_eq!(decoupled.len(), 2);
    assert_eq!(coupled[0]["scenario"], "b0g0");
    for row in coupled.iter().chain(decoupled) {
        for k in ["fm4", "m6a", "kurtosis"] {
            assert!(row[k].as_f64().unwrap() > 0.0, "{row}");
        }
    }
    // The reference's IRatio is zero; the others are eq 14 of their values.
    assert_eq!(coupled[0]["iratio_percent"]["fm4"].as_f64(), Some(0.0));
    assert_eq!(coupled[1]["iratio_reference"], "b0g0");
    let (x0, x1) = (
        coupled[0]["m6a"].as_f64().unwrap(),
        coupled[1]["m6a"].as_f64().unwrap(),
    );
    let iratio = coupled[1]["iratio_percent"]["m6a"].as_f64().unwrap();
    assert!((iratio - (x1 - x0) / x0 * 100.0).abs() < 1e-9);
    // The crack raises FM4 decoupled; the motor signature is there for coupled rows only.
    assert!(decoupled[1]["iratio_percent"]["fm4"].as_f64().unwrap() > 50.0);
    assert!(coupled[1]["motor"]["slip"].as_f64().unwrap() > 0.0);
    assert!(decoupled[0].get("motor").is_none());
    // 0.6 s cannot separate (1 ± 2s) f1 from f1: the levels are null, not the fundamental.
    assert!(coupled[1]["motor"]["sideband_db"][0].is_null());

    let run = motorgear(&["campaign", "--presets", "b9g0"]);
    assert_ne!(run.code, 0);
    assert!(
        run.stderr.contains("unknown preset `b9g0`"),
        "{}",
        run.stderr
    );
    let run = motorgear(&["campaign"]);
    assert!(run.stderr.contains("nothing to run"), "{}", run.stderr);
}

#[test]
fn campaign_overrides_apply_to_every_scenario_and_keep_the_healthy_reference() {
    let campaign = |extra: &[&str]| {
        let base = [
            "campaign",
            "--presets",
            "g0,g75",
            "--duration",
            "0.6",
            "--json",
        ];
        let doc = json(&motorgear(&[&base[..], extra].concat()));
        doc["decoupled"].as_array().unwrap().clone()
    };
    let fm4 = |rows: &[serde_json::Value]| {
        rows.iter()
            .map(|r| r["fm4"].as_f64().unwrap())
            .collect::<Vec<_>>()
    };
    let plain = campaign(&[]);
    let deep = campaign(&[
        "--set",
        "crack.model=fracture",
        "--set",
        "crack.profile=uniform",
        "--set",
        "crack.depth_ratio=1.8",
    ]);
    // g0 gets a crack of level 0: still healthy, the same record, still the IRatio reference.
    assert_eq!(fm4(&plain)[0], fm4(&deep)[0]);
    assert_ne!(fm4(&plain)[1], fm4(&deep)[1]);
    assert_eq!(deep[0]["iratio_percent"]["fm4"].as_f64(), Some(0.0));
    assert_eq!(deep[1]["iratio_reference"], "g0");
    // A bad override names the scenario and the key.
    let run = motorgear(&[
        "campaign",
        "--presets",
        "g0",
        "--set",
        "crack.depth_ratio=2.5",
        "--set",
        "crack.model=fracture",
    ]);
    assert_ne!(run.code, 0);
    assert!(run.stderr.contains("depth_ratio"), "{}", run.stderr);
}

#[test]
fn coupled_scenario_errors_name_the_field() {
    let run = motorgear(&[
        "simulate",
        "--preset",
        "b0g0",
        "--set",
        "motor.bar_faults=[{\"bar\": 40}]",
        "--json",
    ]);
    assert_ne!(run.code, 0);
    assert!(run.stderr.contains("bar_faults[0].bar"), "{}", run.stderr);
    let run = motorgear(&[
        "simulate",
        "--preset",
        "b0g0",
        "--set",
        "motor.supply.frequency_hz=0",
        "--json",
    ]);
    assert!(run.stderr.contains("supply.frequency_hz"), "{}", run.stderr);
    let run = motorgear(&[
        "simulate",
        "--preset",
        "b0g0",
        "--set",
        "operating.load_torque_n_m=5000",
        "--json",
    ]);
    assert!(run.stderr.contains("breakdown torque"), "{}", run.stderr);
    assert!(!run.stderr.contains("panicked"));
}

#[test]
fn torque_speed_curve_follows_the_circuit_near_rated_slip() {
    let run = motorgear(&["torque-speed", "--slips", "0.01,0.0233", "--json"]);
    let doc = json(&run);
    let points = doc.as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        let (n, c) = (
            p["network_torque_n_m"].as_f64().unwrap(),
            p["circuit_torque_n_m"].as_f64().unwrap(),
        );
        assert!((n / c - 1.0).abs() < 0.05, "{p}");
    }
    assert!((points[1]["speed_rpm"].as_f64().unwrap() - 1465.05).abs() < 0.1);
    let run = motorgear(&["torque-speed", "--slips", "2"]);
    assert_ne!(run.code, 0);
    assert!(run.stderr.contains("slip 2"), "{}", run.stderr);
    let run = motorgear(&["torque-speed", "--broken-bars", "40"]);
    assert!(run.stderr.contains("bar_faults[0].bar"), "{}", run.stderr);
}
