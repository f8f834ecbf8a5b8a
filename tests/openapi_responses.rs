//! `openapi.yaml` matches what the server answers: a tour of every operation (successes and
//! the usual errors) against a real `motorgear serve`, each response checked against the
//! spec (declared status, declared content type, body valid against its schema), and every
//! operation of the spec seen answering with a success. The tour's server runs with the
//! test-only job kinds, so it is checked against `openapi.yaml` merged with
//! `tests/openapi-test-jobs.yaml`; a server without them answers as the public spec says,
//! and has no test-job route.

mod common;

use std::time::{Duration, Instant};

use reqwest::{Method, RequestBuilder};
use serde_json::{json, Value};

use common::server::{data, Server};
use common::spec::Spec;

const WRITE: &str = "writer-secret-1";
const READ: &str = "reader-secret-2";
const Q: &str = "signal=a1&period_samples=2151";

struct Tour {
    c: reqwest::Client,
    s: Server,
    spec: Spec,
}

/// A checked response.
struct Reply {
    body: Vec<u8>,
}

impl Reply {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap()
    }
}

impl Tour {
    fn request(&self, method: Method, path: &str, token: Option<&str>) -> RequestBuilder {
        let r = self.c.request(method, self.s.url(path));
        match token {
            Some(t) => r.bearer_auth(t),
            None => r,
        }
    }

    /// Sends `r` (an operation of `template`), checks the answer against the spec.
    async fn check(&self, r: RequestBuilder, template: &str, expected: u16) -> Reply {
        let req = r.build().unwrap();
        let method = req.method().to_string();
        let resp = self.c.execute(req).await.unwrap();
        let (status, body) = self
            .spec
            .check_response(&method, template, resp)
            .await
            .unwrap_or_else(|e| panic!("openapi.yaml and the server disagree: {e}"));
        assert_eq!(
            status,
            expected,
            "{method} {template}: {}",
            String::from_utf8_lossy(&body)
        );
        Reply { body }
    }

    async fn get(&self, path: &str, template: &str, expected: u16) -> Reply {
        self.check(
            self.request(Method::GET, path, Some(READ)),
            template,
            expected,
        )
        .await
    }

