//! The options of `motorgear serve`, with their safe defaults.

use std::net::SocketAddr;
use std::path::PathBuf;

use crate::store::Durability;

/// What a `serve` process does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Role {
    /// The API and the workers.
    All,
    /// The API only: it enqueues, other processes run the jobs.
    Api,
    /// The workers only, with /healthz, /readyz and /metrics.
    Worker,
}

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
    /// The database: `sqlite://PATH` (default: `motorgear.db` in the data directory; one
    /// host) or `postgres://USER@HOST:PORT/DB` (several API and worker processes, on any
    /// hosts, share it; see docs/service.md).
    #[arg(long, env = "MOTORGEAR_DATABASE_URL", value_name = "URL")]
    pub database_url: Option<String>,
    /// What this process does: `all` (the API and the workers), `api` (serves the API and
    /// enqueues; runs no job) or `worker` (claims and runs jobs; serves only /healthz,
    /// /readyz and /metrics).
    #[arg(long, value_enum, default_value_t = Role::All)]
    pub role: Role,
    /// Concurrent jobs (default: the number of cores; 0 = API only, jobs wait for another
    /// process on the same database).
    #[arg(long, value_name = "N")]
    pub workers: Option<usize>,
    /// Most workers that may run simulations and campaigns (the long lane) at once, so that
    /// analyses always find one (default: workers − 1, at least 1).
    #[arg(long, value_name = "N")]
    pub long_workers: Option<usize>,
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
    /// Longest one attempt at a job may compute (s): then it is stopped and the job fails
    /// ("timed out"), so no job can run forever.
    #[arg(long, default_value_t = 3600.0, value_name = "SECONDS")]
    pub job_timeout_seconds: f64,
    /// Most open connections; beyond it a new connection is answered 503 and closed.
    #[arg(long, default_value_t = 1024, value_name = "N")]
    pub max_connections: usize,
    /// Longest wait for a request's headers, also the idle limit of a kept-alive
    /// connection (s).
    #[arg(long, default_value_t = 20.0, value_name = "SECONDS")]
    pub header_timeout_seconds: f64,
    /// Longest a read or a write on a connection may make no progress (s).
    #[arg(long, default_value_t = 60.0, value_name = "SECONDS")]
    pub idle_timeout_seconds: f64,
    /// Time a request body has before --min-upload-rate applies (s).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub body_timeout_seconds: f64,
    /// Average rate a request body must keep after --body-timeout-seconds (bytes per
    /// second; K, M or G suffixes); slower bodies get 408.
    #[arg(long, default_value = "16K", value_parser = parse_size, value_name = "BYTES_PER_S")]
    pub min_upload_rate: u64,
    /// Most queued jobs in all; beyond it submissions get 503 with Retry-After.
    #[arg(long, default_value_t = 10_000, value_name = "N")]
    pub max_queued_jobs: i64,
    /// Most queued jobs of one asset; beyond it its submissions get 429 with Retry-After.
    #[arg(long, default_value_t = 1_000, value_name = "N")]
    pub max_queued_per_asset: i64,
    /// Free space the data directory's disk must keep: uploads that would leave less are
    /// refused with 507 (bytes; K, M or G suffixes).
    #[arg(long, default_value = "1G", value_parser = parse_size, value_name = "SIZE")]
    pub min_free_space: u64,
    /// Days the upload of a record whose analysis failed or was cancelled is kept.
    #[arg(long, default_value_t = 7.0, value_name = "DAYS")]
    pub failed_upload_retention_days: f64,
    /// Days a finished job without a record (a deleted record's, an unattached simulation or
    /// campaign, a test job) is kept with its result.
    #[arg(long, default_value_t = 30.0, value_name = "DAYS")]
    pub finished_job_retention_days: f64,
    /// IRatio (%) of FM4 or M6A at or above which an asset's status is `warning`.
    #[arg(long, default_value_t = 100.0, value_name = "PERCENT")]
    pub iratio_warning_percent: f64,
    /// IRatio (%) of FM4 or M6A at or above which an asset's status is `alarm`.
    #[arg(long, default_value_t = 300.0, value_name = "PERCENT")]
    pub iratio_alarm_percent: f64,
    /// Most assets whose latest indicators `/metrics` exports (in name order; the count of
    /// the others is `motorgear_indicator_assets_omitted`), bounding its series to
    /// assets × channels × indicators.
    #[arg(long, default_value_t = 1000, value_name = "N")]
    pub metrics_max_assets: usize,
    /// An origin (`https://grafana.example.com`) whose pages may call the API from a
    /// browser (CORS); repeatable. None by default: only the built-in dashboard.
    #[arg(long = "cors-origin", value_name = "ORIGIN", value_parser = parse_origin)]
    pub cors_origins: Vec<axum::http::HeaderValue>,
    /// Interval of the data directory's upkeep: the retention rule and the orphan sweep (s).
    #[arg(long, default_value_t = 600.0, value_name = "SECONDS")]
    pub sweep_interval_seconds: f64,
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

/// Parses a CORS origin: `scheme://host[:port]`, no path.
pub fn parse_origin(s: &str) -> Result<axum::http::HeaderValue, String> {
    let rest = s
        .strip_prefix("https://")
        .or_else(|| s.strip_prefix("http://"))
        .ok_or_else(|| format!("origin {s:?} must start with http:// or https://"))?;
    let ok = !rest.is_empty()
        && rest
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b':' | b'[' | b']'));
    if !ok {
        return Err(format!(
            "origin {s:?} must be scheme://host[:port] with no path, as a browser sends it"
        ));
    }
    axum::http::HeaderValue::from_str(s).map_err(|e| format!("origin {s:?}: {e}"))
}

/// A duration option: positive, finite, at most a year.
pub fn seconds(name: &str, v: f64) -> Result<std::time::Duration, String> {
    if v.is_finite() && v > 0.0 && v <= 366.0 * 86400.0 {
        Ok(std::time::Duration::from_secs_f64(v))
    } else {
        Err(format!(
            "--{name} must be a positive number of seconds up to a year, got {v}"
        ))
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

    #[test]
    fn origins() {
        assert!(parse_origin("https://grafana.example.com").is_ok());
        assert!(parse_origin("http://127.0.0.1:3000").is_ok());
        for bad in [
            "grafana.example.com",
            "https://x/path",
            "https://",
            "ftp://x",
            "https://a b",
        ] {
            assert!(parse_origin(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn durations() {
        assert!(seconds("x", 1.5).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e12] {
            assert!(seconds("x", bad).is_err(), "{bad}");
        }
    }
}
