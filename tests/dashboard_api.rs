//! What dashboards read: the trend with several indicators and as CSV, the SVG plots (parsed
//! for their points, band and labels), the assets' status, the per-asset indicator gauges of
//! `/metrics`, CORS for other origins, compressed answers, and `motorgear healthcheck`.

mod common;

use std::io::Read;

use serde_json::Value;

use common::records::{upload_three, SCRIPT_LABEL};
use common::server::*;

/// The text elements' contents of an SVG.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

async fn text(c: &reqwest::Client, url: &str) -> (u16, String) {
    let r = c.get(url).send().await.unwrap();
    (r.status().as_u16(), r.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trends_plots_status_and_metrics_for_dashboards() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--cors-origin", "https://grafana.example.com"],
        &[],
    );
    let c = client();
    let ids = upload_three(&c, &s, "gb-1").await;

    // The records table's pages: newest first, the cursor and the Link header continuing
    // towards older records in the same order.
    let r = c
        .get(s.url("/v1/assets/gb-1/records?order=desc&limit=2"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let link = r.headers()["link"].to_str().unwrap().to_string();
    let page: serde_json::Value = r.json().await.unwrap();
    let got: Vec<&str> = page["records"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["id"].as_str().unwrap())
        .collect();
    assert_eq!(got, [ids[2].as_str(), ids[1].as_str()]);
    let cursor = page["next_cursor"].as_str().unwrap();
    assert_eq!(
        link,
        format!("</v1/assets/gb-1/records?cursor={cursor}&limit=2&order=desc>; rel=\"next\"")
    );
    let older = get_json(&c, &s.url(&link[1..link.find('>').unwrap()])).await;
    assert_eq!(older["records"].as_array().unwrap().len(), 1);
    assert_eq!(older["records"][0]["id"], ids[0].as_str());
    assert!(older["next_cursor"].is_null());
    let r = c
        .get(s.url("/v1/assets/gb-1/records?order=newest"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 400);

    // The trend: two indicators, the records in time order, IRatio against the baseline.
    let t = get_json(
        &c,
        &s.url("/v1/assets/gb-1/trend?indicator=fm4&indicator=m6a"),
    )
    .await;
    let pts = t["points"].as_array().unwrap();
    assert_eq!(pts.len(), 3, "{t}");
    assert_eq!(t["channels"], serde_json::json!(["a1"]));
    let broken = &pts[2];
    assert_eq!(broken["record_id"], ids[2].as_str());
    let fm4 = broken["values"]["fm4"].as_f64().unwrap();
    let fm4_ratio = broken["iratios_percent"]["fm4"].as_f64().unwrap();
    assert!(broken["values"]["m6a"].as_f64().is_some(), "{broken}");
    assert_eq!(broken["label"], SCRIPT_LABEL);
    assert_eq!(t["na4"].as_array().map(Vec::len), Some(3), "{t}");
    // The dashboard's request leaves the NA4 series out and changes nothing else.
    let mut lean = get_json(
        &c,
        &s.url("/v1/assets/gb-1/trend?indicator=fm4&indicator=m6a&na4=false"),
    )
    .await;
    assert!(lean.get("na4").is_none(), "{lean}");
    lean["na4"] = t["na4"].clone();
    assert_eq!(lean, t);
    // CSV: a header, then one row per record with value and IRatio per indicator.
    let (status, csv) = text(
        &c,
        &s.url("/v1/assets/gb-1/trend?indicator=fm4&indicator=m6a&format=csv"),
    )
    .await;
    assert_eq!(status, 200);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "measured_at,record_id,channel,baseline,fm4,fm4_iratio_percent,m6a,m6a_iratio_percent"
    );
    assert_eq!(lines.len(), 4);
    let last: Vec<&str> = lines[3].split(',').collect();
    assert_eq!(last[1], ids[2]);
    assert_eq!(last[3], "false");
    assert!((last[4].parse::<f64>().unwrap() - fm4).abs() < 1e-9);
    // from/to select by measurement time.
    let t = get_json(
        &c,
        &s.url(
            "/v1/assets/gb-1/trend?indicator=fm4&from=2026-01-10T00:00:00Z&to=2026-01-31T00:00:00Z",
        ),
    )
    .await;
    assert_eq!(t["points"].as_array().unwrap().len(), 1, "{t}");

    // trend.svg: three records (two baseline squares, one circle), the band, both axes.
    let (status, svg) = text(&c, &s.url("/v1/assets/gb-1/trend.svg?indicator=fm4")).await;
    assert_eq!(status, 200);
    let labels = texts(&svg);
    for want in [
        "gb-1 · a1: FM4 trend",
        "measured at (UTC)",
        "IRatio (%) against the baseline mean",
        "baseline mean ± 3σ",
        "baseline records",
    ] {
        assert!(labels.iter().any(|l| l == want), "{want} in {labels:?}");
    }
    assert_eq!(
        svg.matches("<circle").count(),
        1 + 1,
        "one record and the legend's"
    );
    assert!(svg.matches("<rect").count() > 2, "squares and the band");

    // The record's plots: the order spectrum with its labelled peaks, the waveforms.
    let (status, order) = text(
        &c,
        &s.url(&format!(
            "/v1/assets/gb-1/records/{}/plot.svg?kind=order",
            ids[2]
        )),
    )
    .await;
    assert_eq!(status, 200, "{order}");
    let labels = texts(&order);
    assert!(labels.iter().any(|l| l == "order 160"), "{labels:?}");
    assert!(
        labels
            .iter()
            .any(|l| l.starts_with("order of the sun shaft")),
        "{labels:?}"
    );
    let (status, waves) = text(
        &c,
        &s.url(&format!(
            "/v1/assets/gb-1/records/{}/plot.svg?kind=waveforms",
            ids[2]
        )),
    )
    .await;
    assert_eq!(status, 200);
    assert!(texts(&waves).iter().any(|l| l.contains("degrees")));
    // Without a sample rate there is no amplitude spectrum: a clear 409.
    let r = c
        .get(s.url(&format!(
            "/v1/assets/gb-1/records/{}/plot.svg?kind=amplitude",
            ids[2]
        )))
        .send()
        .await
        .unwrap();
    let p = problem(r, 409).await;
    assert!(p["detail"].as_str().unwrap().contains("sample rate"), "{p}");

    // The assets list: the latest FM4 and M6A with their IRatio, and the status.
    let a = get_json(&c, &s.url("/v1/assets")).await;
    let asset = &a["assets"][0];
    assert_eq!(asset["name"], "gb-1");
    assert_eq!(asset["latest"]["record_id"], ids[2].as_str());
    assert!((asset["latest"]["fm4"]["iratio_percent"].as_f64().unwrap() - fm4_ratio).abs() < 1e-9);
    let worst = [&asset["latest"]["fm4"], &asset["latest"]["m6a"]]
        .iter()
        .map(|x| x["iratio_percent"].as_f64().unwrap())
        .fold(f64::NAN, f64::max);
    let expect = if worst >= 300.0 {
        "alarm"
    } else if worst >= 100.0 {
        "warning"
    } else {
        "ok"
    };
    assert_eq!(asset["latest"]["status"], expect, "{asset}");
    assert_eq!(a["thresholds"]["iratio_warning_percent"], 100.0);

    // /metrics: per asset, channel and indicator, the latest value and its IRatio.
    let r = c.get(s.url("/metrics")).send().await.unwrap();
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("application/openmetrics-text"));
    let m = r.text().await.unwrap();
    let gauge = |name: &str| -> f64 {
        let key = format!("{name}{{asset=\"gb-1\",channel=\"a1\",indicator=\"fm4\"}} ");
        let line = m
            .lines()
            .find(|l| l.starts_with(&key))
            .unwrap_or_else(|| panic!("{key} in\n{m}"));
        line[key.len()..].parse().unwrap()
    };
    assert!((gauge("motorgear_indicator") - fm4).abs() < 1e-9);
    assert!((gauge("motorgear_indicator_iratio_percent") - fm4_ratio).abs() < 1e-6);
    assert!(m.contains("motorgear_build_info{version=\""));
    assert!(m.contains("motorgear_indicator_assets_omitted 0"));
    assert!(m.ends_with("# EOF\n"));
    for line in m
        .lines()
        .filter(|l| l.starts_with("# TYPE") && l.ends_with(" counter"))
    {
        let name = line.split_whitespace().nth(2).unwrap();
        assert!(m.contains(&format!("{name}_total")), "{line}");
    }

    // CORS: the configured origin may read (and its preflight is answered before the token
    // check); another origin gets no grant.
    let r = c
        .request(reqwest::Method::OPTIONS, s.url("/v1/assets"))
        .header("origin", "https://grafana.example.com")
        .header("access-control-request-method", "GET")
        .header("access-control-request-headers", "authorization")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(
        r.headers()["access-control-allow-origin"],
        "https://grafana.example.com"
    );
    let r = c
        .get(s.url("/v1/assets"))
        .header("origin", "https://elsewhere.example.com")
        .send()
        .await
        .unwrap();
    assert!(r.headers().get("access-control-allow-origin").is_none());

    // Compression for clients that accept it; the same CSV once decompressed.
    let r = c
        .get(s.url("/v1/assets/gb-1/trend?indicator=fm4&indicator=m6a&format=csv"))
        .header("accept-encoding", "gzip")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["content-encoding"], "gzip");
    let bytes = r.bytes().await.unwrap();
    let mut plain = String::new();
    flate2::read::GzDecoder::new(&bytes[..])
        .read_to_string(&mut plain)
        .unwrap();
    assert_eq!(plain, csv);
    // A browser's Accept-Encoding: zstd, the fastest of the three to compress.
    let r = c
        .get(s.url("/v1/assets/gb-1/trend?indicator=fm4&indicator=m6a&format=csv"))
        .header("accept-encoding", "gzip, deflate, br, zstd")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["content-encoding"], "zstd");
    let bytes = r.bytes().await.unwrap();
    assert_eq!(zstd::decode_all(&bytes[..]).unwrap(), csv.as_bytes());

    // The healthcheck subcommand: 0 against the live server, non-zero against nothing.
    let ok = std::process::Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(["healthcheck", "--url", &s.url("")])
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = closed.local_addr().unwrap().port();
    drop(closed);
    let down = std::process::Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(["healthcheck", "--url", &format!("http://127.0.0.1:{port}")])
        .output()
        .unwrap();
    assert!(!down.status.success());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_metrics_export_is_bounded_by_assets() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--metrics-max-assets", "1"], &[]);
    let c = client();
    for asset in ["a-1", "a-2"] {
        let r = upload(
            &c,
            &s,
            asset,
            common::records::OPTIONS,
            data("gfd_healthy_30hz_load0.csv"),
        )
        .await;
        let job: Value = r.json().await.unwrap();
        wait_job(&c, &s, job["id"].as_str().unwrap(), &["succeeded"]).await;
    }
    let m = c
        .get(s.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(m.contains("motorgear_indicator{asset=\"a-1\""));
    assert!(!m.contains("asset=\"a-2\""));
    assert!(m.contains("motorgear_indicator_assets_omitted 1"));
}
