//! Soak benchmark: `SOAK_MINUTES` (default 30) of mixed traffic against a real
//! `motorgear serve` (release build) on loopback, with a `kill -9` and a restart half-way,
//! sampling every 10 s the data directory's size, the server's open file descriptors and
//! its resident memory. Traffic, per second on average:
//! - uploads of the two real records (3 MB each) to five assets, one in eight poisoned with
//!   a bad cell (its job fails; the retention rule removes its upload after a minute), one in
//!   sixteen cancelled at once;
//! - a deleter keeping the newest 12 records of each asset (as a fleet's retention would);
//! - polls of jobs, records, spectra (JSON and CSV), trends, assets and metrics;
//! - a small simulation attached to an asset every 20 s;
//! - a trickling client every 30 s (it gets 408) and a client that never sends its headers.
//!
//! `cargo bench --bench soak` (or `SOAK_MINUTES=5 cargo bench --bench soak`). Figures are
//! printed, never asserted: the claim is that size, descriptors and memory are flat.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use common::server::Server;
use tokio::io::AsyncWriteExt;

const ASSETS: usize = 5;
const KEEP_PER_ASSET: usize = 12;
const Q: &str = "signal=a1&period_samples=2151";

/// Asset `i`: the five rigs, then the simulated one.
fn asset(i: usize) -> String {
    if i < ASSETS {
        format!("rig-{i}")
    } else {
        "rig-sim".into()
    }
}

/// The soak's server: short retentions and sweep interval, so the upkeep runs during it.
fn start_server(data: &Path) -> Server {
    let args = [
        "--workers",
        "2",
        "--failed-upload-retention-days",
        "0.0007",
        "--sweep-interval-seconds",
        "30",
        "--body-timeout-seconds",
        "5",
        "--header-timeout-seconds",
        "10",
    ];
    Server::start(data, &args, |_| {})
}

fn dir_bytes(p: &Path) -> u64 {
    std::fs::read_dir(p)
        .map(|d| {
            d.flatten()
                .map(|e| match e.metadata() {
                    Ok(m) if m.is_dir() => dir_bytes(&e.path()),
                    Ok(m) => m.len(),
                    Err(_) => 0,
                })
                .sum()
        })
        .unwrap_or(0)
}

/// What the clients saw.
#[derive(Default)]
struct Counters {
    requests: AtomicU64,
    server_errors: AtomicU64,
    refused: AtomicU64,
    uploads: AtomicU64,
    deletes: AtomicU64,
    cancels: AtomicU64,
    timeouts_408: AtomicU64,
}

/// The traffic's shared state: the server's address (it changes at the restart), the
/// counters, the records uploaded per asset.
struct Traffic {
    base: Mutex<String>,
    c: reqwest::Client,
    counts: Counters,
    records: Mutex<Vec<Vec<(String, String)>>>,
    stop: AtomicBool,
    healthy: Vec<u8>,
    broken: Vec<u8>,
    poisoned: Vec<u8>,
}

