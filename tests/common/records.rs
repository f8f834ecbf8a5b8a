//! The three records the dashboard tests upload: two halves of the healthy real record as
//! the baseline (so the baseline has a spread, hence a ±3σ band), and the broken-tooth record
//! with a label that is markup.

use serde_json::Value;

use super::server::{data, upload, wait_job, Server};
use super::short_records::short_records;

/// The label of the broken-tooth record: it must show as these characters.
pub const SCRIPT_LABEL: &str = "<script>alert(1)</script>";

/// The analysis options of the uploads (that rig's gear period, no sample rate known).
pub const OPTIONS: &str = "signal=a1&period_samples=2151";

/// Lines `[from, to)` of a CSV's data rows, with its header.
pub fn rows(csv: &[u8], from: f64, to: f64) -> Vec<u8> {
    let text = std::str::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let body: Vec<&str> = lines.collect();
    let (a, b) = (
        (from * body.len() as f64) as usize,
        (to * body.len() as f64) as usize,
    );
    let mut out = String::from(header);
    out.push('\n');
    for l in &body[a..b] {
        out.push_str(l);
        out.push('\n');
    }
    out.into_bytes()
}

/// Uploads the three records to `asset` and waits for their analyses; returns the record
/// ids in measurement order.
pub async fn upload_three(c: &reqwest::Client, s: &Server, asset: &str) -> Vec<String> {
    let healthy = data("gfd_healthy_30hz_load0.csv");
    let uploads = [
        (
            rows(&healthy, 0.0, 0.5),
            "baseline=true&measured_at=2026-01-05T08:00:00Z&label=healthy%20first%20half",
        ),
        (
            rows(&healthy, 0.5, 1.0),
            "baseline=true&measured_at=2026-01-12T08:00:00Z&label=healthy%20second%20half",
        ),
        (
            data("gfd_broken_tooth_30hz_load0.csv"),
            "measured_at=2026-02-05T08:00:00Z&label=%3Cscript%3Ealert(1)%3C%2Fscript%3E",
        ),
    ];
    let mut ids = Vec::new();
    for (body, q) in uploads {
        let r = upload(c, s, asset, &format!("{OPTIONS}&{q}"), body).await;
        assert_eq!(r.status(), 202);
        let job: Value = r.json().await.unwrap();
        let done = wait_job(c, s, job["id"].as_str().unwrap(), &["succeeded", "failed"]).await;
        assert_eq!(done["state"], "succeeded", "{done}");
        ids.push(job["record_id"].as_str().unwrap().to_string());
    }
    ids
}

/// Uploads `n` short records to `asset` ([`short_records`], one hour apart from 2026-03-01, the first 5 as baseline), 4 at a
/// time, and waits until the last has been analysed; returns the record ids in
/// measurement order.
pub async fn upload_many(c: &reqwest::Client, s: &Server, asset: &str, n: usize) -> Vec<String> {
    let bodies = short_records(n);
    let mut ids = vec![String::new(); n];
    let mut jobs = Vec::new();
    for chunk in (0..n).collect::<Vec<_>>().chunks(4) {
        let sent = chunk.iter().map(|&i| {
            let (day, hour) = (1 + i / 24, i % 24);
            let q = format!(
                "{OPTIONS}&measured_at=2026-03-{day:02}T{hour:02}:00:00Z&baseline={}&label=short%20{i}",
                i < 5
            );
            let body = bodies[i].clone();
            async move {
                // The queue's admission limits answer 429/503 while it is full: retry.
                loop {
                    let r = upload(c, s, asset, &q, body.clone()).await;
                    if r.status() != 429 && r.status() != 503 {
                        return (i, r);
                    }
                    tokio::time::sleep(std::time::Duration::from_millis(200)).await;
                }
            }
        });
        for (i, r) in futures_util::future::join_all(sent).await {
            assert_eq!(r.status(), 202, "upload {i}");
            let job: Value = r.json().await.unwrap();
            ids[i] = job["record_id"].as_str().unwrap().to_string();
            jobs.push(job["id"].as_str().unwrap().to_string());
        }
    }
    for id in &jobs {
        let done = wait_job(c, s, id, &["succeeded", "failed"]).await;
        assert_eq!(done["state"], "succeeded", "{done}");
    }
    ids
}
