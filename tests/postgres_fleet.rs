//! Several processes on one PostgreSQL database: one API process and two worker processes,
//! each with a data directory of its own (nothing on one's disk that another needs), as
//! `docker/compose.yaml`'s postgres profile runs them. Every job ends exactly once with
//! exactly one result, also when a worker is killed with -9 mid-job, the database cuts
//! every connection or goes away for longer than a lease, and nothing uploaded is lost; a
//! campaign's scenario jobs run on both workers.

mod common;

use std::time::Duration;

use serde_json::{json, Value};

use common::pg::{psql, psql_at, Database};

use common::server::*;

/// One API and two workers on `db`, with short leases so a dead worker's jobs come back
/// quickly.
struct Fleet {
    _dirs: Vec<tempfile::TempDir>,
    api: Server,
    workers: Vec<Server>,
}

const LEASE: [&str; 4] = ["--lease-seconds", "1", "--heartbeat-seconds", "0.2"];

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn start(db: &Database) -> Fleet {
    let url = db.url();
    let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    let with = |role: &str, extra: &[&str]| -> Vec<String> {
        let mut a = vec!["--database-url".to_string(), url.clone()];
        a.extend(["--role".to_string(), role.to_string()]);
        a.extend(LEASE.iter().chain(extra).map(|s| s.to_string()));
        a
    };
    let api_args = with("api", &[]);
    let api = Server::start(dirs[0].path(), &strs(&api_args), &[]);
    let workers = (1..3)
        .map(|i| {
            let a = with("worker", &["--workers", "2"]);
            Server::start(dirs[i].path(), &strs(&a), &[])
        })
        .collect();
    Fleet {
        _dirs: dirs,
        api,
        workers,
    }
}

