//! An unknown gearbox on the real rig records of `tests/data`: without tooth counts or a
//! mesh order, the regular signal found in the data is the rig's mesh (order 160 of the
//! 2151-sample period, a parallel pair) with its harmonics, and the indicators are then
//! close to those of the mesh order given by hand.

use std::path::Path;

use motorgear::analysis::{analyze_records, AnalysisOptions, Outputs, PeriodMethod};
use motorgear::progress::Silent;

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

const FILES: [&str; 2] = [
    "gfd_healthy_30hz_load0.csv",
    "gfd_broken_tooth_30hz_load0.csv",
];

fn analyse(mesh_order: Option<f64>, sidebands: usize) -> motorgear::analysis::AnalysisReport {
    let paths: Vec<String> = FILES.iter().map(|f| data(f)).collect();
    let files: Vec<(&Path, &str)> = paths
        .iter()
        .zip(FILES)
        .map(|(p, f)| (Path::new(p.as_str()), f))
        .collect();
    let opts = AnalysisOptions {
        signal: ["a1", "a2", "a3", "a4"].map(String::from).to_vec(),
        period_samples: Some(2151.0),
        period_method: PeriodMethod::Autocorrelation,
        mesh_order,
        sidebands,
        ..Default::default()
    };
    analyze_records(&files, &opts, 1, Outputs::default(), &Silent).unwrap()
}

#[test]
fn the_rigs_mesh_is_found_on_every_channel() {
    let report = analyse(None, 0);
    for r in &report.records {
        let name = format!("{} {}", r.file, r.channel);
        assert_eq!(r.asa.kinematics, "unknown", "{name}");
        assert_eq!(r.asa.mesh_order, None, "{name}");
        let found = r.asa.dominant_orders.as_ref().expect("dominant orders");
        let orders: Vec<usize> = found.orders.iter().map(|o| o.order).collect();
        // The mesh and its second harmonic stand out everywhere.
        for k in [160, 320] {
            assert!(orders.contains(&k), "{name}: {orders:?}");
        }
        // Each found order stands 12 dB above its floor; the cap is not reached.
        for o in &found.orders {
            assert!(o.amplitude > 10f64.powf(0.6) * o.floor, "{name}: {o:?}");
        }
        assert!(found.orders.len() < found.max_orders, "{name}: {orders:?}");
        assert!(
            r.warnings
                .iter()
                .any(|w| w.contains("the gearbox is unknown") && w.contains("160")),
            "{name}: {:?}",
            r.warnings
        );
    }
}
