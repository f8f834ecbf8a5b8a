//! The CLI's plots: `analyze --plot DIR`, `mesh-stiffness --plot FILE.svg`,
//! `simulate --plot DIR`, read back and checked for their content (titles, axis titles,
//! points, labels), and the warning that names the orders an unknown gearbox's regular
//! signal was found to be.

mod common;

use common::{data, motorgear};

fn read(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text elements' contents.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

#[test]
fn analyze_plots_each_record_and_the_trends_of_several() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plots");
    let healthy = data("gfd_healthy_30hz_load0.csv");
    let broken = data("gfd_broken_tooth_30hz_load0.csv");
    let run = motorgear(&[
        "analyze",
        &healthy,
        &broken,
        "--signal",
        "a1",
        "--period-samples",
        "2151",
        "--fs",
        "12900",
        "--baseline",
        "1",
        "--json",
        "--plot",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stderr.contains("wrote 10 plots"), "{}", run.stderr);
    // The JSON stays as without --plot: no spectra or waveforms unless asked for.
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert!(v["records"][0].get("spectra").is_none_or(|s| s.is_null()));
    // The gearbox was not described: the warning names the orders found in the data.
    let w = v["records"][0]["warnings"].to_string();
    assert!(
        w.contains("the gearbox is unknown") && w.contains("160"),
        "{w}"
    );
    assert_eq!(v["records"][0]["asa"]["kinematics"], "unknown");
    for kind in ["waveforms", "amplitude", "order"] {
        let svg = read(&out.join(format!("gfd_broken_tooth_30hz_load0-a1-{kind}.svg")));
        assert!(svg.starts_with("<svg"), "{kind}");
        assert!(
            svg.contains("gfd_broken_tooth_30hz_load0.csv · a1"),
            "{kind}"
        );
    }
    let waves = read(&out.join("gfd_healthy_30hz_load0-a1-waveforms.svg"));
    assert!(waves.contains("difference signal"), "{waves:.300}");
    assert!(waves.contains("degrees"));
    let amp = read(&out.join("gfd_healthy_30hz_load0-a1-amplitude.svg"));
    assert!(amp.contains("frequency (Hz)") || amp.contains("Hz"));
    let order = read(&out.join("gfd_broken_tooth_30hz_load0-a1-order.svg"));
    assert!(order.contains("order of the sun shaft"));
    assert!(
        order.contains("order 160"),
        "the strongest order is labelled"
    );
    let fm4 = read(&out.join("trend-fm4.svg"));
    assert!(fm4.contains("FM4 trend"));
    assert!(fm4.contains("record (in the order given)"));
    assert!(fm4.contains("IRatio (%) against the baseline mean"));
    // One record marker (the baseline is a square), whole-number record labels.
    assert_eq!(fm4.matches("<circle").count(), 1 + 1, "marker and legend");
    let labels = texts(&fm4);
    assert!(
        labels.iter().any(|t| t == "1") && labels.iter().any(|t| t == "2"),
        "{labels:?}"
    );
    assert!(
        !labels.iter().any(|t| t == "1.5"),
        "records are whole: {labels:?}"
    );
    for key in ["m6a", "kurtosis", "na4"] {
        assert!(out.join(format!("trend-{key}.svg")).exists(), "{key}");
    }
    // A single record draws no trend.
    let one = dir.path().join("one");
    let run = motorgear(&[
        "analyze",
        &healthy,
        "--signal",
        "a1",
        "--period-samples",
        "2151",
        "--zs",
        "13",
        "--zp",
        "24",
        "--zr",
        "62",
        "--planets",
        "4",
        "--json",
        "--plot",
        one.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(!one.join("trend-fm4.svg").exists());
    // Without fs there is no amplitude spectrum: said, and the other plots are drawn.
    assert!(
        run.stderr.contains("no amplitude plot") && run.stderr.contains("(1 record)"),
        "{}",
        run.stderr
    );
    assert!(one.join("gfd_healthy_30hz_load0-a1-order.svg").exists());
    // The stage given: its kinematics, no warning about an unknown gearbox.
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(v["records"][0]["asa"]["kinematics"], "given");
    assert!(!v["records"][0]["warnings"]
        .to_string()
        .contains("gearbox is unknown"));
}

#[test]
fn mesh_stiffness_and_simulate_plot() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("k.svg");
    let run = motorgear(&[
        "mesh-stiffness",
        "--crack-level",
        "0.5",
        "--points",
        "400",
        "--plot",
        file.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let svg = read(&file);
    assert!(svg.contains("mesh stiffness (potential energy method, eqs 6-7)"));
    assert!(svg.contains("healthy") && svg.contains("crack level 50 %"));
    assert!(svg.contains("N/m"));
    let out = dir.path().join("sim");
    let run = motorgear(&[
        "simulate",
        "--preset",
        "g25",
        "--duration",
        "0.05",
        "--plot",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let f = read(&out.join("f_sp1.svg"));
    assert!(f.contains("simulation g25: f_sp1"));
    assert!(f.contains("time (s)") || f.contains(">s<") || f.contains("time"));
    assert!(!out.join("time.svg").exists());
}
