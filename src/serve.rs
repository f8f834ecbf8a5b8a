//! `motorgear serve`: the HTTP service with its embedded SQLite store and workers.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::{watch, Notify};

use crate::api::{self, auth::Tokens, AppShared, AppState};
use crate::metrics::Metrics;
use crate::queue::{spawn_maintenance, spawn_workers, WorkerConfig};
use crate::store::{Durability, Store};

/// Options of `serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct ServeArgs {
    /// Address and port to listen on. Without MOTORGEAR_TOKENS only loopback is allowed.
    #[arg(long, default_value = "127.0.0.1:8080", value_name = "ADDR:PORT")]
    pub listen: SocketAddr,
    /// Directory of the database, uploads and spectra (created if missing).
    #[arg(
        long,
        env = "MOTORGEAR_DATA_DIR",
        default_value = "motorgear-data",
        value_name = "DIR"
    )]
    pub data_dir: PathBuf,
    /// Concurrent jobs (default: the number of cores; 0 = API only, jobs wait for another
    /// process on the same data directory).
    #[arg(long, value_name = "N")]
    pub workers: Option<usize>,
    /// Largest request body (bytes, or with a K, M or G suffix: powers of 1024).
    #[arg(long, default_value = "1G", value_parser = parse_size, value_name = "SIZE")]
    pub body_limit: u64,
    /// Commit durability: full (survives power loss) or normal (may lose the last commits
    /// on power loss, never on a process crash).
    #[arg(long, value_enum, default_value_t = Durability::Full)]
    pub synchronous: Durability,
    /// Job lease (s): a job whose worker stops heartbeating for this long is re-queued.
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub lease_seconds: f64,
    /// Heartbeat interval (s), below the lease.
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS")]
    pub heartbeat_seconds: f64,
    /// At shutdown, how long running jobs may take to finish before they are released to the
    /// queue (s).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub shutdown_grace_seconds: f64,
}

/// Parses `1073741824`, `512M`, `1G`, `64K`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let s = s.trim();
    let (num, mult) = match s.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let m: u64 = match c.to_ascii_uppercase() {
                'K' => 1 << 10,
                'M' => 1 << 20,
                'G' => 1 << 30,
                _ => return Err(format!("unknown size suffix {c:?} (K, M or G)")),
            };
            (&s[..i], m)
        }
        _ => (s, 1),
    };
    let n: u64 = num
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a size such as 1G or 1048576"))?;
    n.checked_mul(mult)
        .filter(|v| *v > 0)
        .ok_or_else(|| format!("size {s:?} out of range"))
}

/// Runs the service until SIGTERM or SIGINT.
pub async fn run(args: ServeArgs) -> Result<(), String> {
    let tokens = Tokens::parse(&std::env::var("MOTORGEAR_TOKENS").unwrap_or_default())
        .map_err(|e| format!("MOTORGEAR_TOKENS: {e}"))?;
    if !tokens.enabled() && !args.listen.ip().is_loopback() {
        return Err(format!(
            "refusing to listen on {} without tokens: set MOTORGEAR_TOKENS=\"write:SECRET,read:SECRET\" or listen on 127.0.0.1",
            args.listen
        ));
    }
    if !(args.lease_seconds > 0.0
        && args.heartbeat_seconds > 0.0
        && args.heartbeat_seconds < args.lease_seconds)
    {
        return Err("the heartbeat interval must be positive and shorter than the lease".into());
    }
    std::fs::create_dir_all(args.data_dir.join("uploads"))
        .and_then(|_| std::fs::create_dir_all(args.data_dir.join("spectra")))
        .map_err(|e| {
            format!(
                "cannot create the data directory {}: {e}",
                args.data_dir.display()
            )
        })?;
    let workers = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    let db = args.data_dir.join("motorgear.db");
    let store = Store::open(&db, args.synchronous, (workers as u32 + 4).max(8))
        .await
        .map_err(|e| format!("cannot open {}: {e}", db.display()))?;
    let notify = Arc::new(Notify::new());
    let metrics = Arc::new(Metrics::default());
    let ready = Arc::new(AtomicBool::new(true));
    let (shutdown_tx, shutdown_rx) = watch::channel(false);
    let cfg = WorkerConfig {
        owner_prefix: format!("{}-{}", std::process::id(), uuid::Uuid::now_v7().simple()),
        lease: Duration::from_secs_f64(args.lease_seconds),
        heartbeat: Duration::from_secs_f64(args.heartbeat_seconds),
        poll: Duration::from_millis(250),
        backoff_base: Duration::from_secs(1),
        shutdown_grace: Duration::from_secs_f64(args.shutdown_grace_seconds.max(0.0)),
        data_dir: args.data_dir.clone(),
        test_jobs: std::env::var("MOTORGEAR_TEST_JOBS").is_ok_and(|v| v == "1"),
    };
    let test_jobs = cfg.test_jobs;
    let worker_handles = spawn_workers(
        workers,
        store.clone(),
        cfg,
        notify.clone(),
        metrics.clone(),
        shutdown_rx.clone(),
    )
    .map_err(|e| format!("cannot start the job threads: {e}"))?;
    let maintenance = spawn_maintenance(store.clone(), notify.clone(), shutdown_rx.clone());
    let state = AppState::new(AppShared {
        store: store.clone(),
        data_dir: args.data_dir.clone(),
        notify,
        metrics,
        tokens,
        body_limit: args.body_limit,
        test_jobs,
        ready: ready.clone(),
    });
    let app = api::router(state);
    let listener = tokio::net::TcpListener::bind(args.listen)
        .await
        .map_err(|e| format!("cannot listen on {}: {e}", args.listen))?;
    let local = listener.local_addr().map_err(|e| e.to_string())?;
    tracing::info!(addr = %local, workers, data_dir = %args.data_dir.display(), "motorgear listening");
    // Tests and scripts read the bound address (useful with port 0) from this line.
    println!("listening on http://{local}");
    let signal = {
        let shutdown_tx = shutdown_tx.clone();
        async move {
            wait_for_signal().await;
            tracing::info!("shutting down: no new jobs are claimed, running jobs may finish");
            ready.store(false, Ordering::Relaxed);
            let _ = shutdown_tx.send(true);
        }
    };
    axum::serve(listener, app)
        .with_graceful_shutdown(signal)
        .await
        .map_err(|e| format!("server error: {e}"))?;
    let _ = shutdown_tx.send(true);
    for h in worker_handles {
        let _ = h.await;
    }
    let _ = maintenance.await;
    store.close().await;
    tracing::info!("stopped");
    Ok(())
}

async fn wait_for_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("1G"), Ok(1 << 30));
        assert_eq!(parse_size("512m"), Ok(512 << 20));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("0").is_err());
        assert!(parse_size("1T").is_err());
        assert!(parse_size("lots").is_err());
    }
}