    async fn wait(&self, job: &str, state: &str) {
        let start = Instant::now();
        loop {
            let j = self
                .get(&format!("/v1/jobs/{job}"), "/v1/jobs/{id}", 200)
                .await
                .json();
            if j["state"] == state {
                return;
            }
            assert!(
                !["succeeded", "failed", "cancelled"].contains(&j["state"].as_str().unwrap()),
                "job {job} ended {}, not {state}: {j}",
                j["state"]
            );
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "job {job} stuck"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }
}

async fn health_and_jobs(t: &Tour) {
    t.check(t.request(Method::GET, "/healthz", None), "/healthz", 200)
        .await;
    t.check(t.request(Method::GET, "/", None), "/", 200).await;
    for f in ["app.js", "style.css"] {
        t.check(
            t.request(Method::GET, &format!("/ui/{f}"), None),
            "/ui/{file}",
            200,
        )
        .await;
    }
    t.check(
        t.request(Method::GET, "/ui/nope.js", None),
        "/ui/{file}",
        404,
    )
    .await;
    t.check(t.request(Method::GET, "/readyz", None), "/readyz", 200)
        .await;
    t.get("/metrics", "/metrics", 200).await;
    let me = t.get("/v1/auth", "/v1/auth", 200).await.json();
    assert_eq!(
        (me["scope"].as_str(), me["tokens_required"].as_bool()),
        (Some("read"), Some(true))
    );
    // Open: without a token it says one is needed, with no scope.
    let anonymous = t
        .check(t.request(Method::GET, "/v1/auth", None), "/v1/auth", 200)
        .await
        .json();
    assert_eq!(
        (
            anonymous["scope"].clone(),
            anonymous["tokens_required"].as_bool()
        ),
        (serde_json::Value::Null, Some(true))
    );
    t.check(t.request(Method::GET, "/metrics", None), "/metrics", 401)
        .await;
    t.check(
        t.request(Method::GET, "/openapi.yaml", None),
        "/openapi.yaml",
        200,
    )
    .await;
    let sleep = |s: f64| json!({"kind": "test-sleep", "input": {"seconds": s}});
    let tj = "/v1/test-jobs";
    let done = t
        .check(
            t.request(Method::POST, tj, Some(WRITE)).json(&sleep(0.0)),
            tj,
            202,
        )
        .await
        .json();
    let id = done["id"].as_str().unwrap().to_string();
    t.check(
        t.request(Method::POST, tj, Some(READ)).json(&sleep(0.0)),
        tj,
        403,
    )
    .await;
    t.check(
        t.request(Method::POST, tj, Some(WRITE))
            .json(&json!({"kind": "test-nothing"})),
        tj,
        422,
    )
    .await;
    t.check(
        t.request(Method::POST, tj, Some(WRITE)).body("not json"),
        tj,
        415,
    )
    .await;
    t.wait(&id, "succeeded").await;
    t.get(
        &format!("/v1/jobs/{id}/result"),
        "/v1/jobs/{id}/result",
        200,
    )
    .await;
    t.get("/v1/jobs?limit=1", "/v1/jobs", 200).await;
    t.get("/v1/jobs?limit=0", "/v1/jobs", 400).await;
    t.get("/v1/jobs/nope", "/v1/jobs/{id}", 404).await;
    let cancel = "/v1/jobs/{id}/cancel";
    t.check(
        t.request(Method::POST, &format!("/v1/jobs/{id}/cancel"), Some(WRITE)),
        cancel,
        409,
    )
    .await;
    let long = t
        .check(
            t.request(Method::POST, tj, Some(WRITE)).json(&sleep(30.0)),
            tj,
            202,
        )
        .await
        .json();
    let queued = t
        .check(
            t.request(Method::POST, tj, Some(WRITE)).json(&sleep(30.0)),
            tj,
            202,
        )
        .await
        .json();
    let long = long["id"].as_str().unwrap().to_string();
    t.wait(&long, "running").await;
    t.get(
        &format!("/v1/jobs/{long}/result"),
        "/v1/jobs/{id}/result",
        409,
    )
    .await;
    let path = |id: &Value| format!("/v1/jobs/{}/cancel", id.as_str().unwrap());
    t.check(
        t.request(Method::POST, &path(&queued["id"]), Some(WRITE)),
        cancel,
        200,
    )
    .await;
    t.check(
        t.request(
            Method::POST,
            &format!("/v1/jobs/{long}/cancel"),
            Some(WRITE),
        ),
        cancel,
        202,
    )
    .await;
    t.wait(&long, "cancelled").await;
}

async fn records(t: &Tour) {
    let up = "/v1/assets/{asset}/records";
    let post = |q: &str| {
        t.request(
            Method::POST,
            &format!("/v1/assets/rig/records?{q}"),
            Some(WRITE),
        )
    };
    let csv = |r: RequestBuilder| r.header("content-type", "text/csv");
    let a = t
        .check(
            csv(post(&format!("{Q}&baseline=true&fs=64500")))
                .body(data("gfd_healthy_30hz_load0.csv")),
            up,
            202,
        )
        .await
        .json();
    let form = reqwest::multipart::Form::new()
        .part(
            "file",
            reqwest::multipart::Part::bytes(data("gfd_broken_tooth_30hz_load0.csv"))
                .file_name("b.csv"),
        )
        .text("options", r#"{"signal": ["a1"], "period_samples": 2151}"#)
        .text("label", "broken");
    let b = t.check(post("").multipart(form), up, 202).await.json();
    t.check(csv(post("signal=a1")).body("a1\n1\n"), up, 422)
        .await;
    t.check(csv(post("bogus=1")).body("a1\n1\n"), up, 400).await;
    t.check(
        post(Q).header("content-type", "text/xml").body("<a/>"),
        up,
        415,
    )
    .await;
    // Over the body limit: refused from the declared length, before the body is sent (a
    // client sending the body at once may see its connection reset before the answer).
    let path = format!("/v1/assets/rig/records?{Q}");
    let (status, ct, body) = declared_only(&t.s, &path, 9 << 20).await;
    assert_eq!(status, 413);
    t.spec
        .check("POST", up, status, ct.as_deref(), &body)
        .unwrap();
    t.check(
        t.request(
            Method::POST,
            &format!("/v1/assets/rig/records?{Q}"),
            Some(READ),
        )
        .header("content-type", "text/csv")
        .body("a1\n1\n"),
        up,
        403,
    )
    .await;
    for j in [&a, &b] {
        t.wait(j["id"].as_str().unwrap(), "succeeded").await;
    }
    let (ra, rb) = (
        a["record_id"].as_str().unwrap(),
        b["record_id"].as_str().unwrap(),
    );
    t.get("/v1/assets/rig/records?limit=1", up, 200).await;
    t.get("/v1/assets/rig/records?cursor=x", up, 400).await;
    t.get("/v1/assets/none/records", up, 404).await;
    let one = "/v1/assets/{asset}/records/{id}";
    t.get(&format!("/v1/assets/rig/records/{ra}"), one, 200)
        .await;
    t.get("/v1/assets/rig/records/nope", one, 404).await;
    let patch = |body: Value| {
        t.request(
            Method::PATCH,
            &format!("/v1/assets/rig/records/{rb}"),
            Some(WRITE),
        )
        .json(&body)
    };
    t.check(patch(json!({"baseline": false})), one, 200).await;
    t.check(patch(json!({"baseline": "maybe"})), one, 400).await;
    let spectra = "/v1/assets/{asset}/records/{id}/spectra";
    t.get(
        &format!("/v1/assets/rig/records/{ra}/spectra"),
        spectra,
        200,
    )
    .await;
    t.get(
        &format!("/v1/assets/rig/records/{ra}/spectra?format=csv&spectrum=order"),
        spectra,
        200,
    )
    .await;
    t.get(
        &format!("/v1/assets/rig/records/{ra}/spectra?format=xml"),
        spectra,
        400,
    )
    .await;
    let trend = "/v1/assets/{asset}/trend";
    t.get("/v1/assets/rig/trend?indicator=fm4", trend, 200)
        .await;
    t.get(
        "/v1/assets/rig/trend?indicator=fm4,m6a&indicator=kurtosis",
        trend,
        200,
    )
    .await;
    t.get(
        "/v1/assets/rig/trend?indicator=fm4&indicator=m6a&format=csv",
        trend,
        200,
    )
    .await;
    t.get("/v1/assets/rig/trend?indicator=fm4&na4=false", trend, 200)
        .await;
    t.get("/v1/assets/rig/trend?indicator=nope", trend, 400)
        .await;
    let trend_svg = "/v1/assets/{asset}/trend.svg";
    t.get("/v1/assets/rig/trend.svg?indicator=fm4", trend_svg, 200)
        .await;
    t.get("/v1/assets/rig/trend.svg?indicator=fm4,m6a", trend_svg, 400)
        .await;
    t.get("/v1/assets/none/trend.svg?indicator=fm4", trend_svg, 404)
        .await;
    let plot = "/v1/assets/{asset}/records/{id}/plot.svg";
    for kind in ["waveforms", "amplitude", "order", "psd"] {
        t.get(
            &format!("/v1/assets/rig/records/{ra}/plot.svg?kind={kind}&log=true"),
            plot,
            200,
        )
        .await;
    }
    // The multipart record has no sample rate: no spectrum in Hz.
    t.get(
        &format!("/v1/assets/rig/records/{rb}/plot.svg?kind=amplitude"),
        plot,
        409,
    )
    .await;
    t.get(
        &format!("/v1/assets/rig/records/{ra}/plot.svg?kind=bode"),
        plot,
        400,
    )
    .await;
    t.get("/v1/assets", "/v1/assets", 200).await;
    t.check(
        t.request(
            Method::DELETE,
            &format!("/v1/assets/rig/records/{rb}"),
            Some(WRITE),
        ),
        one,
        204,
    )
    .await;
    t.check(
        t.request(
            Method::DELETE,
            &format!("/v1/assets/rig/records/{rb}"),
            Some(WRITE),
        ),
        one,
        404,
    )
    .await;
}

async fn simulations(t: &Tour) {
    let sims = "/v1/simulations";
    let submit = |body: Value| t.request(Method::POST, sims, Some(WRITE)).json(&body);
    let attached = t
        .check(
            submit(json!({"preset": "g25", "set": {"duration_s": 0.5, "settle_s": 0.05}, "asset": "sim"})),
            sims,
            202,
        )
        .await
        .json();
    let alone = t
        .check(
            submit(json!({"scenario": {"duration_s": 0.5, "settle_s": 0.05}})),
            sims,
            202,
        )
        .await
        .json();
    t.check(submit(json!({"preset": "g99"})), sims, 422).await;
    t.check(submit(json!([1, 2])), sims, 400).await;
    let camp = "/v1/campaigns";
    let campaign = t
        .check(
            t.request(Method::POST, camp, Some(WRITE))
                .json(&json!({"presets": ["g0", "g25"], "duration_s": 0.5, "threads": 1})),
            camp,
            202,
        )
        .await
        .json();
    t.check(
        t.request(Method::POST, camp, Some(WRITE)).json(&json!({})),
        camp,
        422,
    )
    .await;
    let series = "/v1/simulations/{id}/series";
    for j in [&attached, &alone, &campaign] {
        let id = j["id"].as_str().unwrap();
        t.wait(id, "succeeded").await;
        t.get(
            &format!("/v1/jobs/{id}/result"),
            "/v1/jobs/{id}/result",
            200,
        )
        .await;
    }
    t.get(
        &format!("/v1/simulations/{}/series", alone["id"].as_str().unwrap()),
        series,
        200,
    )
    .await;
    t.get("/v1/simulations/nope/series", series, 404).await;
    let splot = "/v1/simulations/{id}/plot.svg";
    let alone_id = alone["id"].as_str().unwrap();
    t.get(
        &format!("/v1/simulations/{alone_id}/plot.svg?column=ring_ax&from_s=0.1"),
        splot,
        200,
    )
    .await;
    t.get(
        &format!("/v1/simulations/{alone_id}/plot.svg?column=nope"),
        splot,
        404,
    )
    .await;
    let msvg = "/v1/mesh-stiffness.svg";
    t.get(
        "/v1/mesh-stiffness.svg?crack_level=0.5&points=400",
        msvg,
        200,
    )
    .await;
    t.get("/v1/mesh-stiffness.svg?pair=sun-ring", msvg, 422)
        .await;
    let ms = "/v1/mesh-stiffness";
    t.get("/v1/mesh-stiffness?points=64&crack_level=0.5", ms, 200)
        .await;
    t.get("/v1/mesh-stiffness?pair=sun-ring", ms, 422).await;
}

/// Sends only the head of a CSV upload declaring `length` bytes, and reads the answer.
async fn declared_only(s: &Server, path: &str, length: usize) -> (u16, Option<String>, Vec<u8>) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let addr = s.base.trim_start_matches("http://");
    let mut t = tokio::net::TcpStream::connect(addr).await.unwrap();
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WRITE}\r\nContent-Type: text/csv\r\nContent-Length: {length}\r\n\r\n"
    );
    t.write_all(head.as_bytes()).await.unwrap();
    let mut got = Vec::new();
    tokio::time::timeout(Duration::from_secs(30), t.read_to_end(&mut got))
        .await
        .unwrap()
        .unwrap();
    let text = String::from_utf8_lossy(&got).into_owned();
    let (head, body) = text.split_once("\r\n\r\n").unwrap();
    let status = head[9..12].parse().unwrap();
    let ct = head
        .lines()
        .find_map(|l| l.strip_prefix("content-type: "))
        .map(str::to_string);
    (status, ct, body.as_bytes().to_vec())
}

