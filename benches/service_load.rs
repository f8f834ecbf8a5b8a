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

use common::load::{
    poll_jobs, queue_depth, report_latency, small_csv, submit_many, submit_paced, succeeded,
};
use common::server::Server;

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