impl Traffic {
    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base.lock().unwrap())
    }

    fn addr(&self) -> String {
        self.base
            .lock()
            .unwrap()
            .trim_start_matches("http://")
            .to_string()
    }

    fn note(&self, r: &Result<reqwest::Response, reqwest::Error>) {
        self.counts.requests.fetch_add(1, Ordering::Relaxed);
        if let Ok(r) = r {
            if r.status().is_server_error() {
                self.counts.server_errors.fetch_add(1, Ordering::Relaxed);
            }
            if r.status() == 429 || r.status() == 503 {
                self.counts.refused.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    async fn get(&self, path: &str) -> Option<Value> {
        let r = self.c.get(self.url(path)).send().await;
        self.note(&r);
        let r = r.ok()?;
        if !r.status().is_success() {
            return None;
        }
        r.json().await.ok()
    }
}

async fn uploader(t: Arc<Traffic>, seed: u64) {
    let mut n = seed;
    while !t.stop.load(Ordering::Relaxed) {
        n = n
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let asset = (n >> 33) as usize % ASSETS;
        let body = match (n >> 40) % 8 {
            0 => t.poisoned.clone(),
            1..=4 => t.healthy.clone(),
            _ => t.broken.clone(),
        };
        let baseline = (n >> 45) % 10 == 0;
        let url = t.url(&format!(
            "/v1/assets/rig-{asset}/records?{Q}&baseline={baseline}"
        ));
        let r =
            t.c.post(url)
                .header("content-type", "text/csv")
                .body(body)
                .send()
                .await;
        t.note(&r);
        if let Ok(r) = r {
            if r.status() == 202 {
                t.counts.uploads.fetch_add(1, Ordering::Relaxed);
                if let Ok(v) = r.json::<Value>().await {
                    let (job, rec) = (v["id"].as_str(), v["record_id"].as_str());
                    if let (Some(job), Some(rec)) = (job, rec) {
                        if (n >> 50) % 16 == 0 {
                            let r =
                                t.c.post(t.url(&format!("/v1/jobs/{job}/cancel")))
                                    .send()
                                    .await;
                            t.note(&r);
                            t.counts.cancels.fetch_add(1, Ordering::Relaxed);
                        }
                        t.records.lock().unwrap()[asset].push((rec.to_string(), job.to_string()));
                    }
                }
            }
        }
        tokio::time::sleep(Duration::from_millis(1500)).await;
    }
}

async fn deleter(t: Arc<Traffic>) {
    while !t.stop.load(Ordering::Relaxed) {
        let doomed: Vec<(usize, String)> = {
            let mut recs = t.records.lock().unwrap();
            recs.iter_mut()
                .enumerate()
                .flat_map(|(a, v)| {
                    let extra = v.len().saturating_sub(KEEP_PER_ASSET);
                    v.drain(..extra)
                        .map(move |(r, _)| (a, r))
                        .collect::<Vec<_>>()
                })
                .collect()
        };
        for (a, r) in doomed {
            let res =
                t.c.delete(t.url(&format!("/v1/assets/{}/records/{r}", asset(a))))
                    .send()
                    .await;
            t.note(&res);
            t.counts.deletes.fetch_add(1, Ordering::Relaxed);
        }
        tokio::time::sleep(Duration::from_secs(2)).await;
    }
}

async fn poller(t: Arc<Traffic>, seed: u64) {
    let mut n = seed;
    while !t.stop.load(Ordering::Relaxed) {
        n = n
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let asset = (n >> 33) as usize % ASSETS;
        let pick = {
            let recs = t.records.lock().unwrap();
            recs[asset].last().cloned()
        };
        match ((n >> 40) % 7, pick) {
            (0, Some((_, job))) => drop(t.get(&format!("/v1/jobs/{job}")).await),
            (1, Some((rec, _))) => drop(
                t.get(&format!("/v1/assets/rig-{asset}/records/{rec}"))
                    .await,
            ),
            (2, Some((rec, _))) => drop(
                t.get(&format!(
                    "/v1/assets/rig-{asset}/records/{rec}/spectra?format=csv"
                ))
                .await,
            ),
            (3, _) => drop(
                t.get(&format!("/v1/assets/rig-{asset}/trend?indicator=fm4"))
                    .await,
            ),
            (4, _) => drop(t.get("/v1/assets").await),
            (5, _) => {
                let r = t.c.get(t.url("/metrics")).send().await;
                t.note(&r);
            }
            _ => drop(t.get("/v1/jobs?limit=20").await),
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn simulator(t: Arc<Traffic>) {
    while !t.stop.load(Ordering::Relaxed) {
        let body = json!({"preset": "g25", "set": {"duration_s": 0.5, "settle_s": 0.05}, "asset": "rig-sim"});
        let r = t.c.post(t.url("/v1/simulations")).json(&body).send().await;
        t.note(&r);
        if let Ok(r) = r {
            if let Ok(v) = r.json::<Value>().await {
                if let (Some(rec), Some(job)) = (v["record_id"].as_str(), v["id"].as_str()) {
                    // Simulated records go the same way as uploads.
                    t.records.lock().unwrap()[ASSETS].push((rec.to_string(), job.to_string()));
                }
            }
        }
        tokio::time::sleep(Duration::from_secs(20)).await;
    }
}

/// A trickling upload (408 expected) and a connection that never sends its headers.
async fn slow_clients(t: Arc<Traffic>) {
    while !t.stop.load(Ordering::Relaxed) {
        let addr = t.addr();
        if let Ok(mut s) = tokio::net::TcpStream::connect(&addr).await {
            let head = format!("POST /v1/assets/rig-0/records?{Q} HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\nContent-Length: 1000000\r\n\r\na1\n");
            let _ = s.write_all(head.as_bytes()).await;
            let mut buf = vec![0u8; 512];
            for _ in 0..200 {
                if s.write_all(b"1\n").await.is_err() {
                    break;
                }
                if let Ok(Ok(k)) = tokio::time::timeout(
                    Duration::from_millis(100),
                    tokio::io::AsyncReadExt::read(&mut s, &mut buf),
                )
                .await
                {
                    if k > 0 && buf.starts_with(b"HTTP/1.1 408") {
                        t.counts.timeouts_408.fetch_add(1, Ordering::Relaxed);
                    }
                    break;
                }
            }
        }
        if let Ok(mut s) = tokio::net::TcpStream::connect(&addr).await {
            let _ = s.write_all(b"GET /healthz HTTP/1.1\r\n").await;
            tokio::time::sleep(Duration::from_secs(15)).await;
        }
        tokio::time::sleep(Duration::from_secs(15)).await;
    }
}

/// A sample of the server's footprint.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t_s: f64,
    data_mb: f64,
    fds: usize,
    rss_mb: f64,
}

fn sample(start: Instant, s: &Server, data: &Path) -> Sample {
    Sample {
        t_s: start.elapsed().as_secs_f64(),
        data_mb: dir_bytes(data) as f64 / 1048576.0,
        fds: s.fds(),
        rss_mb: s.status_kb("VmRSS") as f64 / 1024.0,
    }
}

fn poisoned(healthy: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(healthy);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[500] = format!("oops{}", &lines[500][lines[500].find(',').unwrap_or(0)..]);
    lines.join("\n").into_bytes()
}

fn data_file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn main() {
    let minutes: f64 = std::env::var("SOAK_MINUTES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30.0);
    let total = Duration::from_secs_f64(minutes * 60.0);
    let dir = tempfile::tempdir().unwrap();
    let data: PathBuf = dir.path().to_path_buf();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async move {
        let mut server = start_server(&data);
        let healthy = data_file("gfd_healthy_30hz_load0.csv");
        let t = Arc::new(Traffic {
            base: Mutex::new(server.base.clone()),
            c: reqwest::Client::builder()
                .timeout(Duration::from_secs(60))
                .build()
                .unwrap(),
            counts: Counters::default(),
            records: Mutex::new(vec![Vec::new(); ASSETS + 1]),
            stop: AtomicBool::new(false),
            poisoned: poisoned(&healthy),
            broken: data_file("gfd_broken_tooth_30hz_load0.csv"),
            healthy,
        });
        let mut tasks = vec![
            tokio::spawn(uploader(t.clone(), 1)),
            tokio::spawn(uploader(t.clone(), 2)),
            tokio::spawn(deleter(t.clone())),
            tokio::spawn(simulator(t.clone())),
            tokio::spawn(slow_clients(t.clone())),
        ];
        for i in 0..3 {
            tasks.push(tokio::spawn(poller(t.clone(), 10 + i)));
        }
        let start = Instant::now();
        let mut samples = Vec::new();
        let mut restarted = false;
        println!(
            "{:>7} {:>9} {:>5} {:>8}",
            "t (s)", "data (MB)", "fds", "RSS (MB)"
        );
        while start.elapsed() < total {
            tokio::time::sleep(Duration::from_secs(10)).await;
            if !restarted && start.elapsed() > total / 2 {
                restarted = true;
                println!("-- kill -9 and restart --");
                drop(server);
                server = start_server(&data);
                *t.base.lock().unwrap() = server.base.clone();
            }
            let s = sample(start, &server, &data);
            println!(
                "{:>7.0} {:>9.1} {:>5} {:>8.1}",
                s.t_s, s.data_mb, s.fds, s.rss_mb
            );
            samples.push(s);
        }
        t.stop.store(true, Ordering::Relaxed);
        for task in tasks {
            task.abort();
        }
        // Quiet: the queue drains, the retention rule and the sweep run once more.
        tokio::time::sleep(Duration::from_secs(75)).await;
        let end = sample(start, &server, &data);
        report(&samples, end, &t.counts);
    });
}

fn report(samples: &[Sample], end: Sample, c: &Counters) {
    let n = samples.len().max(4);
    let q = |from: usize, to: usize, f: &dyn Fn(&Sample) -> f64| -> f64 {
        let s = &samples[from.min(samples.len())..to.min(samples.len())];
        s.iter().map(f).sum::<f64>() / s.len().max(1) as f64
    };
    let (a, b) = (n / 4, n / 2);
    let (c3, d) = (3 * n / 4, n);
    println!("\nmean over the 2nd quarter vs the 4th (after the restart):");
    println!(
        "  data dir {:.1} MB -> {:.1} MB; fds {:.1} -> {:.1}; RSS {:.1} MB -> {:.1} MB",
        q(a, b, &|s| s.data_mb),
        q(c3, d, &|s| s.data_mb),
        q(a, b, &|s| s.fds as f64),
        q(c3, d, &|s| s.fds as f64),
        q(a, b, &|s| s.rss_mb),
        q(c3, d, &|s| s.rss_mb)
    );
    println!(
        "after the traffic stopped (75 s quiet): data dir {:.1} MB, fds {}, RSS {:.1} MB",
        end.data_mb, end.fds, end.rss_mb
    );
    let l = |x: &AtomicU64| x.load(Ordering::Relaxed);
    println!(
        "requests {} (5xx {}, 429/503 {}), uploads {}, deletes {}, cancels {}, 408s seen {}",
        l(&c.requests),
        l(&c.server_errors),
        l(&c.refused),
        l(&c.uploads),
        l(&c.deletes),
        l(&c.cancels),
        l(&c.timeouts_408)
    );
}