/// A server that refuses new work: queue limits, then a full disk.
async fn refusals(spec: &Spec) {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &[
            "--workers",
            "0",
            "--max-queued-jobs",
            "2",
            "--max-queued-per-asset",
            "1",
        ],
        &[],
    );
    let c = reqwest::Client::new();
    let up = "/v1/assets/{asset}/records";
    let send = |asset: &str| {
        c.post(s.url(&format!("/v1/assets/{asset}/records?{Q}")))
            .header("content-type", "text/csv")
            .body("a1\n1\n2\n")
    };
    let check = |r: reqwest::Response, expected: u16| async move {
        let (status, _) = spec.check_response("POST", up, r).await.unwrap();
        assert_eq!(status, expected);
    };
    check(send("a").send().await.unwrap(), 202).await;
    check(send("a").send().await.unwrap(), 429).await;
    check(send("b").send().await.unwrap(), 202).await;
    check(send("c").send().await.unwrap(), 503).await;
    drop(s);
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "0", "--min-free-space", "8000000000G"],
        &[],
    );
    let r = c
        .post(s.url(&format!("/v1/assets/a/records?{Q}")))
        .header("content-type", "text/csv")
        .body("a1\n1\n")
        .send()
        .await
        .unwrap();
    check(r, 507).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_operation_answers_as_openapi_yaml_says() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "1", "--body-limit", "8M"],
        &[(
            "MOTORGEAR_TOKENS",
            "write:writer-secret-1,read:reader-secret-2",
        )],
    );
    let t = Tour {
        c: reqwest::Client::builder()
            .timeout(Duration::from_secs(60))
            .build()
            .unwrap(),
        s,
        spec: Spec::with_test_jobs(),
    };
    health_and_jobs(&t).await;
    records(&t).await;
    simulations(&t).await;
    refusals(&t.spec).await;
    // Every operation was seen succeeding.
    let seen = t.spec.seen.borrow().clone();
    for (method, path) in t.spec.operations() {
        assert!(
            seen.iter()
                .any(|(m, p, s)| *m == method && *p == path && (200..300).contains(s)),
            "{method} {path} was not seen succeeding"
        );
    }
}

/// Without `MOTORGEAR_TEST_JOBS=1` the server has no test-job route (404, as any unknown
/// path), and what it answers is what the public `openapi.yaml` says.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn without_test_jobs_the_public_spec_holds_and_the_test_route_is_absent() {
    let dir = tempfile::tempdir().unwrap();
    let s = Server::start(
        dir.path(),
        &["--workers", "0"],
        &[("MOTORGEAR_TEST_JOBS", "0")],
    );
    let spec = Spec::public();
    let c = reqwest::Client::new();
    for path in ["/v1/jobs", "/openapi.yaml"] {
        let r = c.get(s.url(path)).send().await.unwrap();
        let (status, _) = spec.check_response("GET", path, r).await.unwrap();
        assert_eq!(status, 200, "{path}");
    }
    let r = c
        .post(s.url("/v1/test-jobs"))
        .json(&json!({"kind": "test-sleep", "input": {"seconds": 0}}))
        .send()
        .await
        .unwrap();
    let p = common::server::problem(r, 404).await;
    assert!(
        p["detail"].as_str().unwrap().contains("no such route"),
        "{p}"
    );
}
