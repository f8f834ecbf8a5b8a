//! Dashboard load benchmark (target: each page rendered in under 300 ms locally for an asset
//! of 1000 records), against a real `motorgear serve` process (release build) on loopback,
//! in headless Chromium driven over WebDriver (Debian's `chromium` and `chromium-driver`, as
//! for tests/dashboard_browser.rs).
//!
//! 1000 small records (4 shaft revolutions each of the healthy real record's `a1`, the first
//! 20 marked baseline, one hour apart) are uploaded to one asset and analysed. Then each page
//! is loaded cold (from `about:blank`, so the document, its script and every API call are
//! fetched again) 10 times, and the time from navigation start (`performance.now()` in the
//! page) to "rendered" is taken: the page's DOM is complete (a 5 ms poll inside the page,
//! installed over CDP so that it runs from the document's first moment) and the next frame
//! (its style, layout and paint) has been produced. "Rendered" is:
//! - assets `#/`: the asset's row in `table#assets`;
//! - asset `#/assets/{asset}`: the trend with its 1000 points (`svg#trend[data-points]`,
//!   drawn as paths beyond 300) and the records table's first page (25 rows);
//! - record `#/assets/{asset}/records/{id}`: `table#indicators` and every `img.plot` decoded;
//! - jobs `#/jobs`: rows in `table#jobs`.
//!
//! With each page's times: the document, `app.js`, DOM ready, the first and last API
//! responses, and the time spent in frames over 50 ms (Chromium's `long-animation-frame`
//! entries), in script and in style and layout.
//!
//! Also timed: switching the asset page's indicator (select → new trend drawn), and each API
//! call the pages make (app.js), back to back with the headers Chromium sends (so responses
//! are compressed as the browser gets them), median of 20.
//!
//! `cargo bench --bench dashboard_load`. Figures are printed, never asserted (the PASS/FAIL
//! column compares the median with the target). `MOTORGEAR_BENCH_DASHBOARD_DIR=dir` serves the
//! dashboard's files from `dir` instead of the embedded ones (to compare versions);
//! `MOTORGEAR_BENCH_CPU_THROTTLE=2` applies Chromium's CPU throttling to the page's renderer
//! (factor 2). It is no stand-in for a machine half as fast: the throttled page times came
//! out 3.1 to 3.6 times the unthrottled ones (docs/bench-dashboard.md, 2026-12-25).

#[path = "../tests/common/browser.rs"]
#[allow(dead_code)]
mod browser;
mod common;
#[path = "../tests/common/short_records.rs"]
mod short_records;

use std::path::Path;
use std::time::{Duration, Instant};

use fantoccini::wd::WebDriverCompatibleCommand;
use fantoccini::Client;
use serde_json::{json, Value};

use browser::{browser, start_driver};
use common::best_median;
use common::server::{metric, Server};
use short_records::{short_records, PERIOD, REVOLUTIONS};

/// Records uploaded to the asset.
const RECORDS: usize = 1000;
/// Cold loads per page.
const LOADS: usize = 10;
/// API calls per route.
const CALLS: usize = 20;
/// The requirement (ms).
const TARGET_MS: f64 = 300.0;
const ASSET: &str = "gearbox-bench";
const BASELINES: usize = 20;
/// Rows of the records table's first page (app.js `RECORDS_PAGE`).
const PAGE_ROWS: usize = 25;

/// The server, its dashboard files from `MOTORGEAR_BENCH_DASHBOARD_DIR` when set (to compare
/// versions of the dashboard without a rebuild).
fn start(data: &Path) -> Server {
    Server::start(data, &[], |cmd| {
        cmd.env_remove("MOTORGEAR_DASHBOARD_DIR");
        if let Some(dir) = std::env::var_os("MOTORGEAR_BENCH_DASHBOARD_DIR") {
            println!("dashboard files from {}", Path::new(&dir).display());
            cmd.env("MOTORGEAR_DASHBOARD_DIR", dir);
        }
    })
}

