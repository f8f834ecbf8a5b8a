//! The small-job load both service benches drive: a 2048-row CSV uploaded as an analysis
//! job, submitted by concurrent clients, at a pace or back to back, and `GET /v1/jobs/{id}`
//! polled by 50 clients for its latency.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;

use super::server::metric;

pub fn small_csv() -> Vec<u8> {
    let mut s = String::from("vib\n");
    for i in 0..2048 {
        let th = std::f64::consts::TAU * i as f64 / 128.0;
        s.push_str(&format!("{:.5}\n", (8.0 * th).sin() + 0.3 * th.cos()));
    }
    s.into_bytes()
}

pub async fn succeeded(c: &reqwest::Client, base: &str) -> i64 {
    metric(c, base, "motorgear_jobs{state=\"succeeded\"}").await
}

pub async fn queue_depth(c: &reqwest::Client, base: &str) -> i64 {
    metric(c, base, "motorgear_queue_depth").await
}

/// Uploads one small record for `asset`; asserts the 202.
pub async fn upload_small(
    c: &reqwest::Client,
    base: &str,
    asset: &str,
    body: &[u8],
) -> reqwest::Response {
    let r = c
        .post(format!(
            "{base}/v1/assets/{asset}/records?signal=vib&period_samples=128&mesh_order=8"
        ))
        .header("content-type", "text/csv")
        .body(body.to_vec())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    r
}

pub async fn submit_many(
    c: &reqwest::Client,
    base: &str,
    n: usize,
    clients: usize,
    body: Arc<Vec<u8>>,
) -> Vec<String> {
    let per = n / clients;
    let mut tasks = Vec::new();
    for k in 0..clients {
        let (c, base, body) = (c.clone(), base.to_string(), body.clone());
        tasks.push(tokio::spawn(async move {
            let mut ids = Vec::with_capacity(per);
            for _ in 0..per {
                let r = upload_small(&c, &base, &format!("bench-{k}"), &body).await;
                let v: Value = r.json().await.unwrap();
                ids.push(v["id"].as_str().unwrap().to_string());
            }
            ids
        }));
    }
    let mut ids = Vec::new();
    for t in tasks {
        ids.extend(t.await.unwrap());
    }
    ids
}

/// Submits at `rate` jobs/s from `clients` clients until `stop`; returns how many.
pub async fn submit_paced(
    c: &reqwest::Client,
    base: &str,
    rate: f64,
    clients: usize,
    body: Arc<Vec<u8>>,
    stop: &Arc<AtomicBool>,
) -> usize {
    let mut tasks = Vec::new();
    for k in 0..clients {
        let (c, base, body, stop) = (c.clone(), base.to_string(), body.clone(), stop.clone());
        tasks.push(tokio::spawn(async move {
            let mut tick = tokio::time::interval(Duration::from_secs_f64(clients as f64 / rate));
            let mut n = 0;
            while !stop.load(Ordering::Relaxed) {
                tick.tick().await;
                upload_small(&c, &base, &format!("paced-{k}"), &body).await;
                n += 1;
            }
            n
        }));
    }
    let mut n = 0;
    for t in tasks {
        n += t.await.unwrap();
    }
    n
}

/// 50 clients, 200 `GET /v1/jobs/{id}` each back to back: sorted latencies (ms) and the
/// wall time (s).
pub async fn poll_jobs(c: &reqwest::Client, base: &str, ids: &Arc<Vec<String>>) -> (Vec<f64>, f64) {
    let start = Instant::now();
    let mut tasks = Vec::new();
    for k in 0..50 {
        let (c, base, ids) = (c.clone(), base.to_string(), ids.clone());
        tasks.push(tokio::spawn(async move {
            let mut lat = Vec::with_capacity(200);
            for i in 0..200 {
                let id = &ids[(k * 7919 + i * 104729) % ids.len()];
                let t = Instant::now();
                let r = c.get(format!("{base}/v1/jobs/{id}")).send().await.unwrap();
                assert_eq!(r.status(), 200);
                let _ = r.bytes().await.unwrap();
                lat.push(t.elapsed().as_secs_f64() * 1000.0);
            }
            lat
        }));
    }
    let mut lat = Vec::new();
    for t in tasks {
        lat.extend(t.await.unwrap());
    }
    lat.sort_by(f64::total_cmp);
    (lat, start.elapsed().as_secs_f64())
}

pub fn report_latency(when: &str, lat: &[f64], secs: f64, load: Option<String>) {
    let q = |p: f64| lat[((lat.len() - 1) as f64 * p) as usize];
    println!(
        "latency ({when}): GET /v1/jobs/{{id}}, 50 concurrent clients, {} requests ({:.0}/s): p50 {:.2} ms, p90 {:.2} ms, p99 {:.2} ms, max {:.2} ms{}",
        lat.len(),
        lat.len() as f64 / secs,
        q(0.5),
        q(0.9),
        q(0.99),
        lat[lat.len() - 1],
        load.map(|l| format!("; {l}")).unwrap_or_default()
    );
}
