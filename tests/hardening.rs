//! The service under hostile or unlucky conditions: poison records, results that
//! cannot be stored, slow clients, oversize multipart parts, deletes during analysis,
//! `kill -9` leftovers, full queues and disks, long jobs that would starve analyses. Each
//! test runs a real `motorgear serve` process on loopback with its own data directory.

mod common;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use common::server::*;

/// True (and says so on stderr) in `hardening_postgres`, for a test about SQLite's file or
/// the data directory's local layout, which the PostgreSQL deployment does not have.
fn sqlite_only(why: &str) -> bool {
    if ON_POSTGRES {
        eprintln!("SQLite only: {why}");
    }
    ON_POSTGRES
}

const Q: &str = "signal=a1&period_samples=2151";

/// The healthy real record with `cell` in column a1 of the given 0-based data rows.
fn poisoned(rows: &[(usize, &str)]) -> Vec<u8> {
    let text = String::from_utf8(data("gfd_healthy_30hz_load0.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (row, cell) in rows {
        let line = &mut lines[row + 1];
        let rest = line.split_once(',').map_or("", |(_, r)| r).to_string();
        *line = format!("{cell},{rest}");
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out.into_bytes()
}

async fn upload_ok(c: &reqwest::Client, s: &Server, asset: &str, q: &str, body: Vec<u8>) -> Value {
    let r = upload(c, s, asset, q, body).await;
    assert_eq!(r.status(), 202);
    r.json().await.unwrap()
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            if e.path().is_dir() {
                out.extend(files_under(&e.path()));
            } else {
                out.push(e.path());
            }
        }
    }
    out
}

/// Waits (at most a minute) until `f` holds.
async fn eventually(what: &str, mut f: impl AsyncFnMut() -> bool) {
    let start = Instant::now();
    while !f().await {
        assert!(start.elapsed() < Duration::from_secs(60), "never: {what}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn overflowing_cells_fail_their_job_once_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    // One 1e308 cell with the period fixed (the reported case), then ±1e308 on two rows
    // with the default tolerance.
    let one = upload_ok(
        &c,
        &s,
        "rig",
        "signal=a1&fs=64500&period_samples=2151&period_tolerance=0",
        poisoned(&[(1000, "1e308")]),
    )
    .await;
    let two = upload_ok(
        &c,
        &s,
        "rig",
        Q,
        poisoned(&[(1000, "1e308"), (1500, "-1e308")]),
    )
    .await;
    for (job, line) in [(&one, 1002), (&two, 1002)] {
        let j = wait_job(
            &c,
            &s,
            job["id"].as_str().unwrap(),
            &["succeeded", "failed"],
        )
        .await;
        assert_eq!(j["state"], "failed", "{j}");
        assert_eq!(j["attempts"], 1, "{j}");
        let detail = j["error"]["detail"].as_str().unwrap();
        assert!(
            detail.contains(&format!("line {line}")) && detail.contains("\"a1\""),
            "{detail}"
        );
        assert!(
            detail.contains("1e308") && detail.contains("1e30"),
            "{detail}"
        );
    }
    // A cell at the bound is a measurement: its analysis is finite and succeeds.
    let edge = upload_ok(
        &c,
        &s,
        "rig",
        "signal=a1&fs=64500&period_samples=2151&period_tolerance=0",
        poisoned(&[(1000, "1e30")]),
    )
    .await;
    let j = wait_job(
        &c,
        &s,
        edge["id"].as_str().unwrap(),
        &["succeeded", "failed"],
    )
    .await;
    assert_eq!(j["state"], "succeeded", "{j}");
    let res = get_json(
        &c,
        &s.url(&format!("/v1/jobs/{}/result", j["id"].as_str().unwrap())),
    )
    .await;
    assert!(res["records"][0]["indicators"]["kurtosis"]
        .as_f64()
        .unwrap()
        .is_finite());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_non_finite_result_fails_its_job_once_with_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0, "non_finite": true}, "max_attempts": 3}),
    )
    .await;
    let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "failed");
    assert_eq!(j["attempts"], 1);
    assert_eq!(j["error"]["kind"], "non-finite");
    assert!(
        j["error"]["detail"]
            .as_str()
            .unwrap()
            .contains("ratio is NaN"),
        "{j}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_outcome_that_cannot_be_stored_counts_as_an_attempt() {
    if sqlite_only("the failing write is a trigger put into the SQLite file") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    // Every result insert is refused from now on (as a full disk or a corrupt index would).
    let url = format!("sqlite://{}", dir.path().join("motorgear.db").display());
    let db = sqlx::SqlitePool::connect(&url).await.unwrap();
    sqlx::query("CREATE TRIGGER refuse BEFORE INSERT ON job_results BEGIN SELECT RAISE(ABORT, 'injected failure'); END")
        .execute(&db)
        .await
        .unwrap();
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0}, "max_attempts": 2}),
    )
    .await;
    let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "failed", "{j}");
    assert_eq!(j["attempts"], 2, "{j}");
    let detail = j["error"]["detail"].as_str().unwrap();
    assert!(
        detail.contains("storing the result failed") && detail.contains("injected failure"),
        "{detail}"
    );
    // It stays failed: no attempt beyond max_attempts.
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let j = get_json(&c, &s.url(&format!("/v1/jobs/{id}"))).await;
    assert_eq!(
        (j["state"].as_str(), j["attempts"].as_i64()),
        (Some("failed"), Some(2))
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_that_computes_too_long_is_stopped_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "1", "--job-timeout-seconds", "0.5"],
        &[],
    );
    let c = client();
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 60}}),
    )
    .await;
    let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "failed");
    assert_eq!(j["attempts"], 1);
    assert_eq!(j["error"]["kind"], "timeout");
    assert!(j["error"]["detail"]
        .as_str()
        .unwrap()
        .contains("--job-timeout-seconds"));
}