fn measured_at(i: usize) -> String {
    // One hour apart from 2026-01-01T00:00:00Z.
    let (d, h) = (i / 24, i % 24);
    let (month, day) = if d < 31 {
        (1, d + 1)
    } else if d < 59 {
        (2, d - 30)
    } else {
        (3, d - 58)
    };
    format!("2026-{month:02}-{day:02}T{h:02}:00:00Z")
}

/// Uploads the records (4 clients) and waits for their analyses; returns the (job id,
/// record id) of each, in measurement order.
async fn upload_all(c: &reqwest::Client, base: &str) -> Vec<(String, String)> {
    let bodies = std::sync::Arc::new(short_records(RECORDS));
    let clients = 4;
    let mut tasks = Vec::new();
    for k in 0..clients {
        let (c, base, bodies) = (c.clone(), base.to_string(), bodies.clone());
        tasks.push(tokio::spawn(async move {
            let mut out = Vec::new();
            for i in (k..RECORDS).step_by(clients) {
                let url = format!(
                    "{base}/v1/assets/{ASSET}/records?signal=a1&period_samples={PERIOD}&measured_at={}&baseline={}&label=bench%20{i}",
                    measured_at(i),
                    i < BASELINES
                );
                loop {
                    let r = c
                        .post(&url)
                        .header("content-type", "text/csv")
                        .body(bodies[i].clone())
                        .send()
                        .await
                        .unwrap();
                    if r.status() == 429 || r.status() == 503 {
                        tokio::time::sleep(Duration::from_millis(200)).await;
                        continue;
                    }
                    assert_eq!(r.status(), 202, "upload {i}");
                    let v: Value = r.json().await.unwrap();
                    out.push((
                        i,
                        v["id"].as_str().unwrap().to_string(),
                        v["record_id"].as_str().unwrap().to_string(),
                    ));
                    break;
                }
            }
            out
        }));
    }
    let mut all = Vec::new();
    for t in tasks {
        all.extend(t.await.unwrap());
    }
    all.sort_by_key(|x| x.0);
    let start = Instant::now();
    loop {
        let done = metric(c, base, "motorgear_jobs{state=\"succeeded\"}").await;
        let failed = metric(c, base, "motorgear_jobs{state=\"failed\"}").await;
        assert_eq!(failed, 0, "an analysis failed");
        if done >= RECORDS as i64 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(1200),
            "analyses still running: {done} of {RECORDS} done"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    all.into_iter().map(|(_, j, r)| (j, r)).collect()
}

/// A Chrome DevTools Protocol command, sent through chromedriver's `goog/cdp/execute`.
#[derive(Debug)]
struct Cdp {
    cmd: &'static str,
    params: Value,
}

impl WebDriverCompatibleCommand for Cdp {
    fn endpoint(
        &self,
        base: &url::Url,
        session: Option<&str>,
    ) -> Result<url::Url, url::ParseError> {
        base.join(&format!(
            "session/{}/goog/cdp/execute",
            session.unwrap_or_default()
        ))
    }

    fn method_and_body(&self, _: &url::Url) -> (http::Method, Option<String>) {
        let body = json!({ "cmd": self.cmd, "params": self.params });
        (http::Method::POST, Some(body.to_string()))
    }
}

async fn cdp(b: &Client, cmd: &'static str, params: Value) -> Value {
    b.issue_cmd(Cdp { cmd, params }).await.unwrap()
}

/// Navigates to `url` from `about:blank` and returns the ms from navigation start to the end
/// of the frame after the page's DOM first satisfied `cond` (a function body returning a
/// truthy value when rendered; that frame's style, layout and paint), with the page's
/// navigation and resource timings (ms from navigation start).
///
/// The poll (every 5 ms) and the clock run inside the page from its first moment: the script
/// is installed over CDP (`Page.addScriptToEvaluateOnNewDocument`) and runs before the page's
/// own. A poll started after WebDriver's `navigate` returns would add WebDriver's round trips
/// to the figure: on a 2-core machine with the browser busy they were 100 to 250 ms.
async fn load_ms(b: &Client, url: &str, cond: &str) -> Value {
    b.goto("about:blank").await.unwrap();
    let source = format!(
        r#"(() => {{
        if (location.protocol === 'about:') return;
        const cond = () => {{ {cond} }};
        window.__benchLoad = null;
        // The long animation frames, observed from the document's first moment.
        const frames = [];
        try {{
            new PerformanceObserver((l) => {{ for (const f of l.getEntries()) frames.push(f); }})
                .observe({{ type: 'long-animation-frame', buffered: true }});
        }} catch (_) {{ /* no LoAF in this browser */ }}
        (function tick() {{
            let ok = false;
            try {{ ok = cond(); }} catch (_) {{ ok = false; }}
            if (ok) {{ requestAnimationFrame(() => setTimeout(finish, 0)); return; }}
            if (performance.now() > 20000) {{ window.__benchLoad = {{ timeout: true, href: location.href }}; return; }}
            setTimeout(tick, 5);
        }})();
        // After the next frame was produced.
        function finish() {{
            const ms = performance.now();
            const nav = performance.getEntriesByType('navigation')[0] || {{}};
            const res = performance.getEntriesByType('resource');
            const api = res.filter((r) => new URL(r.name).pathname.startsWith('/v1/'));
            const js = res.find((r) => r.name.endsWith('/ui/app.js')) || {{}};
            // The long animation frames (over 50 ms, Chromium's LoAF entries) up to the
            // rendered frame (their entries arrive after the frame: 50 ms later): their
            // script time, their style and layout time.
            setTimeout(() => {{
                const loaf = {{ script: 0, layout: 0, frames: 0 }};
                for (const f of frames) {{
                    if (f.startTime > ms) continue;
                    loaf.frames += 1;
                    for (const sc of f.scripts || []) loaf.script += sc.duration;
                    if (f.styleAndLayoutStart) loaf.layout += f.startTime + f.duration - f.styleAndLayoutStart;
                }}
                window.__benchLoad = {{
                    ms,
                    loaf_script: loaf.script,
                    loaf_layout: loaf.layout,
                    loaf_frames: loaf.frames,
                    doc: nav.responseEnd || 0,
                    js: js.responseEnd || 0,
                    dcl: nav.domContentLoadedEventEnd || 0,
                    api_start: api.length ? Math.min(...api.map((r) => r.startTime)) : 0,
                    api_end: api.length ? Math.max(...api.map((r) => r.responseEnd)) : 0,
                    api_n: api.length,
                }};
            }}, 50);
        }}
    }})();"#
    );
    let added = cdp(
        b,
        "Page.addScriptToEvaluateOnNewDocument",
        json!({ "source": source }),
    )
    .await;
    b.goto(url).await.unwrap();
    let wait = r#"const done = arguments[arguments.length - 1];
        (function wait() {
            if (window.__benchLoad) { done(window.__benchLoad); return; }
            if (window.__benchLoad === undefined && performance.now() > 20000) { done({ timeout: true, reason: 'the timing script did not run' }); return; }
            setTimeout(wait, 20);
        })();"#;
    let v = b.execute_async(wait, vec![]).await.unwrap();
    cdp(
        b,
        "Page.removeScriptToEvaluateOnNewDocument",
        json!({ "identifier": added["identifier"] }),
    )
    .await;
    assert!(v["timeout"].is_null(), "{url} did not render: {v}");
    v
}

