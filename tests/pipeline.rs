//! The analysis library on the real records, cross-checked against an independent plain
//! synchronous average computed here.

use std::path::Path;

use motorgear::analysis::{analyze_records, AnalysisOptions, Outputs};
use motorgear::ingest::{read_columns, ReadOptions};
use motorgear::progress::{CancelFlag, Progress, Silent};

fn healthy() -> String {
    format!(
        "{}/tests/data/gfd_healthy_30hz_load0.csv",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn asa_matches_a_plain_reshape_and_mean_at_an_integer_period() {
    let path = healthy();
    let table = read_columns(
        Path::new(&path),
        "h",
        &["a1"],
        &ReadOptions::default(),
        &|| false,
    )
    .unwrap();
    let x = &table.column("a1").unwrap().values;
    let p = 2151;
    let revs = x.len() / p;
    let mut avg = vec![0.0; p];
    for r in 0..revs {
        for (k, a) in avg.iter_mut().enumerate() {
            *a += x[r * p + k] / revs as f64;
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
    let plain_share = rms(&avg) / rms(x);

    let opts = AnalysisOptions {
        signal: vec!["a1".into()],
        period_samples: Some(2151.0),
        period_tolerance: 0.0,
        ..Default::default()
    };
    let report = analyze_records(
        &[(Path::new(&path), "h")],
        &opts,
        0,
        Outputs::default(),
        &Silent,
    )
    .unwrap();
    let r = &report.records[0];
    assert_eq!(r.asa.revolutions, revs);
    assert_eq!(r.asa.source, "period-nominal");
    let share = r.indicators.rms.unwrap() / r.indicators.rms_raw.unwrap();
    assert!(
        (share / plain_share - 1.0).abs() < 0.005,
        "{share} vs {plain_share}"
    );
    assert!((r.indicators.rms_raw.unwrap() - rms(x)).abs() < 1e-9);
}

#[test]
fn cancellation_stops_the_analysis() {
    let flag = CancelFlag::default();
    flag.cancel();
    assert!(flag.cancelled());
    let opts = AnalysisOptions {
        signal: vec!["a1".into()],
        period_samples: Some(2151.0),
        ..Default::default()
    };
    let path = healthy();
    let err = analyze_records(
        &[(Path::new(&path), "h")],
        &opts,
        0,
        Outputs::default(),
        &flag,
    )
    .unwrap_err();
    assert_eq!(err, motorgear::analysis::AnalysisError::Cancelled);
    assert!(!err.is_input_error());
}

#[test]
fn several_channels_share_one_angle_and_get_one_record_each() {
    let opts = AnalysisOptions {
        signal: vec!["a1".into(), "a3".into()],
        period_samples: Some(2151.0),
        ..Default::default()
    };
    let path = healthy();
    let report = analyze_records(
        &[(Path::new(&path), "h"), (Path::new(&path), "h2")],
        &opts,
        1,
        Outputs {
            spectra: true,
            waveforms: true,
        },
        &Silent,
    )
    .unwrap();
    assert_eq!(report.records.len(), 4);
    assert_eq!(report.records[1].channel, "a3");
    // Same file twice: IRatio 0 everywhere, NA4 of the second equals the first's.
    let second = &report.records[3];
    assert_eq!(second.iratio_percent.get("fm4"), Some(&Some(0.0)));
    assert_eq!(second.indicators.na4, report.records[1].indicators.na4);
    let w = second.waveforms.as_ref().unwrap();
    assert_eq!(w.asa.len(), second.asa.samples_per_rev);
    assert!(w.time_s.is_none(), "no fs, no time axis");
    let s = second.spectra.as_ref().unwrap();
    assert!(s.amplitude.is_none() && s.psd.is_none());
    assert_eq!(s.order.order.len(), second.asa.samples_per_rev / 2 + 1);
    assert_eq!(report.baseline.channels.len(), 2);
}
