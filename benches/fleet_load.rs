//! Scale-out benchmark: the same small analysis jobs (2048-row CSV uploads) end to end, and
//! `GET /v1/jobs/{id}` latency while jobs run, on
//! 1. SQLite: one `motorgear serve --workers 2` (synchronous=FULL);
//! 2. PostgreSQL: one `--role api` process and two `--role worker --workers 1` processes,
//!    each with its own data directory, on a fresh database of the local server (made as
//!    the tests make theirs, `tests/common/pg.rs`: the admin URL
//!    `postgres://postgres@127.0.0.1:5432/test`, or `MOTORGEAR_TEST_PG_ADMIN_URL`).
//!
//! For PostgreSQL it also measures the database's share of each job: transactions and rows
//! written (`pg_stat_database`), and the CPU time of every `postgres` process
//! (`/proc/PID/stat`) against that of the motorgear processes, and from them how many
//! workers one PostgreSQL serves before it, not the workers, is the limit.
//!
//! `cargo bench --bench fleet_load` (`MOTORGEAR_BENCH_JOBS`, default 1000). Figures are
//! printed, never asserted.

mod common;
#[path = "../tests/common/pg.rs"]
#[allow(dead_code)]
mod pg;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::load::{poll_jobs, report_latency, small_csv, submit_many, submit_paced, succeeded};
use common::server::Server;
use pg::{admin_url, psql_at, Database};

/// CPU seconds (user + system) of the processes whose command name is `comm`, or of `pids`.
fn cpu_seconds(comm: Option<&str>, pids: &[u32]) -> f64 {
    let tick = 100.0; // USER_HZ on Linux
    let mut total = 0.0;
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return 0.0;
    };
    for e in dir.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Ok(pid) = name.parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            continue;
        };
        let (Some(open), Some(close)) = (stat.find('('), stat.rfind(')')) else {
            continue;
        };
        let wanted = match comm {
            Some(c) => &stat[open + 1..close] == c,
            None => pids.contains(&pid),
        };
        if !wanted {
            continue;
        }
        let fields: Vec<&str> = stat[close + 2..].split_whitespace().collect();
        // utime and stime are fields 14 and 15 of stat, 12 and 13 after the command.
        let t: f64 =
            fields[11].parse::<f64>().unwrap_or(0.0) + fields[12].parse::<f64>().unwrap_or(0.0);
        total += t / tick;
    }
    total
}

/// What the database did: transactions committed and rows written.
fn db_counters(url: &str, name: &str) -> (f64, f64) {
    let row = psql_at(
        url,
        &format!("SELECT xact_commit, tup_inserted + tup_updated + tup_deleted FROM pg_stat_database WHERE datname = '{name}'"),
    );
    let mut it = row.split('|').map(|v| v.parse::<f64>().unwrap_or(0.0));
    (it.next().unwrap_or(0.0), it.next().unwrap_or(0.0))
}