/// A raw connection that sent `head` and waits for the server to end it; returns what the
/// server sent before closing.
async fn until_closed(stream: &mut TcpStream) -> Vec<u8> {
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    let read = async {
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => got.extend_from_slice(&buf[..n]),
            }
        }
    };
    tokio::time::timeout(Duration::from_secs(60), read)
        .await
        .expect("the server closes the connection");
    got
}

fn address(s: &Server) -> String {
    s.base.trim_start_matches("http://").to_string()
}

fn open_descriptors(s: &Server) -> usize {
    std::fs::read_dir(format!("/proc/{}/fd", s.child.id()))
        .map(|d| d.count())
        .unwrap_or(0)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_clients_are_cut_off_and_the_server_keeps_answering() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "1",
            "--max-connections",
            "64",
            "--header-timeout-seconds",
            "2",
            "--body-timeout-seconds",
            "1",
            "--min-upload-rate",
            "1K",
        ],
        &[],
    );
    let c = client();
    let addr = address(&s);
    let baseline = open_descriptors(&s);

    // Sockets that never finish their headers are closed after the header timeout.
    let mut idle = Vec::new();
    for _ in 0..40 {
        let mut t = TcpStream::connect(&addr).await.unwrap();
        t.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
            .await
            .unwrap();
        idle.push(t);
    }
    eventually("the server holds the 40 sockets", async || {
        open_descriptors(&s) >= baseline + 40
    })
    .await;
    for t in &mut idle {
        assert!(until_closed(t).await.is_empty());
    }
    eventually("the server's descriptors are back", async || {
        open_descriptors(&s) <= baseline + 2
    })
    .await;

    // Over the cap, a connection is answered 503 at once and the process stays reachable.
    let mut held = Vec::new();
    for _ in 0..64 {
        let mut t = TcpStream::connect(&addr).await.unwrap();
        t.write_all(b"GET /healthz HTTP/1.1\r\n").await.unwrap();
        held.push(t);
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let mut extra = TcpStream::connect(&addr).await.unwrap();
    extra
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .unwrap();
    let answer = String::from_utf8(until_closed(&mut extra).await).unwrap();
    assert!(answer.starts_with("HTTP/1.1 503"), "{answer}");
    assert!(answer.contains("retry-after: 1") && answer.contains("--max-connections"));
    drop(held);
    eventually("healthz answers again", async || {
        c.get(s.url("/healthz"))
            .send()
            .await
            .is_ok_and(|r| r.status() == 200)
    })
    .await;

    // A trickled upload gets 408 and leaves no file behind.
    let mut t = TcpStream::connect(&addr).await.unwrap();
    let head = format!(
        "POST /v1/assets/rig/records?{Q} HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\nContent-Length: 10000000\r\n\r\na1\n"
    );
    t.write_all(head.as_bytes()).await.unwrap();
    let (mut rd, mut wr) = t.into_split();
    let trickle = tokio::spawn(async move {
        for _ in 0..200 {
            if wr.write_all(b"0.5\n").await.is_err() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    });
    let mut got = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(30), rd.read_to_end(&mut got)).await;
    trickle.abort();
    let answer = String::from_utf8_lossy(&got);
    assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    assert!(answer.contains("application/problem+json") && answer.contains("--min-upload-rate"));
    eventually("the partial upload is removed", async || {
        files_under(&dir.path().join("uploads")).is_empty()
    })
    .await;
    let assets = get_json(&c, &s.url("/v1/assets")).await;
    assert_eq!(assets["assets"].as_array().unwrap().len(), 0);
}

