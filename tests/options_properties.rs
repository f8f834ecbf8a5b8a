//! Properties of the analysis options as the API takes them, in the query of an upload and
//! in the `options` part of a multipart one: every generated combination is either refused
//! with a 400 or 422 that names a field, or accepted, and then its analysis of a real-looking
//! record runs to a finite report or to an error that says where.

mod common;

use motorgear::analysis::record::{analyze_file, Outputs};
use motorgear::analysis::{AnalysisError, AnalysisOptions};
use motorgear::api::multipart_upload::parse_options;
use motorgear::api::problem::Problem;
use motorgear::api::query_options::parse_query;
use motorgear::jobs::finite;
use motorgear::progress::Silent;
use proptest::prelude::*;

/// Values a parameter may take in the tests: good ones, edges and nonsense.
fn value(name: &'static str) -> BoxedStrategy<String> {
    let numbers = prop::sample::select(vec![
        "0",
        "1",
        "2",
        "-1",
        "0.5",
        "1e308",
        "-1e308",
        "1e-300",
        "NaN",
        "inf",
        "",
        "abc",
        "4294967296",
        "18446744073709551616",
        "3.5",
    ])
    .prop_map(str::to_string);
    let good: Vec<&str> = match name {
        "signal" => vec!["vib", "vib,missing", "missing", "vib,vib", "", " "],
        "time" | "encoder" | "encoder_time" => vec!["time", "enc", "vib", "missing", ""],
        "fs" => vec!["20000", "1000", "1e9", "1e10"],
        "encoder_kind" => vec!["pulses", "angle", "speed", "pulse-times", "sideways"],
        "ppr" => vec!["60", "1", "1000000", "1000001"],
        "shaft_hz" => vec!["15", "14.5", "1e6", "1e7"],
        "period_samples" => vec!["1333.3", "1333", "10", "1e9"],
        "period_tolerance" => vec!["0.05", "0", "0.49", "0.5"],
        "period_method" => vec!["auto", "mesh", "autocorrelation", "track", "guess"],
        "track_order" => vec!["10.7467", "24", "1e6", "1e7"],
        "speed_range" => vec!["0.2", "0.05", "0.49", "0.5"],
        "gearbox" => vec!["paper", "paper", "unknown"],
        "zs" | "zp" | "zr" => vec!["13", "24", "62", "3", "1000", "1001"],
        "planets" => vec!["4", "1", "32", "33", "100000"],
        "encoder_shaft" => vec!["sun", "carrier", "ring"],
        "target" => vec!["encoder", "sun", "carrier", "planet", "moon"],
        "mesh_order" => vec!["24", "10.7467", "1e6", "1e7"],
        "samples_per_rev" => vec!["1024", "2048", "4096", "1000", "4"],
        "harmonics" | "sidebands" | "remove_shaft_orders" => vec!["1", "3", "100", "100000000"],
        "spectrum_segment" | "welch_segment" => vec!["1024", "16", "15", "67108865"],
        "max_frequency_hz" | "supply_hz" => vec!["1000", "30", "1e5", "1e10"],
        "peaks" => vec!["10", "0", "1000", "1001"],
        "poles" => vec!["4", "3", "200", "202"],
        "rotor_bars" => vec!["40", "10000", "10001"],
        "delimiter" => vec![",", ";", "\"", "\n", "ab"],
        "measured_at" => vec!["2026-12-13T10:00:00Z", "noon"],
        "baseline" => vec!["true", "0", "maybe"],
        "label" => vec!["healthy", ""],
        "priority" => vec!["0", "100", "101", "-100"],
        _ => vec!["1"],
    };
    prop_oneof![
        3 => prop::sample::select(good).prop_map(str::to_string),
        1 => numbers,
    ]
    .boxed()
}

const PARAMS: [&str; 36] = [
    "time",
    "fs",
    "encoder",
    "encoder_kind",
    "encoder_time",
    "ppr",
    "shaft_hz",
    "period_samples",
    "period_tolerance",
    "period_method",
    "track_order",
    "speed_range",
    "gearbox",
    "zs",
    "zp",
    "zr",
    "planets",
    "encoder_shaft",
    "target",
    "mesh_order",
    "samples_per_rev",
    "harmonics",
    "sidebands",
    "remove_shaft_orders",
    "spectrum_segment",
    "welch_segment",
    "max_frequency_hz",
    "peaks",
    "supply_hz",
    "poles",
    "rotor_bars",
    "delimiter",
    "measured_at",
    "baseline",
    "label",
    "priority",
];

/// A query: mostly a workable base (a time base and an angle source), then random others.
fn query() -> impl Strategy<Value = Vec<(String, String)>> {
    let base = prop::sample::select(vec![
        vec![("time", "time"), ("encoder", "enc"), ("ppr", "60")],
        vec![("time", "time"), ("shaft_hz", "15")],
        vec![("fs", "20000"), ("period_samples", "1333.3333")],
        vec![
            ("fs", "20000"),
            ("encoder", "enc"),
            ("ppr", "60"),
            ("target", "planet"),
            ("gearbox", "paper"),
        ],
        vec![],
    ]);
    let extra = prop::collection::vec(
        prop::sample::select(PARAMS.to_vec()).prop_flat_map(|p| (Just(p), value(p))),
        0..4,
    );
    let signal = prop_oneof![4 => Just("vib".to_string()), 1 => value("signal")];
    let with_signal = prop::bool::weighted(0.9);
    (signal, base, extra, with_signal).prop_map(|(signal, base, extra, with_signal)| {
        let mut q: Vec<(String, String)> = Vec::new();
        if with_signal {
            q.push(("signal".into(), signal));
        }
        q.extend(base.into_iter().map(|(k, v)| (k.into(), v.into())));
        q.extend(extra.into_iter().map(|(k, v)| (k.to_string(), v)));
        q
    })
}