async fn wait_succeeded(c: &reqwest::Client, base: &str, n: i64) {
    while succeeded(c, base).await < n {
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// The throughput run: about `n` jobs (a multiple of the 16 clients) after a warm-up of
/// 32; returns the jobs run in all (warm-up included) and the measured jobs/s.
async fn throughput(c: &reqwest::Client, base: &str, n: usize) -> (usize, f64) {
    let body = Arc::new(small_csv());
    submit_many(c, base, 32, 16, body.clone()).await;
    wait_succeeded(c, base, 32).await;
    let start = Instant::now();
    let n = submit_many(c, base, n, 16, body).await.len();
    wait_succeeded(c, base, (n + 32) as i64).await;
    (n + 32, n as f64 / start.elapsed().as_secs_f64())
}

/// GET latency while a backlog keeps the workers busy and jobs arrive at `rate`/s.
async fn latency_while_running(c: &reqwest::Client, base: &str, rate: f64) {
    let body = Arc::new(small_csv());
    let ids = Arc::new(submit_many(c, base, 400, 16, body.clone()).await);
    let stop = Arc::new(AtomicBool::new(false));
    let paced = {
        let (c, base, body, stop) = (c.clone(), base.to_string(), body.clone(), stop.clone());
        tokio::spawn(async move { submit_paced(&c, &base, rate, 8, body, &stop).await })
    };
    let (lat, secs) = poll_jobs(c, base, &ids).await;
    stop.store(true, Ordering::Relaxed);
    let arrived = paced.await.unwrap();
    report_latency(
        "while jobs run",
        &lat,
        secs,
        Some(format!("{:.0} jobs/s arriving", arrived as f64 / secs)),
    );
}

fn client() -> reqwest::Client {
    reqwest::Client::builder()
        .pool_max_idle_per_host(64)
        .build()
        .unwrap()
}

async fn on_sqlite(dir: &Path, n: usize) {
    let s = Server::start(dir, &["--workers", "2", "--synchronous", "full"], |_| {});
    let c = client();
    let cpu0 = cpu_seconds(None, &[s.child.id()]);
    let (jobs, rate) = throughput(&c, &s.base, n).await;
    let cpu = cpu_seconds(None, &[s.child.id()]) - cpu0;
    println!(
        "SQLite, one process, 2 workers: {} jobs end to end {rate:.0} jobs/s; motorgear CPU {:.2} ms per job",
        jobs - 32,
        1000.0 * cpu / jobs as f64
    );
    latency_while_running(&c, &s.base, 150.0).await;
}

async fn on_postgres(dir: &Path, n: usize) {
    let admin = admin_url();
    let db = Database::create();
    let (name, url) = (db.name.clone(), db.url());
    {
        let api = Server::start(
            &dir.join("api"),
            &[
                "--database-url",
                &url,
                "--role",
                "api",
                "--synchronous",
                "full",
            ],
            |_| {},
        );
        let workers: Vec<Server> = (1..=2)
            .map(|i| {
                Server::start(
                    &dir.join(format!("worker-{i}")),
                    &["--database-url", &url, "--role", "worker", "--workers", "1"],
                    |_| {},
                )
            })
            .collect();
        let pids: Vec<u32> = std::iter::once(&api)
            .chain(&workers)
            .map(|s| s.child.id())
            .collect();
        let worker_pids: Vec<u32> = workers.iter().map(|s| s.child.id()).collect();
        let c = client();
        let (x0, r0) = db_counters(&admin, &name);
        let (pg0, mg0, w0) = (
            cpu_seconds(Some("postgres"), &[]),
            cpu_seconds(None, &pids),
            cpu_seconds(None, &worker_pids),
        );
        let (jobs, rate) = throughput(&c, &api.base, n).await;
        let (x1, r1) = db_counters(&admin, &name);
        let measured = jobs - 32;
        let jobs = jobs as f64;
        let pg = (cpu_seconds(Some("postgres"), &[]) - pg0) / jobs;
        let mg = (cpu_seconds(None, &pids) - mg0) / jobs;
        let w = (cpu_seconds(None, &worker_pids) - w0) / jobs;
        println!(
            "PostgreSQL, one API and two worker processes (1 worker each): {measured} jobs end to end {rate:.0} jobs/s"
        );
        println!(
            "  per job: {:.1} transactions, {:.1} rows written, PostgreSQL CPU {:.2} ms, motorgear CPU {:.2} ms (workers {:.2} ms); the /metrics polls of this bench (every 200 ms) included",
            (x1 - x0) / jobs,
            (r1 - r0) / jobs,
            1000.0 * pg,
            1000.0 * mg,
            1000.0 * w
        );
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get()) as f64;
        if pg > 0.0 {
            println!(
                "  one PostgreSQL core serves {:.0} jobs/s of this kind, the work of {:.1} worker cores at {:.2} ms each; on {cores} cores: {:.0} workers before the database is the limit",
                1.0 / pg,
                w / pg,
                1000.0 * w,
                cores * w / pg
            );
        }
        latency_while_running(&c, &api.base, 150.0).await;
    }
    // The database goes with `db`, after the servers.
}

fn main() {
    let n = std::env::var("MOTORGEAR_BENCH_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000usize);
    let dir = tempfile::tempdir().expect("temp dir");
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        on_sqlite(&dir.path().join("sqlite"), n).await;
        on_postgres(&dir.path().join("pg"), n).await;
    });
}