/// Switches the asset page's indicator to `key` and returns the ms until the new trend is
/// drawn (its label names the indicator and it has all the points) and the next frame was
/// produced.
async fn switch_ms(b: &Client, key: &str, name: &str) -> f64 {
    let script = r#"const [key, name, n] = arguments; const done = arguments[arguments.length - 1];
        const t0 = performance.now();
        const sel = document.querySelector('select#indicator');
        sel.value = key;
        sel.dispatchEvent(new Event('change'));
        (function tick() {
            const svg = document.querySelector('svg#trend');
            const ok = svg && (svg.getAttribute('aria-label') || '').startsWith(name + ' trend')
                && svg.getAttribute('data-points') === String(n);
            if (ok) {
                requestAnimationFrame(() => setTimeout(() => done({ ms: performance.now() - t0 }), 0));
                return;
            }
            if (performance.now() - t0 > 20000) { done({ timeout: true }); return; }
            setTimeout(tick, 5);
        })();"#;
    let v = b
        .execute_async(script, vec![json!(key), json!(name), json!(RECORDS)])
        .await
        .unwrap();
    assert!(v["timeout"].is_null(), "switching to {key} timed out");
    v["ms"].as_f64().unwrap()
}

fn median_max(ms: &[f64]) -> (f64, f64) {
    let (_, median) = best_median(ms);
    (median, ms.iter().copied().fold(f64::MIN, f64::max))
}

