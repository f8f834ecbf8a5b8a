//! Fresh PostgreSQL databases for the service tests, on the server every machine of this
//! project runs (127.0.0.1:5432, trust authentication, user `postgres`; another admin URL
//! in `MOTORGEAR_TEST_PG_ADMIN_URL`), made and dropped with `psql`.
//!
//! A database is named `motorgear_s_{pid}_{n}` after the test process, so the first use in
//! a process drops those that processes no longer running left (a test binary killed before
//! its guards ran).

use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Once;

/// The admin connection (a database that exists).
pub fn admin_url() -> String {
    std::env::var("MOTORGEAR_TEST_PG_ADMIN_URL")
        .unwrap_or_else(|_| "postgres://postgres@127.0.0.1:5432/test".into())
}

/// The URL of database `name` on the admin connection's server.
pub fn url_of(name: &str) -> String {
    let admin = admin_url();
    let base = admin.rsplit_once('/').map_or(admin.as_str(), |(b, _)| b);
    format!("{base}/{name}")
}

/// Runs one statement on the admin connection; its output (tuples only).
pub fn psql(sql: &str) -> String {
    psql_at(&admin_url(), sql)
}

/// Runs one statement on the database of `url`; its output (tuples only, trimmed).
pub fn psql_at(url: &str, sql: &str) -> String {
    let out = Command::new("psql")
        .arg(url)
        .args(["-v", "ON_ERROR_STOP=1", "-X", "-q", "-A", "-t", "-c", sql])
        .output()
        .expect("run psql (PostgreSQL's client) for the PostgreSQL tests");
    assert!(
        out.status.success(),
        "psql {sql:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

fn drop_stale() {
    let names = psql("SELECT datname FROM pg_database WHERE datname LIKE 'motorgear\\_s\\_%'");
    for name in names.lines().map(str::trim).filter(|n| !n.is_empty()) {
        let pid = name.split('_').nth(2).and_then(|p| p.parse::<u32>().ok());
        let alive = pid.is_some_and(|p| std::path::Path::new(&format!("/proc/{p}")).exists());
        if !alive {
            psql(&format!("DROP DATABASE IF EXISTS \"{name}\" WITH (FORCE)"));
        }
    }
}

/// A database of its own, dropped with this value.
pub struct Database {
    pub name: String,
}

impl Database {
    pub fn create() -> Database {
        static STALE: Once = Once::new();
        static N: AtomicUsize = AtomicUsize::new(0);
        STALE.call_once(drop_stale);
        let name = format!(
            "motorgear_s_{}_{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        );
        psql(&format!("CREATE DATABASE \"{name}\""));
        Database { name }
    }

    pub fn url(&self) -> String {
        url_of(&self.name)
    }
}

impl Drop for Database {
    fn drop(&mut self) {
        let _ = Command::new("psql")
            .arg(admin_url())
            .args(["-X", "-q", "-c"])
            .arg(format!(
                "DROP DATABASE IF EXISTS \"{}\" WITH (FORCE)",
                self.name
            ))
            .output();
    }
}
