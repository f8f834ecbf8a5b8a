//! `motorgear serve`: the HTTP service with its store (embedded SQLite, or PostgreSQL shared
//! by several processes) and workers, or one of the two (`--role`).

mod args;
mod fd_limit;
mod http;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::{watch, Notify};

use crate::api;
use crate::api::slow_body::BodyRate;
use crate::api::state::{Admission, AppShared, AppState};
use crate::api::thresholds::Thresholds;
use crate::api::tokens::Tokens;
use crate::data_dir::retention::Retention;
use crate::data_dir::{self, DataDir};
use crate::metrics::Metrics;
use crate::queue::{spawn_maintenance, spawn_workers, WorkerConfig};
use crate::store::{DatabaseUrl, Store};

use args::seconds;
pub use args::{parse_size, Role, ServeArgs};
pub use http::ConnectionLimits;

/// The checked settings of a run.
struct Settings {
    workers: usize,
    long_workers: usize,
    lease: Duration,
    heartbeat: Duration,
    shutdown_grace: Duration,
    job_timeout: Duration,
    connections: ConnectionLimits,
    body_rate: BodyRate,
    retention: Retention,
    sweep_interval: Duration,
}

fn days(name: &str, v: f64) -> Result<Duration, String> {
    seconds(name, v * 86400.0)
        .map_err(|_| format!("--{name} must be a positive number of days, up to 366, got {v}"))
}