/// Times `GET path` back to back (`CALLS` times) as the browser asks it; returns the median
/// and max (ms), the bytes received and their content encoding.
async fn time_api(c: &reqwest::Client, base: &str, path: &str) -> (f64, f64, usize, String) {
    let mut ms = Vec::with_capacity(CALLS);
    let mut bytes = 0;
    let mut encoding = String::new();
    for _ in 0..CALLS {
        let t = Instant::now();
        let r = c
            .get(format!("{base}{path}"))
            .header("accept", "*/*")
            .header("accept-encoding", "gzip, deflate, br, zstd")
            .send()
            .await
            .unwrap();
        assert!(r.status().is_success(), "GET {path}: {}", r.status());
        encoding = r
            .headers()
            .get("content-encoding")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("identity")
            .to_string();
        bytes = r.bytes().await.unwrap().len();
        ms.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    let (median, max) = median_max(&ms);
    (median, max, bytes, encoding)
}

/// `MOTORGEAR_BENCH_CPU_THROTTLE`: the renderer's slow-down factor (at least 1), when set.
fn cpu_throttle() -> Option<f64> {
    let v = std::env::var("MOTORGEAR_BENCH_CPU_THROTTLE").ok()?;
    match v.parse::<f64>() {
        Ok(r) if r >= 1.0 && r.is_finite() => Some(r),
        _ => panic!("MOTORGEAR_BENCH_CPU_THROTTLE={v:?}: want a factor of at least 1, e.g. 2"),
    }
}

/// The uncompressed size of `GET path`.
async fn raw_size(c: &reqwest::Client, base: &str, path: &str) -> usize {
    c.get(format!("{base}{path}"))
        .send()
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap()
        .len()
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(run(dir.path()));
}

async fn run(dir: &Path) {
    let s = start(&dir.join("data"));
    let c = reqwest::Client::builder()
        .timeout(Duration::from_secs(120))
        .build()
        .unwrap();
    let t = Instant::now();
    let ids = upload_all(&c, &s.base).await;
    println!(
        "setup: {RECORDS} records of {REVOLUTIONS} revolutions ({} samples) uploaded to {ASSET:?} and analysed in {:.1} s",
        REVOLUTIONS * PERIOD,
        t.elapsed().as_secs_f64()
    );
    // The record page of the newest record (not a baseline one).
    let (job_id, record_id) = ids.last().unwrap().clone();

    let driver = start_driver();
    let b = browser(&driver, json!({"pageLoadStrategy": "eager"})).await;
    if let Some(rate) = cpu_throttle() {
        // DevTools' CPU throttling of the page's renderer (the server keeps this machine's
        // speed). It pauses the renderer in slices, which also delays its network and IPC
        // events, so the page slows down more than `rate` times.
        cdp(
            &b,
            "Emulation.setCPUThrottlingRate",
            json!({ "rate": rate }),
        )
        .await;
        println!("renderer CPU throttled {rate}x (MOTORGEAR_BENCH_CPU_THROTTLE)");
    }
    let base = &s.base;
    let n = RECORDS;
    let pages: Vec<(&str, String, String)> = vec![
        (
            "assets #/",
            format!("{base}/#/"),
            format!("return document.querySelector('table#assets tr[data-asset=\"{ASSET}\"]') !== null;"),
        ),
        (
            "asset #/assets/{asset}",
            format!("{base}/#/assets/{ASSET}"),
            format!(
                "return document.querySelector('svg#trend[data-points=\"{n}\"] path.points-path') !== null \
                 && document.querySelectorAll('table#records tr[data-record]').length === {PAGE_ROWS};"
            ),
        ),
        (
            "record #/assets/{asset}/records/{id}",
            format!("{base}/#/assets/{ASSET}/records/{record_id}"),
            "const imgs = document.querySelectorAll('img.plot'); \
             return document.querySelector('table#indicators') !== null && imgs.length > 0 \
             && Array.from(imgs).every((i) => i.complete && i.naturalWidth > 0);"
                .to_string(),
        ),
        (
            "jobs #/jobs",
            format!("{base}/#/jobs"),
            "return document.querySelectorAll('table#jobs tr[data-job]').length > 0;".to_string(),
        ),
    ];

    // One warm-up load of each page (the browser's first start, the server's first reads).
    for (_, url, cond) in &pages {
        load_ms(&b, url, cond).await;
    }
    let mut rows = Vec::new();
    let mut breakdown = Vec::new();
    for (name, url, cond) in &pages {
        let mut ms = Vec::with_capacity(LOADS);
        let mut timings = Vec::with_capacity(LOADS);
        for _ in 0..LOADS {
            let v = load_ms(&b, url, cond).await;
            ms.push(v["ms"].as_f64().unwrap());
            timings.push(v);
        }
        let (median, max) = median_max(&ms);
        rows.push((name.to_string(), median, max));
        let med = |k: &str| {
            best_median(
                &timings
                    .iter()
                    .map(|v| v[k].as_f64().unwrap_or(0.0))
                    .collect::<Vec<_>>(),
            )
            .1
        };
        breakdown.push((
            name.to_string(),
            [
                med("doc"),
                med("js"),
                med("dcl"),
                med("api_start"),
                med("api_end"),
                median,
                med("loaf_script"),
                med("loaf_layout"),
            ],
            timings[0]["api_n"].as_u64().unwrap_or(0),
        ));
    }
    // Switching the indicator on a loaded asset page, back and forth.
    load_ms(&b, &pages[1].1, &pages[1].2).await;
    let mut ms = Vec::with_capacity(LOADS);
    for i in 0..LOADS {
        let (key, name) = if i % 2 == 0 {
            ("m6a", "M6A")
        } else {
            ("fm4", "FM4")
        };
        ms.push(switch_ms(&b, key, name).await);
    }
    let (median, max) = median_max(&ms);
    rows.push(("asset: switch indicator".to_string(), median, max));
    b.close().await.unwrap();
    drop(driver);

    println!();
    println!(
        "pages, {LOADS} cold loads each (navigation start to rendered and painted), {RECORDS} records:"
    );
    println!(
        "| {:<38} | {:>9} | {:>8} | {:>6} | {:<6} |",
        "page", "median ms", "max ms", "target", "result"
    );
    println!(
        "|{:-<40}|{:->11}|{:->10}|{:->8}|{:-<8}|",
        "", "", "", "", ""
    );
    for (name, median, max) in &rows {
        println!(
            "| {name:<38} | {median:>9.1} | {max:>8.1} | {:>6} | {:<6} |",
            format!("{TARGET_MS:.0} ms"),
            if *median < TARGET_MS { "PASS" } else { "FAIL" }
        );
    }

    println!();
    println!("where the time goes (medians, ms from navigation start; the last two: time in");
    println!("frames over 50 ms (Chromium's long-animation-frame entries), in scripts and in style and layout):");
    println!(
        "| {:<38} | {:>8} | {:>8} | {:>8} | {:>9} | {:>9} | {:>4} | {:>8} | {:>6} | {:>6} |",
        "page",
        "document",
        "app.js",
        "DOM ready",
        "1st API",
        "last API",
        "APIs",
        "rendered",
        "script",
        "layout"
    );
    println!(
        "|{:-<40}|{:->10}|{:->10}|{:->10}|{:->11}|{:->11}|{:->6}|{:->10}|{:->8}|{:->8}|",
        "", "", "", "", "", "", "", "", "", ""
    );
    for (name, t, n) in &breakdown {
        println!(
            "| {name:<38} | {:>8.1} | {:>8.1} | {:>9.1} | {:>9.1} | {:>9.1} | {n:>4} | {:>8.1} | {:>6.1} | {:>6.1} |",
            t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7]
        );
    }

    // The API calls of each page (app.js), as the browser makes them.
    let a = ASSET;
    let all = "fm4,m6a,m8a,kurtosis,na4,fm0,energy_ratio,crest_factor,rms,rms_raw";
    let rec = format!("/v1/assets/{a}/records/{record_id}");
    let one: Value = c
        .get(format!("{base}{rec}"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    // The record's own point of the trend, as the record page asks for it.
    let at = one["measured_at"].as_str().unwrap().to_string();
    let apis: Vec<(&str, String)> = vec![
        ("all", "/".into()),
        ("all", "/ui/app.js".into()),
        ("all", "/ui/style.css".into()),
        ("all", "/v1/auth".into()),
        ("assets, asset, record", "/v1/assets".into()),
        (
            "asset",
            format!("/v1/assets/{a}/records?limit={PAGE_ROWS}&order=desc"),
        ),
        (
            "asset",
            format!("/v1/assets/{a}/trend?indicator=fm4&indicator=m6a&na4=false"),
        ),
        (
            "asset (switch)",
            format!("/v1/assets/{a}/trend?indicator=m6a&indicator=fm4&channel=a1&na4=false"),
        ),
        ("record", rec.clone()),
        ("record", format!("/v1/jobs/{job_id}")),
        (
            "record",
            format!("/v1/assets/{a}/trend?indicator={all}&channel=a1&from={at}&to={at}"),
        ),
        (
            "record",
            format!("{rec}/plot.svg?kind=waveforms&channel=a1"),
        ),
        ("record", format!("{rec}/plot.svg?kind=order&channel=a1")),
        ("jobs", "/v1/jobs?limit=25".into()),
    ];
    println!();
    println!("API calls, {CALLS} each back to back (Accept-Encoding as Chromium):");
    println!(
        "| {:<22} | {:<70} | {:>9} | {:>8} | {:>10} | {:>10} |",
        "page", "GET", "median ms", "max ms", "bytes", "raw bytes"
    );
    println!(
        "|{:-<24}|{:-<72}|{:->11}|{:->10}|{:->12}|{:->12}|",
        "", "", "", "", "", ""
    );
    for (page, path) in &apis {
        let (median, max, bytes, enc) = time_api(&c, base, path).await;
        let raw = raw_size(&c, base, path).await;
        let shown = if path.len() > 70 {
            format!("{}…", &path[..69])
        } else {
            path.clone()
        };
        println!(
            "| {page:<22} | {shown:<70} | {median:>9.2} | {max:>8.2} | {:>10} | {raw:>10} |",
            format!("{bytes} {}", if enc == "identity" { "" } else { &enc }).trim_end()
        );
    }
}
