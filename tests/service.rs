//! The service end to end: a real `motorgear serve` process, a real SQLite file under a
//! temporary data directory, real HTTP on loopback.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use common::server::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn upload_job_result_trend_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "2"], &[]);
    let c = client();
    let q = "signal=a1&period_samples=2151";
    let r = upload(
        &c,
        &s,
        "gearbox-7",
        &format!("{q}&baseline=true&measured_at=2026-01-05T08:00:00Z&label=healthy"),
        data("gfd_healthy_30hz_load0.csv"),
    )
    .await;
    assert_eq!(r.status(), 202);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let first: Value = r.json().await.unwrap();
    assert_eq!(
        location,
        format!("/v1/jobs/{}", first["id"].as_str().unwrap())
    );
    assert_eq!(first["state"], "queued");
    let r = upload(
        &c,
        &s,
        "gearbox-7",
        &format!("{q}&measured_at=2026-02-05T08:00:00Z&label=broken"),
        data("gfd_broken_tooth_30hz_load0.csv"),
    )
    .await;
    assert_eq!(r.status(), 202);
    let second: Value = r.json().await.unwrap();
    let j1 = wait_job(
        &c,
        &s,
        first["id"].as_str().unwrap(),
        &["succeeded", "failed"],
    )
    .await;
    let j2 = wait_job(
        &c,
        &s,
        second["id"].as_str().unwrap(),
        &["succeeded", "failed"],
    )
    .await;
    assert_eq!(j1["state"], "succeeded", "{j1}");
    assert_eq!(j2["state"], "succeeded", "{j2}");
    assert_eq!(j2["progress"]["fraction"], 1.0);

    // The result holds the CLI's record object.
    let res = get_json(
        &c,
        &s.url(&format!(
            "/v1/jobs/{}/result",
            second["id"].as_str().unwrap()
        )),
    )
    .await;
    let rec = &res["records"][0];
    assert_eq!(rec["channel"], "a1");
    assert!((rec["asa"]["period_samples"].as_f64().unwrap() - 2151.0).abs() < 2.0);
    assert_eq!(rec["asa"]["revolutions"], 41);
    for k in motorgear::diagnostics::indicators::INDICATOR_KEYS {
        assert!(rec["indicators"][k].is_number(), "{k}");
    }
    // The same numbers as the CLI gives for the same two files with --baseline 1.
    let cli = common::motorgear(&[
        "analyze",
        &common::data("gfd_healthy_30hz_load0.csv"),
        &common::data("gfd_broken_tooth_30hz_load0.csv"),
        "--signal",
        "a1",
        "--period-samples",
        "2151",
        "--baseline",
        "1",
        "--json",
    ]);
    let cli: Value = serde_json::from_str(&cli.stdout).unwrap();
    let cli_rec = &cli["records"][1];
    for k in ["fm4", "m6a", "kurtosis", "rms"] {
        let (a, b) = (
            rec["indicators"][k].as_f64().unwrap(),
            cli_rec["indicators"][k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9 * a.abs(), "{k}: {a} vs {b}");
    }
    // NA4 and IRatio depend on the history: the job result holds them as of the job's
    // completion (the two jobs ran concurrently), the trend recomputes them from the asset's
    // current history, which matches the CLI's.
    for k in ["m6a", "na4"] {
        let t = get_json(
            &c,
            &s.url(&format!("/v1/assets/gearbox-7/trend?indicator={k}")),
        )
        .await;
        let p = &t["points"][1];
        let (a, b) = (
            p["value"].as_f64().unwrap(),
            cli_rec["indicators"][k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9 * a.abs(), "{k}: {a} vs {b}");
        let (a, b) = (
            p["iratio_percent"].as_f64().unwrap(),
            cli_rec["iratio_percent"][k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-6, "IRatio {k}: {a} vs {b}");
    }

    // The dashboard's trend.
    let t = get_json(&c, &s.url("/v1/assets/gearbox-7/trend?indicator=fm4")).await;
    assert_eq!(t["channel"], "a1");
    assert_eq!(t["baseline"]["count"], 1);
    let pts = t["points"].as_array().unwrap();
    assert_eq!(pts.len(), 2);
    assert_eq!(pts[0]["label"], "healthy");
    assert_eq!(pts[0]["iratio_percent"], 0.0);
    let ir = pts[1]["iratio_percent"].as_f64().unwrap();
    assert!((ir - cli_rec["iratio_percent"]["fm4"].as_f64().unwrap()).abs() < 1e-6);
    assert_eq!(t["na4"].as_array().unwrap().len(), 2);

    // Records, baseline toggling, spectra, deletion.
    let recs = get_json(&c, &s.url("/v1/assets/gearbox-7/records")).await;
    let list = recs["records"].as_array().unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(list[0]["baseline"], true);
    assert_eq!(list[0]["measured_at"], "2026-01-05T08:00:00.000Z");
    assert!(list[1]["indicators"]["fm4"].is_number());
    let broken_id = list[1]["id"].as_str().unwrap().to_string();
    let r = c
        .patch(s.url(&format!("/v1/assets/gearbox-7/records/{broken_id}")))
        .json(&json!({"baseline": true}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let t = get_json(&c, &s.url("/v1/assets/gearbox-7/trend?indicator=m6a")).await;
    assert_eq!(t["baseline"]["count"], 2);
    assert!(t["baseline"]["std"].is_number());
    let r = c
        .patch(s.url(&format!("/v1/assets/gearbox-7/records/{broken_id}")))
        .json(&json!({"baseline": "yes"}))
        .send()
        .await
        .unwrap();
    problem(r, 400).await;
    let spectra = get_json(
        &c,
        &s.url(&format!("/v1/assets/gearbox-7/records/{broken_id}/spectra")),
    )
    .await;
    assert!(spectra["order"]["order"].as_array().unwrap().len() > 100);
    let csv = c
        .get(s.url(&format!(
            "/v1/assets/gearbox-7/records/{broken_id}/spectra?format=csv&spectrum=order"
        )))
        .send()
        .await
        .unwrap();
    assert_eq!(csv.headers()["content-type"], "text/csv");
    let text = csv.text().await.unwrap();
    assert!(text.starts_with("order,amplitude\n0.0,"));
    let r = c
        .get(s.url(&format!(
            "/v1/assets/gearbox-7/records/{broken_id}/spectra?format=csv"
        )))
        .send()
        .await
        .unwrap();
    problem(r, 404).await; // no sample rate, no Hz spectrum
    let assets = get_json(&c, &s.url("/v1/assets")).await;
    assert_eq!(assets["assets"][0]["records"], 2);
    let r = c
        .delete(s.url(&format!("/v1/assets/gearbox-7/records/{broken_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let t = get_json(&c, &s.url("/v1/assets/gearbox-7/trend?indicator=fm4")).await;
    assert_eq!(t["points"].as_array().unwrap().len(), 1);
    let r = c
        .get(s.url("/v1/assets/gearbox-7/trend?indicator=fm5"))
        .send()
        .await
        .unwrap();
    problem(r, 400).await;

    // Jobs listing with filters and a cursor.
    let page = get_json(&c, &s.url("/v1/jobs?limit=1&kind=analyze")).await;
    assert_eq!(page["jobs"].as_array().unwrap().len(), 1);
    let cursor = page["next_cursor"].as_str().unwrap();
    let page2 = get_json(
        &c,
        &s.url(&format!("/v1/jobs?limit=1&kind=analyze&cursor={cursor}")),
    )
    .await;
    assert_ne!(page2["jobs"][0]["id"], page["jobs"][0]["id"]);
    assert!(page2["next_cursor"].is_null());
    let none = get_json(&c, &s.url("/v1/jobs?state=failed")).await;
    assert!(none["jobs"].as_array().unwrap().is_empty());
    let metrics = c
        .get(s.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(metrics.contains("motorgear_jobs{state=\"succeeded\"} 2"));
    assert!(metrics
        .contains("motorgear_http_request_seconds_count{method=\"GET\",route=\"/v1/jobs/{id}\""));
    assert_eq!(c.get(s.url("/readyz")).send().await.unwrap().status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotent_posts_and_key_reuse() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &[], &[]);
    let c = client();
    let body = data("gfd_healthy_30hz_load0.csv");
    let post = |key: &'static str, body: Vec<u8>, q: &'static str| {
        let c = c.clone();
        let url = s.url(&format!("/v1/assets/a/records?{q}"));
        async move {
            c.post(url)
                .header("content-type", "text/csv")
                .header("idempotency-key", key)
                .body(body)
                .send()
                .await
                .unwrap()
        }
    };
    let r1 = post("k-1", body.clone(), "signal=a1&period_samples=2151").await;
    assert_eq!(r1.status(), 202);
    let j1: Value = r1.json().await.unwrap();
    let r2 = post("k-1", body.clone(), "signal=a1&period_samples=2151").await;
    assert_eq!(r2.status(), 202);
    assert_eq!(r2.headers()["idempotent-replayed"], "true");
    let j2: Value = r2.json().await.unwrap();
    assert_eq!(j1["id"], j2["id"]);
    assert_eq!(j1["record_id"], j2["record_id"]);
    let r3 = post("k-1", body.clone(), "signal=a2&period_samples=2151").await;
    problem(r3, 422).await;
    let mut other = body.clone();
    other.extend_from_slice(b"1,2,3,4\n");
    problem(
        post("k-1", other, "signal=a1&period_samples=2151").await,
        422,
    )
    .await;
    wait_job(&c, &s, j1["id"].as_str().unwrap(), &["succeeded"]).await;
    let recs = get_json(&c, &s.url("/v1/assets/a/records")).await;
    assert_eq!(
        recs["records"].as_array().unwrap().len(),
        1,
        "a replay stores nothing new"
    );
    // No stray upload files either.
    assert_eq!(s.stored_uploads(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_gives_problems_and_failed_jobs_say_where() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &[], &[]);
    let c = client();
    let good = data("gfd_healthy_30hz_load0.csv");
    // Options are checked before the body is read (a client that does not send `Expect:
    // 100-continue` may see the connection close while still sending a large body, so these
    // use a small one).
    let small = b"a1\n1\n".to_vec();
    let p = problem(upload(&c, &s, "a", "signal=a1", small.clone()).await, 422).await;
    assert!(
        p["detail"].as_str().unwrap().contains("no shaft reference"),
        "{p}"
    );
    assert_eq!(p["field"], "encoder");
    let p = problem(
        upload(
            &c,
            &s,
            "a",
            "signal=a1&period_samples=2151&samples_per_rev=1000",
            small.clone(),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(p["field"], "samples_per_rev");
    let p = problem(
        upload(&c, &s, "a", "signal=a1&period_samples=lots", small.clone()).await,
        400,
    )
    .await;
    assert!(
        p["detail"].as_str().unwrap().contains("period_samples"),
        "{p}"
    );
    let p = problem(
        upload(
            &c,
            &s,
            "a",
            "signal=a1&period_samples=2151&colour=red",
            small.clone(),
        )
        .await,
        400,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("colour"), "{p}");
    let p = problem(
        upload(&c, &s, "a", "signal=zz&period_samples=2151", good.clone()).await,
        422,
    )
    .await;
    assert!(
        p["detail"].as_str().unwrap().contains("\"zz\" not found"),
        "{p}"
    );
    // The same check on a small body (read whole, checked in memory before it is stored).
    let tiny = b"x,y\n1,2\n".to_vec();
    let p = problem(
        upload(
            &c,
            &s,
            "a",
            "signal=a1&period_samples=2151&label=tiny.csv",
            tiny,
        )
        .await,
        422,
    )
    .await;
    let d = p["detail"].as_str().unwrap();
    assert!(
        d.contains("tiny.csv") && d.contains("\"a1\" not found"),
        "{p}"
    );
    problem(
        upload(
            &c,
            &s,
            "bad asset!",
            "signal=a1&period_samples=2151",
            small.clone(),
        )
        .await,
        400,
    )
    .await;
    let r = c
        .post(s.url("/v1/assets/a/records?signal=a1&period_samples=2151"))
        .header("content-type", "application/json")
        .body("{}")
        .send()
        .await
        .unwrap();
    problem(r, 415).await;
    // A bad cell deep in the file fails the job with file, line and column.
    let mut text = String::from_utf8(good.clone()).unwrap();
    let pos = text.match_indices('\n').nth(49_999).unwrap().0;
    text.insert_str(pos + 1, "1.0,oops,2.0,3.0\n");
    let r = upload(
        &c,
        &s,
        "a",
        "signal=a1,a2&period_samples=2151&label=bad.csv",
        text.into_bytes(),
    )
    .await;
    assert_eq!(r.status(), 202);
    let j: Value = r.json().await.unwrap();
    let done = wait_job(&c, &s, j["id"].as_str().unwrap(), &["failed", "succeeded"]).await;
    assert_eq!(done["state"], "failed");
    assert_eq!(done["attempts"], 1, "invalid input is not retried");
    let detail = done["error"]["detail"].as_str().unwrap();
    assert!(
        detail.contains("bad.csv")
            && detail.contains("line 50001")
            && detail.contains("column 2")
            && detail.contains("oops"),
        "{detail}"
    );
    assert_eq!(done["error"]["kind"], "invalid");
    let r = c
        .get(s.url(&format!("/v1/jobs/{}/result", j["id"].as_str().unwrap())))
        .send()
        .await
        .unwrap();
    problem(r, 409).await;
    problem(c.get(s.url("/v1/jobs/nope")).send().await.unwrap(), 404).await;
    problem(c.get(s.url("/v1/nowhere")).send().await.unwrap(), 404).await;
    problem(c.delete(s.url("/v1/jobs")).send().await.unwrap(), 405).await;
    // Earlier data is intact.
    let r = upload(&c, &s, "a", "signal=a1&period_samples=2151", good).await;
    let j: Value = r.json().await.unwrap();
    assert_eq!(
        wait_job(&c, &s, j["id"].as_str().unwrap(), &["succeeded", "failed"]).await["state"],
        "succeeded"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tokens_scopes_and_loopback_rule() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[],
        &[(
            "MOTORGEAR_TOKENS",
            "write:writer-secret-1,read:reader-secret-2",
        )],
    );
    let c = client();
    let body = data("gfd_healthy_30hz_load0.csv");
    let url = s.url("/v1/assets/a/records?signal=a1&period_samples=2151");
    problem(c.get(s.url("/v1/jobs")).send().await.unwrap(), 401).await;
    problem(
        c.get(s.url("/v1/jobs"))
            .bearer_auth("wrong-token-3")
            .send()
            .await
            .unwrap(),
        401,
    )
    .await;
    assert_eq!(
        c.get(s.url("/v1/jobs"))
            .bearer_auth("reader-secret-2")
            .send()
            .await
            .unwrap()
            .status(),
        200
    );
    // Small bodies: these are refused before the body is read.
    let small = b"a1\n1\n".to_vec();
    let r = c
        .post(&url)
        .bearer_auth("reader-secret-2")
        .header("content-type", "text/csv")
        .body(small.clone())
        .send()
        .await
        .unwrap();
    problem(r, 403).await;
    let r = c
        .post(&url)
        .header("content-type", "text/csv")
        .body(small)
        .send()
        .await
        .unwrap();
    problem(r, 401).await;
    let r = c
        .post(&url)
        .bearer_auth("writer-secret-1")
        .header("content-type", "text/csv")
        .body(body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    assert_eq!(
        c.get(s.url("/healthz")).send().await.unwrap().status(),
        200,
        "health stays open"
    );
    assert!(s.stored_uploads() == 1, "rejected uploads leave no file");
    // Without tokens, a non-loopback bind is refused.
    let out = Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(["serve", "--listen", "0.0.0.0:0", "--data-dir"])
        .arg(dir.path().join("other"))
        .env_remove("MOTORGEAR_TOKENS")
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("refusing to listen"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn oversize_bodies_get_413_and_store_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--body-limit", "64K"], &[]);
    let c = client();
    let big = data("gfd_healthy_30hz_load0.csv");
    // A declared length over the limit is refused before the body is sent (as curl does,
    // with `Expect: 100-continue`).
    let raw = {
        use std::io::{Read, Write};
        let addr = s.base.trim_start_matches("http://").to_string();
        let mut tcp = std::net::TcpStream::connect(&addr).unwrap();
        write!(tcp, "POST /v1/assets/a/records?signal=a1&period_samples=2151 HTTP/1.1\r\nHost: {addr}\r\nContent-Type: text/csv\r\nContent-Length: {}\r\nExpect: 100-continue\r\nConnection: close\r\n\r\n", big.len()).unwrap();
        let mut resp = String::new();
        let _ = tcp.read_to_string(&mut resp);
        resp
    };
    assert!(raw.starts_with("HTTP/1.1 413"), "{raw}");
    assert!(
        raw.contains("application/problem+json") && raw.contains("65536"),
        "{raw}"
    );
    // The unread body makes the server drop the connection, and it says so.
    assert!(
        raw.to_ascii_lowercase().contains("connection: close"),
        "{raw}"
    );
    // Without Expect the client may see the connection close while it still sends.
    if let Ok(r) = c
        .post(s.url("/v1/assets/a/records?signal=a1&period_samples=2151"))
        .header("content-type", "text/csv")
        .body(big.clone())
        .send()
        .await
    {
        problem(r, 413).await;
    }
    // A chunked body (no Content-Length) is cut off while streaming.
    let chunks: Vec<Result<Vec<u8>, std::io::Error>> =
        big.chunks(8192).map(|c| Ok(c.to_vec())).collect();
    let stream = futures_util::stream::iter(chunks);
    let r = c
        .post(s.url("/v1/assets/a/records?signal=a1&period_samples=2151"))
        .header("content-type", "text/csv")
        .body(reqwest::Body::wrap_stream(stream))
        .send()
        .await;
    if let Ok(r) = r {
        problem(r, 413).await;
    }
    assert_eq!(
        std::fs::read_dir(s.data.join("uploads")).unwrap().count(),
        0
    );
    let assets = get_json(&c, &s.url("/v1/assets")).await;
    assert!(assets["assets"].as_array().unwrap().is_empty());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_queued_and_running_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "1",
            "--heartbeat-seconds",
            "0.1",
            "--lease-seconds",
            "5",
        ],
        &[],
    );
    let c = client();
    let sleep = |seconds: f64| json!({"kind": "test-sleep", "input": {"seconds": seconds}});
    let long = test_job(&c, &s, sleep(30.0)).await;
    let queued = test_job(&c, &s, sleep(1.0)).await;
    let running = wait_job(&c, &s, &long, &["running"]).await;
    assert_eq!(running["attempts"], 1);
    // The queued one (the only worker is busy) is cancelled at once.
    let r = c
        .post(s.url(&format!("/v1/jobs/{queued}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap()["state"], "cancelled");
    // The running one is asked to stop and stops cooperatively.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let progress = get_json(&c, &s.url(&format!("/v1/jobs/{long}"))).await;
    assert!(
        progress["progress"]["fraction"].as_f64().unwrap() > 0.0,
        "progress is reported: {progress}"
    );
    assert_eq!(progress["progress"]["message"], "sleeping");
    let r = c
        .post(s.url(&format!("/v1/jobs/{long}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let done = wait_job(&c, &s, &long, &["cancelled", "succeeded", "failed"]).await;
    assert_eq!(done["state"], "cancelled");
    problem(
        c.post(s.url(&format!("/v1/jobs/{long}/cancel")))
            .send()
            .await
            .unwrap(),
        409,
    )
    .await;
    problem(
        c.post(s.url("/v1/jobs/missing/cancel"))
            .send()
            .await
            .unwrap(),
        404,
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn panicking_job_fails_and_the_worker_lives_on() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    let id = test_job(&c, &s, json!({"kind": "test-panic"})).await;
    let done = wait_job(&c, &s, &id, &["failed", "succeeded"]).await;
    assert_eq!(done["state"], "failed");
    assert_eq!(done["attempts"], 1);
    assert!(
        done["error"]["detail"]
            .as_str()
            .unwrap()
            .contains("panicked"),
        "{done}"
    );
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0.05}}),
    )
    .await;
    assert_eq!(
        wait_job(&c, &s, &id, &["failed", "succeeded"]).await["state"],
        "succeeded"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kill_9_mid_job_then_restart_completes_every_job_once() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--workers",
        "2",
        "--lease-seconds",
        "1",
        "--heartbeat-seconds",
        "0.2",
    ];
    let mut s = Server::start(dir.path(), &args, &[]);
    let c = client();
    let mut ids = Vec::new();
    for k in 0..4 {
        let r = c
            .post(s.url("/v1/test-jobs"))
            .json(&json!({"kind": "test-sleep", "input": {"seconds": 1.5, "k": k}}))
            .send()
            .await
            .unwrap();
        ids.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    let upload_r = upload(
        &c,
        &s,
        "a",
        "signal=a1&period_samples=2151",
        data("gfd_healthy_30hz_load0.csv"),
    )
    .await;
    let analysis = upload_r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    ids.push(analysis.clone());
    wait_job(&c, &s, &ids[0], &["running"]).await;
    s.kill9();
    let s = Server::start(dir.path(), &args, &[]);
    for id in &ids {
        let j = wait_job(&c, &s, id, &["succeeded", "failed", "cancelled"]).await;
        assert_eq!(j["state"], "succeeded", "{j}");
        let r = c
            .get(s.url(&format!("/v1/jobs/{id}/result")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
    }
    let first = get_json(&c, &s.url(&format!("/v1/jobs/{}", ids[0]))).await;
    assert_eq!(
        first["attempts"], 2,
        "the killed attempt and the rescue: {first}"
    );
    // One result per job and one record for the one upload.
    let recs = get_json(&c, &s.url("/v1/assets/a/records")).await;
    assert_eq!(recs["records"].as_array().unwrap().len(), 1);
    assert_eq!(recs["records"][0]["channels"].as_array().unwrap().len(), 1);
    let m = c
        .get(s.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(m.contains("motorgear_jobs{state=\"succeeded\"} 5"), "{m}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_uploads_from_many_clients() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &[], &[]);
    let c = client();
    let body = data("gfd_broken_tooth_30hz_load0.csv");
    let mut tasks = Vec::new();
    for i in 0..16 {
        let (c, body) = (c.clone(), body.clone());
        let url = s.url(&format!("/v1/assets/rig-{}/records?signal=a1&period_samples=2151&measured_at=2026-03-{:02}T00:00:00Z", i % 2, i + 1));
        tasks.push(tokio::spawn(async move {
            let r = c
                .post(url)
                .header("content-type", "text/csv")
                .body(body)
                .send()
                .await
                .unwrap();
            assert_eq!(r.status(), 202);
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string()
        }));
    }
    let mut ids = Vec::new();
    for t in tasks {
        ids.push(t.await.unwrap());
    }
    for id in &ids {
        assert_eq!(
            wait_job(&c, &s, id, &["succeeded", "failed"]).await["state"],
            "succeeded"
        );
    }
    for a in ["rig-0", "rig-1"] {
        let t = get_json(
            &c,
            &s.url(&format!("/v1/assets/{a}/trend?indicator=kurtosis")),
        )
        .await;
        assert_eq!(t["points"].as_array().unwrap().len(), 8);
        assert!(
            t["points"][0]["iratio_percent"].is_null(),
            "no baseline marked"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_lets_running_jobs_finish_and_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Server::start(
        dir.path(),
        &["--workers", "1", "--shutdown-grace-seconds", "10"],
        &[],
    );
    let c = client();
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 1.0}}),
    )
    .await;
    wait_job(&c, &s, &id, &["running"]).await;
    let status = s.terminate();
    assert!(status.success(), "{status:?}");
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let j = get_json(&c, &s.url(&format!("/v1/jobs/{id}"))).await;
    assert_eq!(
        j["state"], "succeeded",
        "finished within the grace period: {j}"
    );
    // With a short grace period a long job is released to the queue and runs again later.
    let mut s2 = Server::start(
        &s.data.clone(),
        &["--workers", "1", "--shutdown-grace-seconds", "0.2"],
        &[],
    );
    drop(s);
    let id = test_job(
        &c,
        &s2,
        json!({"kind": "test-sleep", "input": {"seconds": 30.0}}),
    )
    .await;
    wait_job(&c, &s2, &id, &["running"]).await;
    assert!(s2.terminate().success());
    let s3 = Server::start(dir.path(), &["--workers", "0"], &[]);
    let j = get_json(&c, &s3.url(&format!("/v1/jobs/{id}"))).await;
    assert!(j["state"] == "queued" || j["state"] == "running", "{j}");
    assert_eq!(j["progress"]["message"], "released at shutdown");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn transient_failures_are_retried_with_backoff_and_priorities_order_the_queue() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    let marker = dir.path().join("marker");
    let id = test_job(
        &c,
        &s,
        json!({"kind": "test-sleep", "input": {"seconds": 0.0, "fail_once_marker": marker}}),
    )
    .await;
    // First attempt fails transiently: back to the queue with a 1 s backoff.
    let start = Instant::now();
    let retried = loop {
        let j = get_json(&c, &s.url(&format!("/v1/jobs/{id}"))).await;
        if j["attempts"] == 1 && j["state"] == "queued" {
            break j;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "{j}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(retried["error"]["kind"], "transient");
    let done = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(done["state"], "succeeded");
    assert_eq!(done["attempts"], 2);
    assert!(
        start.elapsed() >= Duration::from_millis(900),
        "the retry waited for its backoff"
    );

    // With the only worker busy, a high-priority job overtakes earlier low-priority ones.
    let sleep = |seconds: f64, priority: i64| json!({"kind": "test-sleep", "input": {"seconds": seconds}, "priority": priority});
    let blocker = test_job(&c, &s, sleep(0.5, 0)).await;
    wait_job(&c, &s, &blocker, &["running"]).await;
    let low = test_job(&c, &s, sleep(0.0, -5)).await;
    let high = test_job(&c, &s, sleep(0.0, 50)).await;
    let l = wait_job(&c, &s, &low, &["succeeded"]).await;
    let h = wait_job(&c, &s, &high, &["succeeded"]).await;
    assert!(
        h["started_at"].as_str().unwrap() <= l["started_at"].as_str().unwrap(),
        "{h} {l}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn multipart_upload_with_options_part_and_separate_encoder_file() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &[], &[]);
    let c = client();
    let fs = 10_000.0;
    let period = 0.05;
    let mut sig = String::from("vib\n");
    for i in 0..50_000 {
        let th = std::f64::consts::TAU * (i as f64 / fs) / period;
        sig.push_str(&format!(
            "{:.6}\n",
            (10.0 * th).sin() + 0.2 * (3.0 * th).cos()
        ));
    }
    let mut enc = String::from("pulse_s\n");
    for k in 0..100 {
        enc.push_str(&format!("{:.7}\n", k as f64 * period));
    }
    let options = json!({
        "signal": ["vib"], "fs": fs, "encoder": "pulse_s", "encoder_kind": "pulse-times", "mesh_order": 10.0
    });
    let form = reqwest::multipart::Form::new()
        .text("options", options.to_string())
        .text("measured_at", "2026-06-01T12:00:00Z")
        .text("baseline", "true")
        .part(
            "file",
            reqwest::multipart::Part::bytes(sig.into_bytes()).file_name("sig.csv"),
        )
        .part(
            "encoder",
            reqwest::multipart::Part::bytes(enc.into_bytes()).file_name("enc.csv"),
        );
    let r = c
        .post(s.url("/v1/assets/m/records"))
        .multipart(form)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let j: Value = r.json().await.unwrap();
    let done = wait_job(&c, &s, j["id"].as_str().unwrap(), &["succeeded", "failed"]).await;
    assert_eq!(done["state"], "succeeded", "{done}");
    let res = get_json(
        &c,
        &s.url(&format!("/v1/jobs/{}/result", j["id"].as_str().unwrap())),
    )
    .await;
    let rec = &res["records"][0];
    assert_eq!(rec["asa"]["source"], "pulse-times");
    assert_eq!(rec["asa"]["revolutions"], 99);
    assert!((rec["indicators"]["fm4"].as_f64().unwrap() - 1.5).abs() < 1e-3);
    assert_eq!(rec["baseline"], true);
    assert_eq!(rec["iratio_percent"]["fm4"], 0.0);
    // The Hz spectra exist (fs known) and come as CSV too.
    let rid = j["record_id"].as_str().unwrap();
    let csv = c
        .get(s.url(&format!(
            "/v1/assets/m/records/{rid}/spectra?format=csv&spectrum=psd"
        )))
        .send()
        .await
        .unwrap();
    assert_eq!(csv.status(), 200);
    assert!(csv
        .text()
        .await
        .unwrap()
        .starts_with("frequency_hz,psd_per_hz\n0.0,"));
    // An options part naming a missing column of the encoder file is refused before queueing.
    let bad =
        json!({"signal": ["vib"], "fs": fs, "encoder": "nope", "encoder_kind": "pulse-times"});
    let form = reqwest::multipart::Form::new()
        .text("options", bad.to_string())
        .part(
            "file",
            reqwest::multipart::Part::bytes(b"vib\n1\n2\n".to_vec()),
        )
        .part(
            "encoder",
            reqwest::multipart::Part::bytes(b"pulse_s\n0\n".to_vec()),
        );
    let p = problem(
        c.post(s.url("/v1/assets/m/records"))
            .multipart(form)
            .send()
            .await
            .unwrap(),
        422,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("nope"), "{p}");
    let form = reqwest::multipart::Form::new().text("options", "{\"signal\": 3}");
    problem(
        c.post(s.url("/v1/assets/m/records"))
            .multipart(form)
            .send()
            .await
            .unwrap(),
        400,
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn simulations_run_as_jobs_attach_to_assets_and_serve_their_series() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "2"], &[]);
    let c = client();
    let submit = |body: Value| {
        let c = c.clone();
        let url = s.url("/v1/simulations");
        async move { c.post(url).json(&body).send().await.unwrap() }
    };
    // A healthy baseline and a cracked record on one asset, short records.
    let mut ids = Vec::new();
    for (preset, baseline, at) in [
        ("g0", true, "2026-01-01T00:00:00Z"),
        ("g75", false, "2026-02-01T00:00:00Z"),
    ] {
        let r = submit(json!({
            "preset": preset,
            "set": {"duration_s": 1.0, "settle_s": 0.1},
            "asset": "sim-rig",
            "baseline": baseline,
            "measured_at": at,
        }))
        .await;
        assert_eq!(r.status().as_u16(), 202);
        assert!(r.headers().contains_key("location"));
        let body: Value = r.json().await.unwrap();
        assert_eq!(body["kind"], "simulate");
        assert!(body["record_id"].is_string());
        let id = body["id"].as_str().unwrap().to_string();
        // One after the other, so the cracked record's result sees the baseline.
        let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
        assert_eq!(j["state"], "succeeded", "{j}");
        ids.push(id);
    }
    let result = get_json(&c, &s.url(&format!("/v1/jobs/{}/result", ids[1]))).await;
    let summary = &result["simulation"]["summary"];
    assert!((summary["frequencies"]["mesh_hz"].as_f64().unwrap() - 160.2435).abs() < 1e-3);
    assert!(summary["step"]["omega_h"].as_f64().unwrap() <= 0.5 + 1e-9);
    let f_sp1 = result["records"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["channel"] == "f_sp1")
        .unwrap();
    // IRatio against the healthy simulated baseline: the crack raises FM4 and M6A.
    assert!(
        f_sp1["iratio_percent"]["fm4"].as_f64().unwrap() > 50.0,
        "{f_sp1}"
    );
    assert!(f_sp1["iratio_percent"]["m6a"].as_f64().unwrap() > 50.0);

    // The trend of the asset holds both simulated records.
    let trend = get_json(
        &c,
        &s.url("/v1/assets/sim-rig/trend?indicator=fm4&channel=f_sp1"),
    )
    .await;
    assert_eq!(trend["points"].as_array().unwrap().len(), 2, "{trend}");

    // The series downloads as the CSV `motorgear analyze` reads.
    let r = c
        .get(s.url(&format!("/v1/simulations/{}/series", ids[0])))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
    let text = r.text().await.unwrap();
    assert!(text.starts_with("time,sun_angle,carrier_angle,f_sp1,"));
    assert_eq!(text.lines().count(), 20_001);

    // Unattached: the result document carries the reports directly.
    let r = submit(json!({"preset": "g25", "set": {"duration_s": 0.5, "settle_s": 0.05}})).await;
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "succeeded", "{j}");
    let doc = get_json(&c, &s.url(&format!("/v1/jobs/{id}/result"))).await;
    assert!(doc["records"].as_array().unwrap().len() >= 10);
    assert!(doc["simulation"]["series"]["samples"].as_u64().unwrap() == 10_000);

    // Bad scenarios are refused before any job exists, naming the field.
    let p = problem(submit(json!({"preset": "g9"})).await, 422).await;
    assert_eq!(p["field"], "preset");
    let p = problem(
        submit(json!({"preset": "g0", "set": {"crack.level": 2}})).await,
        422,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("level"), "{p}");
    assert_eq!(p["field"], "set.crack.level", "{p}");
    let p = problem(
        submit(json!({"scenario": {"gear": {"module_m": -1}}})).await,
        422,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("module_m"), "{p}");
    assert_eq!(p["field"], "scenario.gear.module_m", "{p}");
    // A nested member of a list, named as the scenario document names it.
    let faults = json!([{"bar": 3}, {"bar": 5, "resistance_factor": 0.5}]);
    let p = problem(
        submit(json!({"preset": "b0g0", "set": {"motor.bar_faults": faults}})).await,
        422,
    )
    .await;
    assert_eq!(p["field"], "motor.bar_faults[1].resistance_factor", "{p}");
    let p = problem(
        submit(json!({"scenario": {"motor": {"shaft": {"damping_ratio": 9}}}})).await,
        422,
    )
    .await;
    assert_eq!(p["field"], "scenario.motor.shaft.damping_ratio", "{p}");
    let p = problem(submit(json!({"scenario": {"duration_s": 1e6}})).await, 422).await;
    assert_eq!(p["field"], "duration_s");
    let p = problem(submit(json!({"presets": "g0"})).await, 400).await;
    assert!(p["detail"].as_str().unwrap().contains("presets"), "{p}");
    // The series of a job that is not a simulation is 404.
    let r = c
        .get(s.url("/v1/simulations/nope/series"))
        .send()
        .await
        .unwrap();
    problem(r, 404).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn campaigns_tabulate_coupled_and_decoupled_scenarios_as_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "1"], &[]);
    let c = client();
    let submit = |body: Value| {
        let c = c.clone();
        let url = s.url("/v1/campaigns");
        async move { c.post(url).json(&body).send().await.unwrap() }
    };
    let r = submit(json!({"presets": ["b0g0", "b1g0", "g0", "g25"], "duration_s": 0.6})).await;
    assert_eq!(r.status().as_u16(), 202);
    assert!(r.headers().contains_key("location"));
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["kind"], "campaign");
    // It waits for its scenario jobs, one per scenario, in the long lane.
    assert_eq!(body["state"], "running");
    assert_eq!(body["lane"], "short");
    let id = body["id"].as_str().unwrap().to_string();
    let j = wait_job(&c, &s, &id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "succeeded", "{j}");
    assert_eq!(j["progress"]["fraction"], 1.0);
    let children = get_json(&c, &s.url(&format!("/v1/jobs?parent={id}"))).await;
    let children = children["jobs"].as_array().unwrap();
    assert_eq!(children.len(), 4);
    for child in children {
        assert_eq!(
            (
                &child["kind"],
                &child["lane"],
                &child["state"],
                &child["parent_id"]
            ),
            (
                &json!("campaign-scenario"),
                &json!("long"),
                &json!("succeeded"),
                &json!(id)
            ),
            "{child}"
        );
    }
    let doc = get_json(&c, &s.url(&format!("/v1/jobs/{id}/result"))).await;
    assert_eq!(doc["threads"], 4);
    let coupled = doc["coupled"].as_array().unwrap();
    let decoupled = doc["decoupled"].as_array().unwrap();
    assert_eq!(
        coupled
            .iter()
            .map(|r| r["scenario"].clone())
            .collect::<Vec<_>>(),
        vec![json!("b0g0"), json!("b1g0")]
    );
    assert_eq!(decoupled[1]["iratio_reference"], "g0");
    assert!(decoupled[1]["iratio_percent"]["fm4"].as_f64().unwrap() > 50.0);
    assert!(coupled[0]["motor"]["rotor_speed_hz"].as_f64().unwrap() > 14.5);
    let details = doc["scenarios"].as_array().unwrap();
    assert_eq!(details.len(), 4);
    assert!(details[0]["spectra"]["current_a"]["amplitude"].is_array());
    assert!(details[2]["spectra"].get("current_a").is_none());
    // A coupled simulation through the simulations route: the series has the motor's
    // columns.
    let r = c
        .post(s.url("/v1/simulations"))
        .json(&json!({"preset": "b1g0", "set": {"duration_s": 0.6}}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let sim: Value = r.json().await.unwrap();
    let sim_id = sim["id"].as_str().unwrap().to_string();
    let j = wait_job(&c, &s, &sim_id, &["succeeded", "failed"]).await;
    assert_eq!(j["state"], "succeeded", "{j}");
    let res = get_json(&c, &s.url(&format!("/v1/jobs/{sim_id}/result"))).await;
    assert_eq!(
        res["simulation"]["summary"]["motor"]["broken_bars"],
        json!([0])
    );
    let csv = c
        .get(s.url(&format!("/v1/simulations/{sim_id}/series")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .ends_with(",i_a,i_b,i_c,torque_em,motor_speed_hz"));
    // A campaign writes no file: not even its scratch directory of earlier versions.
    assert!(!dir.path().join("campaigns").exists());

    // Cancelling a campaign cancels its scenario jobs, the running one by request.
    let r = submit(json!({"presets": ["g0", "g25", "g75"], "duration_s": 30})).await;
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let first = loop {
        let page = get_json(&c, &s.url(&format!("/v1/jobs?parent={id}&state=running"))).await;
        if let Some(j) = page["jobs"].as_array().unwrap().first() {
            break j["id"].as_str().unwrap().to_string();
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    };
    let r = c
        .post(s.url(&format!("/v1/jobs/{id}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let j: Value = r.json().await.unwrap();
    assert_eq!(j["state"], "cancelled", "{j}");
    let stopped = wait_job(&c, &s, &first, &["cancelled", "succeeded", "failed"]).await;
    assert_eq!(stopped["state"], "cancelled", "{stopped}");
    let page = get_json(&c, &s.url(&format!("/v1/jobs?parent={id}"))).await;
    for child in page["jobs"].as_array().unwrap() {
        assert_eq!(child["state"], "cancelled", "{child}");
    }

    // Refused before any job exists.
    let p = problem(submit(json!({})).await, 422).await;
    assert!(p["detail"].as_str().unwrap().contains("exactly one"), "{p}");
    let p = problem(submit(json!({"presets": ["g0", "x1"]})).await, 422).await;
    assert_eq!(p["field"], "presets[1]");
    let p = problem(
        submit(json!({"scenarios": [{"name": "a"}, {"name": "a"}]})).await,
        422,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("twice"), "{p}");
    let p = problem(
        submit(json!({"scenarios": [{"motor": {"bar_faults": [{"bar": 99}]}}]})).await,
        422,
    )
    .await;
    assert!(
        p["detail"].as_str().unwrap().contains("bar_faults[0].bar"),
        "{p}"
    );
    assert_eq!(p["field"], "scenarios[0].motor.bar_faults[0].bar", "{p}");
    let p = problem(
        submit(json!({"scenarios": [{"name": "a"}, {"name": "b", "crack": {"level": 2}}]})).await,
        422,
    )
    .await;
    assert_eq!(p["field"], "scenarios[1].crack.level", "{p}");
    let p = problem(submit(json!({"paper": true, "duration_s": 100})).await, 422).await;
    assert_eq!(p["field"], "duration_s");
    let p = problem(submit(json!({"paper": true, "colour": 1})).await, 400).await;
    assert!(p["detail"].as_str().unwrap().contains("colour"), "{p}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mesh_stiffness_route_matches_the_cli_contract() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(dir.path(), &["--workers", "0"], &[]);
    let c = client();
    let healthy = get_json(&c, &s.url("/v1/mesh-stiffness?points=480")).await;
    let cracked = get_json(
        &c,
        &s.url("/v1/mesh-stiffness?pair=sun-planet&crack_level=0.5&points=480"),
    )
    .await;
    let h: Vec<f64> = serde_json::from_value(healthy["stiffness_n_per_m"].clone()).unwrap();
    let k: Vec<f64> = serde_json::from_value(cracked["stiffness_n_per_m"].clone()).unwrap();
    assert_eq!(h.len(), 480);
    assert_eq!(cracked["angle_rad"].as_array().unwrap().len(), 480);
    assert!(h.iter().zip(&k).all(|(a, b)| b <= a));
    assert!(h.iter().zip(&k).any(|(a, b)| b < &(a * 0.99)));
    let ring = get_json(&c, &s.url("/v1/mesh-stiffness?pair=ring-planet&points=10")).await;
    assert_eq!(ring["pair"], "ring-planet");
    let r = c
        .get(s.url("/v1/mesh-stiffness?pair=sun-ring"))
        .send()
        .await
        .unwrap();
    assert_eq!(problem(r, 422).await["field"], "pair");
    let r = c
        .get(s.url("/v1/mesh-stiffness?crack_level=1.5"))
        .send()
        .await
        .unwrap();
    assert!(problem(r, 422).await["detail"]
        .as_str()
        .unwrap()
        .contains("level"));
    let r = c
        .get(s.url("/v1/mesh-stiffness?points=abc"))
        .send()
        .await
        .unwrap();
    problem(r, 400).await;
    // The fracture model reaches past the centre-line and softens the sun mesh further; it
    // leaves the ring mesh healthy (the crack is closed under that flank's load).
    let deep = "crack_level=0.75&crack_model=fracture&crack_profile=uniform&crack_depth_ratio=1.8";
    let sun = get_json(&c, &s.url(&format!("/v1/mesh-stiffness?{deep}&points=48"))).await;
    let reduction = sun["summary"]["crack"]["max_reduction"].as_f64().unwrap();
    assert!(reduction > 0.3, "{reduction}");
    assert_eq!(sun["summary"]["crack"]["crack"]["model"], "fracture");
    let ring = get_json(
        &c,
        &s.url(&format!(
            "/v1/mesh-stiffness?pair=ring-planet&{deep}&points=48"
        )),
    )
    .await;
    assert!(ring["summary"]["crack"].is_null(), "{}", ring["summary"]);
    let r = c
        .get(s.url("/v1/mesh-stiffness?crack_level=0.5&crack_depth_ratio=1.5"))
        .send()
        .await
        .unwrap();
    let p = problem(r, 422).await;
    assert!(p["detail"].as_str().unwrap().contains("centre-line"), "{p}");
    let r = c
        .get(s.url("/v1/mesh-stiffness?crack_model=cut"))
        .send()
        .await
        .unwrap();
    problem(r, 400).await;
}