async fn upload_record(c: &reqwest::Client, s: &Server, asset: &str, k: usize) -> String {
    let name = if k % 2 == 0 {
        "gfd_healthy_30hz_load0.csv"
    } else {
        "gfd_broken_tooth_30hz_load0.csv"
    };
    let q = format!(
        "signal=a1&period_samples=2151&measured_at=2026-01-{:02}T08:00:00Z&baseline={}",
        k + 1,
        k == 0
    );
    let r = upload(c, s, asset, &q, data(name)).await;
    assert_eq!(r.status(), 202);
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

fn count(db: &Database, sql: &str) -> i64 {
    psql_at(&db.url(), sql).parse().unwrap()
}

/// Every job ended once with one result; the uploads and spectra live in the database.
async fn check_all_succeeded_once(c: &reqwest::Client, f: &Fleet, ids: &[String], db: &Database) {
    for id in ids {
        let j = wait_job(c, &f.api, id, &["succeeded", "failed", "cancelled"]).await;
        assert_eq!(j["state"], "succeeded", "{j}");
        let r = c
            .get(f.api.url(&format!("/v1/jobs/{id}/result")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
    }
    let results = count(db, "SELECT count(*) FROM job_results");
    assert_eq!(results, ids.len() as i64, "one result per job");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_api_and_two_workers_share_one_database_and_no_disk() {
    let db = Database::create();
    let f = start(&db);
    let c = client();
    let mut ids = Vec::new();
    for k in 0..4 {
        ids.push(upload_record(&c, &f.api, "gearbox-1", k).await);
    }
    check_all_succeeded_once(&c, &f, &ids, &db).await;
    // Any process serves any record: the API fetches the spectra a worker wrote.
    let recs = get_json(&c, &f.api.url("/v1/assets/gearbox-1/records")).await;
    let list = recs["records"].as_array().unwrap();
    assert_eq!(list.len(), 4);
    let id = list[1]["id"].as_str().unwrap();
    let spectra = get_json(
        &c,
        &f.api
            .url(&format!("/v1/assets/gearbox-1/records/{id}/spectra")),
    )
    .await;
    assert!(
        spectra["order"]["amplitude"].is_array(),
        "no order spectrum"
    );
    let r = c
        .get(f.api.url(&format!(
            "/v1/assets/gearbox-1/records/{id}/plot.svg?kind=order"
        )))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    // Nothing left on the disks but scratch: no upload, spectra or series files.
    for s in std::iter::once(&f.api).chain(&f.workers) {
        for sub in ["uploads", "spectra", "simulations"] {
            let n = std::fs::read_dir(s.data.join(sub)).map_or(0, |d| d.count());
            assert_eq!(n, 0, "{}/{sub} holds files", s.data.display());
        }
    }
    // Four uploads, and one spectra file per record (one channel each).
    assert_eq!(
        count(
            &db,
            "SELECT count(*) FROM shared_files WHERE key LIKE 'uploads/%'"
        ),
        4
    );
    assert_eq!(
        count(
            &db,
            "SELECT count(*) FROM shared_files WHERE key LIKE 'spectra/%'"
        ),
        4
    );
    // A delete removes the record's shared files too.
    let r = c
        .delete(f.api.url(&format!("/v1/assets/gearbox-1/records/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    assert_eq!(count(&db, "SELECT count(*) FROM shared_files"), 6);
    // The worker processes serve only their health and metrics.
    let w = &f.workers[0];
    assert_eq!(c.get(w.url("/healthz")).send().await.unwrap().status(), 200);
    assert_eq!(c.get(w.url("/readyz")).send().await.unwrap().status(), 200);
    assert_eq!(c.get(w.url("/metrics")).send().await.unwrap().status(), 200);
    assert_eq!(c.get(w.url("/v1/jobs")).send().await.unwrap().status(), 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_worker_killed_mid_job_and_cut_connections_lose_no_job() {
    let db = Database::create();
    let mut f = start(&db);
    let c = client();
    let mut ids = Vec::new();
    for k in 0..6 {
        ids.push(
            test_job(
                &c,
                &f.api,
                json!({"kind": "test-sleep", "input": {"seconds": 1.0, "k": k}}),
            )
            .await,
        );
    }
    ids.push(upload_record(&c, &f.api, "gearbox-2", 0).await);
    // Both workers busy, then one killed with -9.
    wait_job(&c, &f.api, &ids[0], &["running"]).await;
    f.workers[0].kill9();
    // Every connection of every process cut at once, mid-run.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let cut = psql(&format!(
        "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE datname = '{}' AND pid <> pg_backend_pid()",
        db.name
    ));
    assert!(
        cut.trim().parse::<i64>().unwrap() > 0,
        "connections cut: {cut}"
    );
    for k in 6..9 {
        ids.push(
            test_job(
                &c,
                &f.api,
                json!({"kind": "test-sleep", "input": {"seconds": 0.2, "k": k}}),
            )
            .await,
        );
    }
    check_all_succeeded_once(&c, &f, &ids, &db).await;
    let rescued = count(&db, "SELECT count(*) FROM jobs WHERE attempts > 1");
    assert!(rescued >= 1, "the killed worker's jobs ran again elsewhere");
    let recs = get_json(&c, &f.api.url("/v1/assets/gearbox-2/records")).await;
    assert_eq!(recs["records"].as_array().unwrap().len(), 1);
    // The surviving worker is ready again once the database answers.
    let r = c.get(f.workers[1].url("/readyz")).send().await.unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_spreads_its_scenario_jobs_over_the_worker_processes() {
    let db = Database::create();
    let f = start(&db);
    let c = client();
    let r = c
        .post(f.api.url("/v1/campaigns"))
        .json(&json!({"presets": ["g0", "g25", "g75", "b0g25"], "duration_s": 0.6}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    // The processes that held a scenario job's lease (the owner starts with its pid).
    let mut processes = std::collections::BTreeSet::new();
    let started = std::time::Instant::now();
    let j = loop {
        let j = get_json(&c, &f.api.url(&format!("/v1/jobs/{id}"))).await;
        if ["succeeded", "failed", "cancelled"].contains(&j["state"].as_str().unwrap()) {
            break j;
        }
        let held = psql_at(
            &db.url(),
            "SELECT DISTINCT split_part(lease_owner, '-', 1) FROM jobs WHERE kind = 'campaign-scenario' AND lease_owner IS NOT NULL",
        );
        processes.extend(held.lines().map(str::to_string));
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "campaign stuck: {j}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(j["state"], "succeeded", "{j}");
    assert_eq!(processes.len(), 2, "scenario jobs ran on {processes:?}");
    let doc = get_json(&c, &f.api.url(&format!("/v1/jobs/{id}/result"))).await;
    assert_eq!(doc["scenarios"].as_array().unwrap().len(), 4);
    assert_eq!(doc["decoupled"][2]["iratio_reference"], "g0");
    let once = count(
        &db,
        &format!("SELECT count(*) FROM jobs j JOIN job_results r ON r.job_id = j.id WHERE j.parent_id = '{id}' AND j.state = 'succeeded'"),
    );
    assert_eq!(once, 4, "one result per scenario job");
}

/// Polls `url` until it answers `status` (the database's going away or coming back is seen
/// within a few pool timeouts).
async fn wait_status(c: &reqwest::Client, url: &str, status: u16) {
    let started = std::time::Instant::now();
    loop {
        let got = c.get(url).send().await.unwrap().status().as_u16();
        if got == status {
            return;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "{url} still answers {got}, not {status}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// The database away while jobs run, as a restart looks to its clients (every connection
/// cut, new ones refused) without restarting the server the other tests share: the test
/// database refuses connections (`ALLOW_CONNECTIONS false`) for longer than a lease.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_database_away_turns_readyz_503_and_every_job_still_ends_once() {
    let db = Database::create();
    let f = start(&db);
    let c = client();
    let mut ids = Vec::new();
    for k in 0..4 {
        let input = json!({"kind": "test-sleep", "input": {"seconds": 0.8, "k": k}});
        ids.push(test_job(&c, &f.api, input).await);
    }
    wait_job(&c, &f.api, &ids[0], &["running", "succeeded"]).await;
    psql(&format!(
        "ALTER DATABASE {0} ALLOW_CONNECTIONS false; SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE datname = '{0}'",
        db.name
    ));
    for s in [&f.api, &f.workers[0], &f.workers[1]] {
        wait_status(&c, &s.url("/readyz"), 503).await;
    }
    // The API says why, and when to come back.
    let r = c
        .get(f.api.url(&format!("/v1/jobs/{}", ids[1])))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 503);
    assert_eq!(r.headers()["retry-after"], "5");
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["title"], "Database unavailable", "{p}");
    // Away for longer than a lease (1 s), then back.
    tokio::time::sleep(Duration::from_secs(2)).await;
    psql(&format!(
        "ALTER DATABASE {} ALLOW_CONNECTIONS true",
        db.name
    ));
    for s in [&f.api, &f.workers[0], &f.workers[1]] {
        wait_status(&c, &s.url("/readyz"), 200).await;
    }
    let input = json!({"kind": "test-sleep", "input": {"seconds": 0.1, "k": 9}});
    ids.push(test_job(&c, &f.api, input).await);
    check_all_succeeded_once(&c, &f, &ids, &db).await;
}
