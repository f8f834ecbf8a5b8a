//! A real `motorgear serve` process for the service tests: started on a free loopback
//! port with its own data directory, killed when dropped.
//!
//! The store is SQLite in the data directory, except in the test binaries whose name ends
//! in `_postgres` (`tests/service_postgres.rs`): they run the same test bodies with each
//! data directory's servers on a PostgreSQL database of their own ([`super::pg`]), made at
//! the first start and dropped when the last server of that directory goes.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex, Weak};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::pg::{psql_at, Database};

const fn ends_with(s: &str, end: &str) -> bool {
    let (s, end) = (s.as_bytes(), end.as_bytes());
    if end.len() > s.len() {
        return false;
    }
    let mut i = 0;
    while i < end.len() {
        if s[s.len() - end.len() + i] != end[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Whether this test binary's servers store on PostgreSQL.
pub const ON_POSTGRES: bool = ends_with(env!("CARGO_CRATE_NAME"), "_postgres");

/// The PostgreSQL database of a data directory, shared by its servers.
fn database_of(data: &Path) -> Arc<Database> {
    static DATABASES: Mutex<Option<HashMap<PathBuf, Weak<Database>>>> = Mutex::new(None);
    let mut all = DATABASES.lock().unwrap();
    let all = all.get_or_insert_with(HashMap::new);
    if let Some(db) = all.get(data).and_then(Weak::upgrade) {
        return db;
    }
    let db = Arc::new(Database::create());
    all.insert(data.to_path_buf(), Arc::downgrade(&db));
    db
}

pub struct Server {
    pub child: Child,
    pub base: String,
    pub data: PathBuf,
    /// The database, on PostgreSQL (after `child` in drop order: the server goes first).
    pub database: Option<Arc<Database>>,
}

impl Server {
    pub fn start(data: &Path, args: &[&str], env: &[(&str, &str)]) -> Server {
        Self::start_logging(data, args, env, None)
    }

    /// As [`Server::start`], the server's log (stderr) going to `log` when given.
    pub fn start_logging(
        data: &Path,
        args: &[&str],
        env: &[(&str, &str)],
        log: Option<&Path>,
    ) -> Server {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_motorgear"));
        cmd.arg("serve")
            .arg("--listen")
            .arg("127.0.0.1:0")
            .arg("--data-dir")
            .arg(data)
            .args(args)
            .env("MOTORGEAR_TEST_JOBS", "1")
            .env_remove("MOTORGEAR_TOKENS")
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(match log {
                Some(p) => Stdio::from(std::fs::File::create(p).expect("log file")),
                None => Stdio::inherit(),
            });
        for (k, v) in env {
            cmd.env(k, v);
        }
        let database = ON_POSTGRES.then(|| database_of(data));
        if let Some(db) = &database {
            cmd.arg("--database-url").arg(db.url());
        }
        let mut child = cmd.spawn().expect("start the server");
        let stdout = child.stdout.take().expect("stdout");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("read the address");
        let base = line
            .trim()
            .strip_prefix("listening on ")
            .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
            .to_string();
        Server {
            child,
            base,
            data: data.to_path_buf(),
            database,
        }
    }

    /// The uploaded files the store keeps: in the data directory on SQLite, in the
    /// database's shared files on PostgreSQL.
    pub fn stored_uploads(&self) -> usize {
        match &self.database {
            None => std::fs::read_dir(self.data.join("uploads")).map_or(0, |d| d.count()),
            Some(db) => psql_at(
                &db.url(),
                "SELECT count(*) FROM shared_files WHERE key LIKE 'uploads/%'",
            )
            .parse()
            .unwrap(),
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub fn kill9(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    pub fn terminate(&mut self) -> std::process::ExitStatus {
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.child.id().to_string())
            .status();
        self.child.wait().expect("wait")
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn client() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

pub async fn get_json(c: &reqwest::Client, url: &str) -> Value {
    let r = c.get(url).send().await.unwrap();
    assert!(r.status().is_success(), "GET {url}: {}", r.status());
    r.json().await.unwrap()
}

pub async fn wait_job(c: &reqwest::Client, s: &Server, id: &str, states: &[&str]) -> Value {
    let start = Instant::now();
    loop {
        let j = get_json(c, &s.url(&format!("/v1/jobs/{id}"))).await;
        if states.contains(&j["state"].as_str().unwrap()) {
            return j;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "job {id} stuck in {}",
            j["state"]
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

pub async fn upload(
    c: &reqwest::Client,
    s: &Server,
    asset: &str,
    query: &str,
    body: Vec<u8>,
) -> reqwest::Response {
    c.post(s.url(&format!("/v1/assets/{asset}/records?{query}")))
        .header("content-type", "text/csv")
        .body(body)
        .send()
        .await
        .unwrap()
}

pub fn data(name: &str) -> Vec<u8> {
    std::fs::read(super::data(name)).unwrap()
}

/// Submits a test-only job and returns its id.
pub async fn test_job(c: &reqwest::Client, s: &Server, body: Value) -> String {
    let r = c
        .post(s.url("/v1/test-jobs"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

pub async fn problem(r: reqwest::Response, status: u16) -> Value {
    assert_eq!(r.status().as_u16(), status);
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    r.json().await.unwrap()
}
