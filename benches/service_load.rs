//! Service benchmark against a real `motorgear serve` process (release
//! build) on loopback with synchronous=FULL:
//! 1. throughput: small analysis jobs submitted by 16 concurrent clients, from the first
//!    submission to the last job succeeded (submit, claim, run, store), jobs/s;
//! 2. latency: p50/p99 of `GET /v1/jobs/{id}` from 50 concurrent clients, back to back:
//!    with the queue idle; while jobs run (the target: a backlog keeps the workers busy and
//!    jobs keep arriving at 300/s); and in overload (uploads as fast as 8 clients can);
//! 3. memory: server RSS growth while a ~300 MB CSV is uploaded (API-only server, so no
//!    analysis runs during the measurement).
//!
//! `cargo bench --bench service_load`. Figures are printed, never asserted.

mod common;

use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;

use common::server::{metric, Server};

fn small_csv() -> Vec<u8> {
    let mut s = String::from("vib\n");
    for i in 0..2048 {
        let th = std::f64::consts::TAU * i as f64 / 128.0;
        s.push_str(&format!("{:.5}\n", (8.0 * th).sin() + 0.3 * th.cos()));
    }
    s.into_bytes()
}

async fn succeeded(c: &reqwest::Client, base: &str) -> i64 {
    metric(c, base, "motorgear_jobs{state=\"succeeded\"}").await
}

async fn queue_depth(c: &reqwest::Client, base: &str) -> i64 {
    metric(c, base, "motorgear_queue_depth").await
}

/// Uploads one small record for `asset`; asserts the 202.
async fn upload_small(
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

async fn submit_many(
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

async fn throughput_and_latency(dir: &Path) {
    // MOTORGEAR_BENCH_SYNC=normal compares with synchronous=NORMAL (the target is for FULL).
    let sync = std::env::var("MOTORGEAR_BENCH_SYNC").unwrap_or_else(|_| "full".into());
    println!("synchronous={sync}");
    let workers = std::env::var("MOTORGEAR_BENCH_WORKERS").unwrap_or_else(|_| "2".into());
    let s = Server::start(
        dir,
        &["--synchronous", &sync, "--workers", &workers],
        |_| {},
    );
    let c = reqwest::Client::builder()
        .pool_max_idle_per_host(64)
        .build()
        .unwrap();
    let body = Arc::new(small_csv());
    // Warm-up.
    submit_many(&c, &s.base, 32, 16, body.clone()).await;
    while succeeded(&c, &s.base).await < 32 {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let n = 3008;
    let start = Instant::now();
    let ids = submit_many(&c, &s.base, n, 16, body.clone()).await;
    assert_eq!(ids.len(), n);
    let submitted = start.elapsed().as_secs_f64();
    while succeeded(&c, &s.base).await < (n + 32) as i64 {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let total = start.elapsed().as_secs_f64();
    println!(
        "throughput: {n} small analysis jobs (2048-row CSV upload each) by 16 clients: submitted in {submitted:.2} s, all succeeded after {total:.2} s = {:.0} jobs/s end to end",
        n as f64 / total
    );

    // Latency of GET /v1/jobs/{id} with 50 clients: with the queue idle (the read path
    // alone); while jobs run (the target): a backlog keeps both workers busy and new jobs
    // arrive at the target rate, 300/s; and in overload, with 8 clients uploading as fast
    // as they can, beyond what the workers can run.
    let ids = Arc::new(ids);
    let (lat, secs) = poll_jobs(&c, &s.base, &ids).await;
    report_latency("queue idle", &lat, secs, None);

    submit_many(&c, &s.base, 800, 16, body.clone()).await;
    let stop = Arc::new(AtomicBool::new(false));
    let paced = {
        let (c, base, body, stop) = (c.clone(), s.base.clone(), body.clone(), stop.clone());
        tokio::spawn(async move { submit_paced(&c, &base, 300.0, 8, body, &stop).await })
    };
    let done_before = succeeded(&c, &s.base).await;
    let (lat, secs) = poll_jobs(&c, &s.base, &ids).await;
    let done = succeeded(&c, &s.base).await - done_before;
    stop.store(true, Ordering::Relaxed);
    let arrived = paced.await.unwrap();
    let queued = queue_depth(&c, &s.base).await;
    report_latency(
        "while jobs run",
        &lat,
        secs,
        Some(format!(
            "{:.0} jobs/s arriving, {:.0} jobs/s completed meanwhile, {queued} still queued after",
            arrived as f64 / secs,
            done as f64 / secs
        )),
    );
    while queue_depth(&c, &s.base).await > 0 {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }

    let done_before = succeeded(&c, &s.base).await;
    let background = {
        let (c, base, body) = (c.clone(), s.base.clone(), body.clone());
        tokio::spawn(async move { submit_many(&c, &base, 1600, 8, body).await })
    };
    let (lat, secs) = poll_jobs(&c, &s.base, &ids).await;
    let done = succeeded(&c, &s.base).await - done_before;
    let _ = background.await;
    report_latency(
        "overload",
        &lat,
        secs,
        Some(format!(
            "8 clients uploading back to back, {:.0} jobs/s completed meanwhile",
            done as f64 / secs
        )),
    );
}

/// Submits at `rate` jobs/s from `clients` clients until `stop`; returns how many.
async fn submit_paced(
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
async fn poll_jobs(c: &reqwest::Client, base: &str, ids: &Arc<Vec<String>>) -> (Vec<f64>, f64) {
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

fn report_latency(when: &str, lat: &[f64], secs: f64, load: Option<String>) {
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

async fn upload_memory(dir: &Path) {
    let csv = dir.join("big.csv");
    {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&csv).unwrap());
        writeln!(w, "time,vibration,encoder").unwrap();
        for i in 0..11_000_000u64 {
            let t = i as f64 / 20_000.0;
            writeln!(
                w,
                "{t:.8},{:.9},{}",
                (t * 1000.0).sin(),
                u8::from((t * 900.0).fract() < 0.5)
            )
            .unwrap();
        }
    }
    let bytes = std::fs::metadata(&csv).unwrap().len();
    let s = Server::start(&dir.join("api-only"), &["--workers", "0"], |_| {});
    tokio::time::sleep(Duration::from_millis(300)).await;
    let before = s.status_kb("VmRSS:");
    let c = reqwest::Client::new();
    let file = tokio::fs::File::open(&csv).await.unwrap();
    let t = Instant::now();
    let r = c
        .post(format!(
            "{}/v1/assets/big/records?signal=vibration&time=time&encoder=encoder&ppr=60",
            s.base
        ))
        .header("content-type", "text/csv")
        .header("content-length", bytes.to_string())
        .body(reqwest::Body::from(file))
        .send()
        .await
        .unwrap();
    let secs = t.elapsed().as_secs_f64();
    assert_eq!(r.status(), 202);
    let peak = s.status_kb("VmHWM:");
    println!(
        "upload: {:.0} MB CSV streamed in {secs:.2} s ({:.0} MB/s); server RSS before {:.1} MB, peak {:.1} MB: growth {:.1} MB",
        bytes as f64 / 1e6,
        bytes as f64 / 1e6 / secs,
        before as f64 / 1024.0,
        peak as f64 / 1024.0,
        (peak.saturating_sub(before)) as f64 / 1024.0
    );
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        throughput_and_latency(&dir.path().join("queue")).await;
        upload_memory(dir.path()).await;
    });
}