fn settings(args: &ServeArgs) -> Result<Settings, String> {
    let lease = seconds("lease-seconds", args.lease_seconds)?;
    let heartbeat = seconds("heartbeat-seconds", args.heartbeat_seconds)?;
    if heartbeat >= lease {
        return Err("the heartbeat interval must be shorter than the lease".into());
    }
    let workers = match (args.role, args.workers) {
        (Role::Api, Some(n)) if n > 0 => {
            return Err(format!(
                "--role api runs no jobs: drop --workers {n}, or use --role all or worker"
            ))
        }
        (Role::Api, _) => 0,
        (Role::Worker, Some(0)) => {
            return Err("--role worker with --workers 0 would do nothing".into())
        }
        (_, Some(n)) => n,
        (_, None) => std::thread::available_parallelism().map_or(2, |n| n.get()),
    };
    if workers > 1024 {
        return Err(format!("--workers {workers}: at most 1024"));
    }
    let long_workers = args
        .long_workers
        .unwrap_or(workers.saturating_sub(1))
        .clamp(1, workers.max(1));
    let shutdown_grace = Duration::from_secs_f64(args.shutdown_grace_seconds.clamp(0.0, 86400.0));
    let fd = fd_limit::raise();
    Ok(Settings {
        workers,
        long_workers,
        lease,
        heartbeat,
        shutdown_grace,
        job_timeout: seconds("job-timeout-seconds", args.job_timeout_seconds)?,
        connections: ConnectionLimits {
            header_timeout: seconds("header-timeout-seconds", args.header_timeout_seconds)?,
            idle_timeout: seconds("idle-timeout-seconds", args.idle_timeout_seconds)?,
            max_connections: fd_limit::connection_cap(args.max_connections, fd),
            shutdown_grace: shutdown_grace.max(Duration::from_secs(1)),
        },
        body_rate: BodyRate {
            grace: seconds("body-timeout-seconds", args.body_timeout_seconds)?,
            min_bytes_per_s: args.min_upload_rate,
        },
        retention: Retention {
            failed_uploads: days(
                "failed-upload-retention-days",
                args.failed_upload_retention_days,
            )?,
            finished_jobs: days(
                "finished-job-retention-days",
                args.finished_job_retention_days,
            )?,
        },
        sweep_interval: seconds("sweep-interval-seconds", args.sweep_interval_seconds)?,
    })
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
    let set = settings(&args)?;
    let (w, a) = (args.iratio_warning_percent, args.iratio_alarm_percent);
    if !(w.is_finite() && a.is_finite() && w < a) {
        return Err(format!(
            "--iratio-warning-percent ({w}) must be below --iratio-alarm-percent ({a})"
        ));
    }
    let dir = DataDir::new(&args.data_dir);
    dir.create().map_err(|e| {
        format!(
            "cannot create the data directory {}: {e}",
            args.data_dir.display()
        )
    })?;
    let url: DatabaseUrl = match &args.database_url {
        Some(u) => u
            .parse()
            .map_err(|e| format!("--database-url (or MOTORGEAR_DATABASE_URL): {e}"))?,
        None => DatabaseUrl::Sqlite(dir.database()),
    };
    let store = Store::connect(&url, args.synchronous, (set.workers as u32 + 4).max(8))
        .await
        .map_err(|e| format!("cannot open the database {url}: {e}"))?;
    let notify = Arc::new(Notify::new());
    // Other processes' submissions wake this one's workers (PostgreSQL's LISTEN/NOTIFY).
    store
        .wake_on_new_jobs(notify.clone())
        .await
        .map_err(|e| format!("cannot listen for new jobs on {url}: {e}"))?;
    // Files on one disk: the in-process wake-ups cover every submission, the poll only
    // retries' due times. Otherwise the poll is the fallback of a missed notification.
    let poll = if store.shared_files().is_local() {
        Duration::from_millis(250)
    } else {
        Duration::from_secs(1)
    };
    // Before anything is served: what a crash left behind.
    match data_dir::sweep::sweep(&store, &dir).await {
        Ok(report) => data_dir::sweep::log_report(&report),
        Err(e) => tracing::error!(error = %e, "the start-up sweep of the data directory failed"),
    }
    let metrics = Arc::new(Metrics::default());
    let ready = Arc::new(AtomicBool::new(true));
    let (shutdown_tx, shutdown_rx) = watch::channel(false);
    let cfg = WorkerConfig {
        owner_prefix: format!("{}-{}", std::process::id(), uuid::Uuid::now_v7().simple()),
        lease: set.lease,
        heartbeat: set.heartbeat,
        poll,
        backoff_base: Duration::from_secs(1),
        shutdown_grace: set.shutdown_grace,
        data_dir: args.data_dir.clone(),
        test_jobs: std::env::var("MOTORGEAR_TEST_JOBS").is_ok_and(|v| v == "1"),
        long_workers: set.long_workers,
        job_timeout: set.job_timeout,
    };
    let test_jobs = cfg.test_jobs;
    let worker_handles = spawn_workers(
        set.workers,
        store.clone(),
        cfg,
        notify.clone(),
        metrics.clone(),
        shutdown_rx.clone(),
    )
    .map_err(|e| format!("cannot start the job threads: {e}"))?;
    let maintenance = spawn_maintenance(store.clone(), notify.clone(), shutdown_rx.clone());
    let upkeep = data_dir::spawn_upkeep(
        store.clone(),
        dir.clone(),
        set.retention,
        set.sweep_interval,
        shutdown_rx.clone(),
    );
    let state = AppState::new(AppShared {
        store: store.clone(),
        data: dir,
        notify,
        metrics: metrics.clone(),
        tokens,
        body_limit: args.body_limit,
        body_rate: set.body_rate,
        admission: Admission {
            max_queued: args.max_queued_jobs.max(1),
            max_queued_per_asset: args.max_queued_per_asset.max(1),
            min_free_space: args.min_free_space,
        },
        thresholds: Thresholds {
            warning_percent: args.iratio_warning_percent,
            alarm_percent: args.iratio_alarm_percent,
        },
        test_jobs,
        ready: ready.clone(),
        metrics_max_assets: args.metrics_max_assets,
        cors_origins: args.cors_origins.clone(),
        api_routes: args.role != Role::Worker,
    });
    let app = api::router(state);
    let listener = tokio::net::TcpListener::bind(args.listen)
        .await
        .map_err(|e| format!("cannot listen on {}: {e}", args.listen))?;
    let local = listener.local_addr().map_err(|e| e.to_string())?;
    tracing::info!(
        addr = %local,
        role = ?args.role,
        database = %url,
        workers = set.workers,
        long_workers = set.long_workers,
        max_connections = set.connections.max_connections,
        data_dir = %args.data_dir.display(),
        "motorgear listening"
    );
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
    http::serve(listener, app, set.connections, metrics, signal).await;
    let _ = shutdown_tx.send(true);
    for h in worker_handles {
        let _ = h.await;
    }
    let _ = maintenance.await;
    let _ = upkeep.await;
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