/// Peak resident memory of the server (kB).
fn peak_rss_kb(s: &Server) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{}/status", s.child.id())).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

/// Sends a multipart body made of `head` followed by `filler` bytes of `x`, reading the
/// answer meanwhile; returns the answer.
async fn send_multipart(addr: &str, head: &[u8], filler: usize) -> String {
    let t = TcpStream::connect(addr).await.unwrap();
    let (mut rd, mut wr) = t.into_split();
    let request = format!(
        "POST /v1/assets/rig/records HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=BOUNDARY\r\nContent-Length: {}\r\n\r\n",
        head.len() + filler
    );
    let head = head.to_vec();
    let writer = tokio::spawn(async move {
        wr.write_all(request.as_bytes()).await?;
        wr.write_all(&head).await?;
        let chunk = vec![b'x'; 1 << 20];
        let mut left = filler;
        while left > 0 {
            let n = left.min(chunk.len());
            wr.write_all(&chunk[..n]).await?;
            left -= n;
        }
        // Keep the write half open (a closed one ends the request) until aborted.
        std::future::pending::<()>().await;
        Ok::<_, std::io::Error>(())
    });
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        match tokio::time::timeout(Duration::from_secs(60), rd.read(&mut buf)).await {
            Ok(Ok(0)) | Ok(Err(_)) | Err(_) => break,
            Ok(Ok(n)) => got.extend_from_slice(&buf[..n]),
        }
    }
    writer.abort();
    String::from_utf8_lossy(&got).into_owned()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn multipart_text_parts_are_bounded_whatever_the_body_limit() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1", "--body-limit", "1G"], &[]);
    let addr = address(&s);
    let before = peak_rss_kb(&s);
    let part = |name: &str| {
        format!("--BOUNDARY\r\nContent-Disposition: form-data; name=\"{name}\"\r\n\r\n")
            .into_bytes()
    };
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (part("label"), "is longer than its limit of 1024 bytes"),
        (part("options"), "is longer than its limit of 65536 bytes"),
        (part("bogus"), "unknown multipart part"),
        (
            b"--BOUNDARY\r\nContent-Disposition: form-data; name=\"file\"\r\nX-Endless: ".to_vec(),
            "part header longer than 65536 bytes",
        ),
    ];
    for (head, expected) in cases {
        let answer = send_multipart(&addr, &head, 128 << 20).await;
        assert!(answer.starts_with("HTTP/1.1 400"), "{answer}");
        assert!(answer.contains(expected), "{expected}: {answer}");
    }
    // Four parallel 128 MB option parts.
    let heads: Vec<_> = (0..4).map(|_| part("options")).collect();
    let answers =
        futures_util::future::join_all(heads.iter().map(|h| send_multipart(&addr, h, 128 << 20)))
            .await;
    assert!(answers.iter().all(|a| a.starts_with("HTTP/1.1 400")));
    let grown_mb = (peak_rss_kb(&s).saturating_sub(before)) / 1024;
    assert!(grown_mb < 32, "the server grew by {grown_mb} MB");
    // A part given twice.
    let mut twice = part("label");
    twice.extend_from_slice(b"a\r\n");
    twice.extend_from_slice(&part("label"));
    twice.extend_from_slice(b"b\r\n--BOUNDARY--\r\n");
    let answer = send_multipart(&addr, &twice, 0).await;
    assert!(
        answer.contains("is given twice") && answer.contains("\"field\":\"label\""),
        "{answer}"
    );
}