fn record() -> &'static std::path::Path {
    static PATH: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("motorgear-options-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rec = common::Synthetic {
            fs: 20_000.0,
            seconds: 1.5,
            sun_hz: 15.0,
            fluct: 0.0,
            impulse: 0.5,
            seed: 7,
        };
        let p = dir.join("rec.csv");
        std::fs::write(&p, rec.csv()).unwrap();
        p
    })
}

fn refused(p: &Problem) -> Result<(), TestCaseError> {
    tally(|t| t.refused += 1);
    prop_assert!(p.status == 400 || p.status == 422, "{:?}", p);
    prop_assert!(p.field.is_some(), "no field named: {}", p.detail);
    Ok(())
}

/// Accepted options: validated (or refused naming a field), then analysed.
fn accepted(opts: &AnalysisOptions) -> Result<(), TestCaseError> {
    let source = match opts.validate() {
        Err(AnalysisError::Options { field, .. }) => {
            tally(|t| t.invalid += 1);
            prop_assert!(!field.is_empty());
            return Ok(());
        }
        Err(other) => return Err(TestCaseError::fail(format!("validate gave {other}"))),
        Ok(s) => s,
    };
    let outputs = Outputs {
        spectra: true,
        waveforms: false,
    };
    match analyze_file(record(), "rec.csv", opts, &source, outputs, &Silent) {
        Ok(results) => {
            tally(|t| t.analysed += 1);
            for r in &results {
                prop_assert!(
                    finite::check(&r.report).is_ok(),
                    "{:?}",
                    finite::check(&r.report)
                );
            }
        }
        Err(e) => {
            tally(|t| t.data_error += 1);
            prop_assert!(e.is_input_error(), "{e}");
            prop_assert!(
                e.to_string().contains("rec.csv") || matches!(e, AnalysisError::Options { .. }),
                "{e}"
            );
        }
    }
    Ok(())
}

/// How the cases ended: refused, refused by validate, analysed, analysis refused the data.
#[derive(Debug, Default)]
struct Tally {
    refused: usize,
    invalid: usize,
    analysed: usize,
    data_error: usize,
}

thread_local! {
    /// Each test runs its cases on its own thread (the runner does not fork).
    static TALLY: std::cell::RefCell<Tally> = std::cell::RefCell::new(Tally::default());
}

fn tally(f: impl FnOnce(&mut Tally)) {
    TALLY.with(|t| f(&mut t.borrow_mut()));
}

fn run(cases: u32, test: impl Fn(Vec<(String, String)>, bool) -> Result<(), TestCaseError>) {
    TALLY.with(|t| *t.borrow_mut() = Tally::default());
    // A fixed seed: the tally's shares below must not depend on luck.
    let config = ProptestConfig::with_cases(cases);
    let rng = proptest::test_runner::TestRng::deterministic_rng(config.rng_algorithm);
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(config, rng);
    runner
        .run(&(query(), prop::bool::weighted(0.8)), |(q, b)| test(q, b))
        .unwrap();
    TALLY.with(|t| {
        let t = t.borrow();
        eprintln!("{t:?}");
        // The generator reaches every outcome, the analyses included.
        assert!(t.refused > 0 && t.invalid > 0 && t.data_error > 0, "{t:?}");
        assert!(
            t.analysed * 10 >= cases as usize,
            "too few cases analysed: {t:?}"
        );
    });
}

fn query_case(q: Vec<(String, String)>, _: bool) -> Result<(), TestCaseError> {
    let text = serde_urlencoded::to_string(&q).unwrap();
    match parse_query(&text) {
        Err(p) => refused(&p),
        Ok((opts, _meta)) => accepted(&opts),
    }
}

fn options_part_case(q: Vec<(String, String)>, as_number: bool) -> Result<(), TestCaseError> {
    // The same combination as a JSON object, numbers as numbers where they parse.
    let mut obj = serde_json::Map::new();
    for (k, v) in q {
        let json = match v.parse::<f64>() {
            Ok(x) if as_number && x.is_finite() => serde_json::json!(x),
            _ if k == "signal" => serde_json::json!(v.split(',').collect::<Vec<_>>()),
            _ => serde_json::json!(v),
        };
        obj.insert(k, json);
    }
    let text = serde_json::Value::Object(obj).to_string();
    match parse_options(&text) {
        Err(p) => {
            refused(&p)?;
            prop_assert!(p.field.as_deref().is_some_and(|f| f.starts_with("options")));
            Ok(())
        }
        Ok(opts) => accepted(&opts),
    }
}

#[test]
fn query_options_are_refused_naming_a_field_or_run() {
    run(300, query_case);
}

#[test]
fn options_parts_are_refused_naming_a_field_or_run() {
    run(300, options_part_case);
}