async fn wait_state(c: &reqwest::Client, s: &Server, id: &str, state: &str) {
    eventually(&format!("job {id} {state}"), async || {
        get_json(c, &s.url(&format!("/v1/jobs/{id}"))).await["state"] == state
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deleting_a_record_during_its_analysis_cancels_it_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    // A heartbeat slower than the job: the cancel is found when the result is written.
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "1",
            "--heartbeat-seconds",
            "20",
            "--lease-seconds",
            "60",
        ],
        &[],
    );
    let c = client();
    let r = c
        .post(s.url("/v1/simulations"))
        .json(&json!({"preset": "g0", "set": {"duration_s": 4.0, "settle_s": 0.1}, "asset": "sim"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let sub: Value = r.json().await.unwrap();
    let (job, record) = (
        sub["id"].as_str().unwrap(),
        sub["record_id"].as_str().unwrap(),
    );
    wait_state(&c, &s, job, "running").await;
    let r = c
        .delete(s.url(&format!("/v1/assets/sim/records/{record}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let j = wait_job(&c, &s, job, &["succeeded", "failed", "cancelled"]).await;
    assert_eq!(j["state"], "cancelled", "{j}");
    // The cancelled state is committed first and the attempt's files are removed right
    // after it (removing them before would lose them had the result been stored): they
    // may still be going when the state is seen.
    eventually("the cancelled attempt's files removed", async || {
        ["spectra", "simulations", "uploads"]
            .iter()
            .all(|d| files_under(&dir.path().join(d)).is_empty())
    })
    .await;
    let r = c
        .get(s.url(&format!("/v1/jobs/{job}/result")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 409);

    // A deleted record's finished analysis keeps its job, not its result.
    let done = upload_ok(&c, &s, "rig", Q, data("gfd_healthy_30hz_load0.csv")).await;
    let done_job = done["id"].as_str().unwrap();
    wait_state(&c, &s, done_job, "succeeded").await;
    let rid = done["record_id"].as_str().unwrap();
    let r = c
        .delete(s.url(&format!("/v1/assets/rig/records/{rid}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let r = c
        .get(s.url(&format!("/v1/jobs/{done_job}/result")))
        .send()
        .await
        .unwrap();
    problem(r, 410).await;

    // A queued analysis of a deleted record is cancelled before it runs.
    let hold = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 1}}),
    )
    .await;
    let queued = upload_ok(&c, &s, "rig", Q, data("gfd_healthy_30hz_load0.csv")).await;
    let rid = queued["record_id"].as_str().unwrap();
    let r = c
        .delete(s.url(&format!("/v1/assets/rig/records/{rid}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    wait_state(&c, &s, queued["id"].as_str().unwrap(), "cancelled").await;
    wait_state(&c, &s, &hold, "succeeded").await;
    assert!(files_under(&dir.path().join("uploads")).is_empty());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kill_9_leftovers_are_swept_at_start_up_and_live_files_kept() {
    if sqlite_only("it checks the files of a data directory that holds the uploads (on PostgreSQL they live in the database: tests/postgres_fleet.rs)") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    let kept = upload_ok(&c, &s, "rig", Q, data("gfd_healthy_30hz_load0.csv")).await;
    wait_job(&c, &s, kept["id"].as_str().unwrap(), &["succeeded"]).await;
    // An upload in flight when the server dies.
    let mut t = TcpStream::connect(address(&s)).await.unwrap();
    let head = format!(
        "POST /v1/assets/rig/records?{Q} HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\nContent-Length: 100000000\r\n\r\na1\n"
    );
    t.write_all(head.as_bytes()).await.unwrap();
    t.write_all(&vec![b'1'; 4 << 20]).await.unwrap();
    let uploads = dir.path().join("uploads");
    eventually("a .part file exists", async || {
        files_under(&uploads)
            .iter()
            .any(|p| p.extension().is_some_and(|e| e == "part"))
    })
    .await;
    s.kill9();
    drop(t);
    // Files a crash could leave, and one motorgear never writes.
    let ghost = "01a27f67-9ced-7354-976f-7ec6a00cbc30";
    let plant = |rel: &str| {
        let p = dir.path().join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::File::create(&p).unwrap().write_all(b"x").unwrap();
        p
    };
    let orphans = [
        plant(&format!("uploads/{ghost}.csv")),
        plant(&format!("spectra/{ghost}-a1-0.json")),
        plant(&format!("simulations/{ghost}.csv")),
        plant(&format!("campaigns/{ghost}/series.csv")),
    ];
    let notes = plant("uploads/notes.txt");
    let top = plant("README.txt");
    let before: Vec<_> = files_under(dir.path())
        .into_iter()
        .filter(|p| !p.to_string_lossy().contains("motorgear.db"))
        .collect();
    let log = tempfile::NamedTempFile::new().unwrap();
    let s = Server::start_logging(dir.path(), &["--workers", "1"], &[], Some(log.path()));
    for o in &orphans {
        assert!(!o.exists(), "{} survived", o.display());
    }
    assert!(!dir.path().join(format!("campaigns/{ghost}")).exists());
    assert!(notes.exists() && top.exists());
    assert!(!files_under(&uploads)
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "part")));
    // The analysed record keeps its upload and spectra.
    let rid = kept["record_id"].as_str().unwrap();
    assert!(uploads.join(format!("{rid}.csv")).exists());
    let r = c
        .get(s.url(&format!("/v1/assets/rig/records/{rid}/spectra")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let after = files_under(dir.path())
        .into_iter()
        .filter(|p| !p.to_string_lossy().contains("motorgear.db"))
        .count();
    assert_eq!(after, before.len() - orphans.len() - 1, "{before:?}");
    // The log says what went and what was left alone.
    let text = std::fs::read_to_string(log.path()).unwrap();
    assert!(
        text.contains("removed files of the data directory that no row references")
            && text.contains("files=5")
            && text.contains(ghost),
        "{text}"
    );
    assert!(
        text.contains("notes.txt") && text.contains("README.txt"),
        "{text}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn failed_records_lose_their_upload_after_the_retention_period() {
    if sqlite_only("it checks the upload files in the data directory (on PostgreSQL they live in the database, and the store tests check the retention's references)") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "1",
            "--failed-upload-retention-days",
            "0.00001",
            "--finished-job-retention-days",
            "0.00002",
            "--sweep-interval-seconds",
            "0.5",
        ],
        &[],
    );
    let c = client();
    let unattached = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0}}),
    )
    .await;
    let bad = upload_ok(&c, &s, "rig", Q, poisoned(&[(10, "oops")])).await;
    let good = upload_ok(&c, &s, "rig", Q, data("gfd_healthy_30hz_load0.csv")).await;
    wait_job(&c, &s, bad["id"].as_str().unwrap(), &["failed"]).await;
    wait_job(&c, &s, good["id"].as_str().unwrap(), &["succeeded"]).await;
    let (bad_id, good_id) = (
        bad["record_id"].as_str().unwrap(),
        good["record_id"].as_str().unwrap(),
    );
    // The sweep marks the record purged, then removes the file (a crash in between leaves
    // an orphan for the next sweep, never a record pointing at nothing): wait for both.
    let uploads = dir.path().join("uploads");
    eventually("the failed record's upload is removed", async || {
        let r = get_json(&c, &s.url(&format!("/v1/assets/rig/records/{bad_id}"))).await;
        r["upload_purged_at"].is_string() && !uploads.join(format!("{bad_id}.csv")).exists()
    })
    .await;
    assert!(uploads.join(format!("{good_id}.csv")).exists());
    let r = get_json(&c, &s.url(&format!("/v1/assets/rig/records/{good_id}"))).await;
    assert!(r["upload_purged_at"].is_null());
    // A finished job without a record goes after its own retention; those of records stay.
    eventually("the finished test job is deleted", async || {
        c.get(s.url(&format!("/v1/jobs/{unattached}")))
            .send()
            .await
            .is_ok_and(|r| r.status() == 404)
    })
    .await;
    for j in [&bad, &good] {
        get_json(
            &c,
            &s.url(&format!("/v1/jobs/{}", j["id"].as_str().unwrap())),
        )
        .await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn full_queues_and_disks_refuse_new_work_before_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "0",
            "--max-queued-jobs",
            "3",
            "--max-queued-per-asset",
            "2",
        ],
        &[],
    );
    let c = client();
    let small = b"a1\n1\n2\n".to_vec();
    for _ in 0..2 {
        upload_ok(&c, &s, "a", Q, small.clone()).await;
    }
    let r = upload(&c, &s, "a", Q, small.clone()).await;
    assert_eq!(r.headers()["retry-after"], "30");
    let p = problem(r, 429).await;
    assert!(p["detail"]
        .as_str()
        .unwrap()
        .contains("--max-queued-per-asset"));
    upload_ok(&c, &s, "b", Q, small.clone()).await;
    let r = upload(&c, &s, "c", Q, small.clone()).await;
    assert_eq!(r.headers()["retry-after"], "30");
    let p = problem(r, 503).await;
    assert!(p["detail"].as_str().unwrap().contains("--max-queued-jobs"));
    let r = c
        .post(s.url("/v1/simulations"))
        .json(&json!({"preset": "g0"}))
        .send()
        .await
        .unwrap();
    problem(r, 503).await;
    drop(s);

    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "0", "--min-free-space", "8000000000G"],
        &[],
    );
    let p = problem(upload(&c, &s, "a", Q, small).await, 507).await;
    assert!(p["detail"].as_str().unwrap().contains("--min-free-space"));
    assert!(files_under(&dir.path().join("uploads")).is_empty());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn long_jobs_leave_a_worker_to_analyses() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "2", "--long-workers", "1"], &[]);
    let c = client();
    let mut long = Vec::new();
    for _ in 0..3 {
        long.push(
            test_job(
                &c,
                &s,
                json!({"kind": "test-sleep", "input": {"seconds": 0.8}, "lane": "long", "priority": 5}),
            )
            .await,
        );
    }
    let short = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0.05}}),
    )
    .await;
    let short = wait_job(&c, &s, &short, &["succeeded"]).await;
    let mut spans = Vec::new();
    for id in &long {
        let j = wait_job(&c, &s, id, &["succeeded"]).await;
        spans.push((
            j["started_at"].as_str().unwrap().to_string(),
            j["finished_at"].as_str().unwrap().to_string(),
        ));
    }
    spans.sort();
    // One long job at a time: each starts when the one before has slept its 0.8 s (its
    // `finished_at`, written when its outcome is settled, may trail by a little).
    let t = |s: &str| {
        time::OffsetDateTime::parse(s, &time::format_description::well_known::Rfc3339).unwrap()
    };
    for w in spans.windows(2) {
        let gap = t(&w[1].0) - t(&w[0].0);
        assert!(
            gap >= time::Duration::milliseconds(750),
            "long jobs overlapped: {spans:?}"
        );
    }
    // The analysis lane was never blocked behind them.
    assert!(
        t(short["finished_at"].as_str().unwrap()) < t(&spans[1].0),
        "{short} {spans:?}"
    );
    let r = c
        .post(s.url("/v1/test-jobs"))
        .json(&json!({"kind": "test-sleep", "lane": "sideways"}))
        .send()
        .await
        .unwrap();
    problem(r, 422).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn small_holes_are_closed() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "1"],
        &[(
            "MOTORGEAR_TOKENS",
            "write:writer-secret-1,read:reader-secret-2",
        )],
    );
    let c = client();
    // Without a token, nothing is told about routes and methods.
    for (m, path) in [
        ("PUT", "/v1/jobs"),
        ("DELETE", "/v1/assets"),
        ("GET", "/v1/nothing"),
    ] {
        let r = c
            .request(m.parse().unwrap(), s.url(path))
            .send()
            .await
            .unwrap();
        problem(r, 401).await;
    }
    let r = c.get(s.url("/healthz")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let w = |r: reqwest::RequestBuilder| r.bearer_auth("writer-secret-1");
    // An Idempotency-Key with a tab.
    let r = w(c.post(s.url(&format!("/v1/assets/a/records?{Q}"))))
        .header("content-type", "text/csv")
        .header("idempotency-key", "abc\tdef")
        .body("a1\n1\n")
        .send()
        .await
        .unwrap();
    problem(r, 400).await;
    // Counts with no affordable meaning, and kinematics that are not there.
    for (q, field) in [
        ("zp=1000000000", "zp"),
        ("planets=100000", "planets"),
        ("sidebands=100000000", "sidebands"),
        // A gearbox described in part, or asked for what only its kinematics give.
        ("zs=13&zr=62", "zp"),
        ("target=planet", "target"),
        ("period_method=mesh", "period_method"),
        ("period_method=track", "track_order"),
    ] {
        let r = w(c.post(s.url(&format!("/v1/assets/a/records?{Q}&{q}"))))
            .header("content-type", "text/csv")
            .body("a1\n1\n")
            .send()
            .await
            .unwrap();
        let p = problem(r, 422).await;
        assert_eq!(p["field"], field, "{p}");
    }
    let r = w(c.post(s.url("/v1/simulations")))
        .json(&json!({"preset": "g0", "set": {"gear.n_planets": 100000}}))
        .send()
        .await
        .unwrap();
    let p = problem(r, 422).await;
    assert!(p["detail"].as_str().unwrap().contains("n_planets"), "{p}");
    // UTF-16 is refused, not read as UTF-8.
    let r = w(c.post(s.url(&format!("/v1/assets/a/records?{Q}"))))
        .header("content-type", "text/csv; charset=utf-16")
        .body("a1\n1\n")
        .send()
        .await
        .unwrap();
    let p = problem(r, 415).await;
    assert!(p["detail"].as_str().unwrap().contains("utf-16"));
    // A gzip body is taken (a rig's uploader saves bandwidth), other encodings are 415.
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(&data("gfd_healthy_30hz_load0.csv")).unwrap();
    let gz = gz.finish().unwrap();
    let r = w(c.post(s.url(&format!("/v1/assets/a/records?{Q}"))))
        .header("content-type", "text/csv")
        .header("content-encoding", "gzip")
        .body(gz)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let j: Value = r.json().await.unwrap();
    let job = j["id"].as_str().unwrap();
    let done = loop {
        let j: Value = w(c.get(s.url(&format!("/v1/jobs/{job}"))))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if j["state"] != "queued" && j["state"] != "running" {
            break j;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(done["state"], "succeeded", "{done}");
    let r = w(c.post(s.url(&format!("/v1/assets/a/records?{Q}"))))
        .header("content-type", "text/csv")
        .header("content-encoding", "br")
        .body("a1\n1\n")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["accept-encoding"], "gzip, deflate");
    problem(r, 415).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_stops_reading_is_cut_off_after_the_stall_timeout() {
    let dir = tempfile::tempdir().unwrap();
    // The header timeout is long: only the stall timeout can end this connection.
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "0",
            "--idle-timeout-seconds",
            "2",
            "--header-timeout-seconds",
            "300",
        ],
        &[],
    );
    let baseline = open_descriptors(&s);
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    let mut t = socket.connect(address(&s).parse().unwrap()).await.unwrap();
    // Four pipelined requests of 3.7 MB answers each, never read: the server's writes stall.
    let get = "GET /v1/mesh-stiffness?points=100000 HTTP/1.1\r\nHost: x\r\n\r\n";
    t.write_all(get.repeat(4).as_bytes()).await.unwrap();
    eventually("the server holds the connection", async || {
        open_descriptors(&s) > baseline
    })
    .await;
    eventually("the server closes the stalled connection", async || {
        open_descriptors(&s) <= baseline
    })
    .await;
    drop(t);
}
