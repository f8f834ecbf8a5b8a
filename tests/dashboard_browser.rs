//! The dashboard in a real browser: headless Chromium driven over WebDriver (Debian's
//! `chromium` and `chromium-driver`, which `.ci/run` installs), against a real server with
//! tokens and three uploaded records. It signs in, reads the assets page, the asset's trend
//! (three points and the baseline band) and the record page (the order spectrum with its
//! labelled peaks), uploads a record through the form and watches its job finish, checks
//! that a read token sees no write controls and that a `<script>` label shows as text, and
//! that the browser logged no error. Screenshots of each page are saved in the test's
//! temporary directory and their paths printed.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use fantoccini::{Client, Locator};
use serde_json::{json, Value};

use common::browser::{browser, start_driver, Driver};
use common::records::{upload_many, upload_three, SCRIPT_LABEL};
use common::server::Server;

const WRITE: &str = "write-token-0123456789";
const READ: &str = "read-token-0123456789";

/// Runs `js` (an expression's body ending in `return ...`) until it returns a truthy value.
async fn until(b: &Client, what: &str, js: &str) -> Value {
    let start = Instant::now();
    loop {
        let v = b.execute(js, vec![]).await.unwrap();
        let truthy = match &v {
            Value::Null => false,
            Value::Bool(x) => *x,
            Value::Number(n) => n.as_f64() != Some(0.0),
            Value::String(s) => !s.is_empty(),
            _ => true,
        };
        if truthy {
            return v;
        }
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "waited 90 s for {what}; last {v}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn count(b: &Client, css: &str) -> usize {
    b.find_all(Locator::Css(css)).await.unwrap().len()
}

async fn shot(b: &Client, dir: &Path, name: &str) {
    let png = b.screenshot().await.unwrap();
    let path = dir.join(format!("{name}.png"));
    std::fs::write(&path, png).unwrap();
    println!("screenshot: {}", path.display());
}

/// Signs in with `token` from a fresh page.
async fn sign_in(b: &Client, base: &str, token: &str) {
    b.goto(&format!("{base}/#/")).await.unwrap();
    // Signed in already (another token): sign out first, as a user would.
    until(
        b,
        "the page to load",
        "return document.querySelector('#sign-out, form#token-form') !== null",
    )
    .await;
    if let Ok(out) = b.find(Locator::Css("#sign-out")).await {
        out.click().await.unwrap();
    }
    let input = b
        .wait()
        .at_most(Duration::from_secs(30))
        .for_element(Locator::Css("form#token-form input#token"))
        .await
        .unwrap();
    input.send_keys(token).await.unwrap();
    b.find(Locator::Css("form#token-form button[type=submit]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    until(
        b,
        "the assets table",
        "return document.querySelector('table#assets') !== null",
    )
    .await;
}

/// The browser's console entries at level SEVERE (errors) since the last call.
async fn console_errors(driver: &Driver, b: &Client) -> Vec<String> {
    let id = b.session_id().await.unwrap().unwrap();
    let logs: Value = reqwest::Client::new()
        .post(format!("{}/session/{id}/se/log", driver.url))
        .json(&json!({"type": "browser"}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    logs["value"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|e| e["level"] == "SEVERE")
        .map(|e| e["message"].as_str().unwrap_or("").to_string())
        .collect()
}

fn token_client(token: &str) -> reqwest::Client {
    let mut h = reqwest::header::HeaderMap::new();
    h.insert("authorization", format!("Bearer {token}").parse().unwrap());
    reqwest::Client::builder()
        .default_headers(h)
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_in_headless_chromium() {
    let dir = tempfile::tempdir().unwrap();
    // Screenshots outlive the test, for a person to look at.
    let shots = std::env::temp_dir().join(format!("motorgear-dashboard-{}", std::process::id()));
    std::fs::create_dir_all(&shots).unwrap();
    let tokens = format!("write:{WRITE},read:{READ}");
    let s = Server::start(dir.path(), &[], &[("MOTORGEAR_TOKENS", &tokens)]);
    let c = token_client(WRITE);
    let ids = upload_three(&c, &s, "gearbox-7").await;
    // An asset with more points than the trend draws as circles (app.js DENSE_POINTS).
    let dense = upload_many(&c, &s, "gearbox-dense", 301).await;
    let driver = start_driver();
    let b = browser(&driver, json!({"goog:loggingPrefs": {"browser": "ALL"}})).await;
    let base = s.url("");

    // Assets: the token prompt, then the asset with its status.
    sign_in(&b, &base, WRITE).await;
    until(
        &b,
        "the asset's row",
        "return document.querySelector('tr[data-asset=\"gearbox-7\"] td[class*=\"status-\"]') !== null",
    )
    .await;
    shot(&b, &shots, "assets").await;

    // Asset: three points, the band, the records table with the label as text.
    b.goto(&format!("{base}/#/assets/gearbox-7")).await.unwrap();
    until(
        &b,
        "three trend points",
        "return document.querySelectorAll('svg#trend circle.point').length === 3",
    )
    .await;
    assert_eq!(count(&b, "svg#trend circle.point.baseline").await, 2);
    assert!(
        count(&b, "svg#trend rect.band").await >= 1,
        "the baseline band"
    );
    assert_eq!(count(&b, "table#records tr[data-record]").await, 3);
    let label = b
        .execute(
            &format!(
                "return document.querySelector('tr[data-record=\"{}\"] td.col-label').textContent",
                ids[2]
            ),
            vec![],
        )
        .await
        .unwrap();
    assert!(
        label.as_str().unwrap().contains(SCRIPT_LABEL),
        "the label as text: {label}"
    );
    let scripts = b
        .execute(
            "return document.querySelectorAll('main script').length",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(scripts, json!(0));
    // The upload form comes once the trend and the table are drawn.
    until(
        &b,
        "the upload form",
        "return document.querySelectorAll('form#upload').length === 1",
    )
    .await;
    assert_eq!(count(&b, "button.baseline-toggle").await, 3);
    assert_eq!(count(&b, "button.delete").await, 3);
    shot(&b, &shots, "asset").await;

    // The records table's pages (two rows a page from the address): newest first, then the
    // older page; the trend still has every point.
    b.goto(&format!("{base}/#/assets/gearbox-7?rows=2"))
        .await
        .unwrap();
    until(
        &b,
        "the first page of two rows",
        "const p = document.querySelector('#records-position'); return p !== null && p.textContent === '1–2 of 3' && document.querySelectorAll('table#records tr[data-record]').length === 2",
    )
    .await;
    assert_eq!(count(&b, "svg#trend[data-points=\"3\"]").await, 1);
    let first_row = format!("table#records tr[data-record=\"{}\"]", ids[2]);
    assert_eq!(count(&b, &first_row).await, 1, "the newest record first");
    b.find(Locator::Css("button#records-older"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    until(
        &b,
        "the older page",
        "const p = document.querySelector('#records-position'); return p !== null && p.textContent === '3–3 of 3'",
    )
    .await;
    let oldest = format!("table#records tr[data-record=\"{}\"]", ids[0]);
    assert_eq!(
        count(&b, &oldest).await,
        1,
        "the oldest record on the last page"
    );
    assert_eq!(count(&b, "table#records tr[data-record]").await, 1);
    assert_eq!(count(&b, "button#records-older[disabled]").await, 1);
    shot(&b, &shots, "asset-page-2").await;

    // A long history: the points as paths, not one element each; the first page of the
    // table; the keyboard walks the points (the plot takes the focus, the arrows move, Enter
    // opens the record).
    b.goto(&format!("{base}/#/assets/gearbox-dense"))
        .await
        .unwrap();
    until(
        &b,
        "the dense trend and the first page",
        "const p = document.querySelector('#records-position'); return document.querySelector('svg#trend[data-points=\"301\"] path.points-path.baseline') !== null && p !== null && p.textContent === '1–25 of 301'",
    )
    .await;
    assert_eq!(count(&b, "svg#trend circle.point").await, 0);
    assert_eq!(count(&b, "table#records tr[data-record]").await, 25);
    let tip = "return document.querySelector('#trend-tooltip').hidden ? '' : document.querySelector('#trend-tooltip .tt-title').textContent";
    b.execute("document.querySelector('svg#trend').focus()", vec![])
        .await
        .unwrap();
    assert_eq!(b.execute(tip, vec![]).await.unwrap(), json!("short 300"));
    let plot = b.active_element().await.unwrap();
    plot.send_keys("\u{E012}").await.unwrap(); // ArrowLeft
    assert_eq!(b.execute(tip, vec![]).await.unwrap(), json!("short 299"));
    shot(&b, &shots, "asset-dense").await;
    plot.send_keys("\u{E007}").await.unwrap(); // Enter
    until(
        &b,
        "the record of the point",
        &format!(
            "return location.hash === '#/assets/gearbox-dense/records/{}'",
            dense[299]
        ),
    )
    .await;

    // Record: the order spectrum drawn, its labelled peaks listed.
    b.goto(&format!("{base}/#/assets/gearbox-7/records/{}", ids[2]))
        .await
        .unwrap();
    until(
        &b,
        "the order spectrum",
        "const i = document.querySelector('img.plot[data-kind=\"order\"]'); return i !== null && i.complete && i.naturalWidth > 0",
    )
    .await;
    until(
        &b,
        "the waveforms",
        "const i = document.querySelector('img.plot[data-kind=\"waveforms\"]'); return i !== null && i.complete && i.naturalWidth > 0",
    )
    .await;
    let peaks = until(
        &b,
        "the peaks table",
        "return Array.from(document.querySelectorAll('table#peaks tbody tr')).map(r => r.textContent).join('\\n')",
    )
    .await;
    assert!(peaks.as_str().unwrap().contains("160"), "{peaks}");
    assert!(count(&b, "table#indicators tr[data-indicator=\"fm4\"]").await == 1);
    b.execute("window.scrollTo(0, 0); return true;", vec![])
        .await
        .unwrap();
    shot(&b, &shots, "record").await;

    // Upload through the form: the job's progress until it has succeeded.
    b.goto(&format!("{base}/#/assets/gearbox-7")).await.unwrap();
    let file = b
        .wait()
        .at_most(Duration::from_secs(30))
        .for_element(Locator::Css("form#upload input[type=file][name=file]"))
        .await
        .unwrap();
    file.send_keys(&common::data("gfd_broken_tooth_30hz_load0.csv"))
        .await
        .unwrap();
    for (name, value) in [("signal", "a1"), ("period_samples", "2151")] {
        b.find(Locator::Css(&format!("form#upload [name=\"{name}\"]")))
            .await
            .unwrap()
            .send_keys(value)
            .await
            .unwrap();
    }
    b.find(Locator::Css("form#upload [type=submit]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let status = until(
        &b,
        "the uploaded record's job to end",
        "const t = (document.querySelector('#upload-status') || {}).textContent || ''; return /(succeeded|failed.*|cancelled)\\s*$/.test(t.trim()) ? t : ''",
    )
    .await;
    assert!(
        status.as_str().unwrap().trim_end().ends_with("succeeded"),
        "{status}"
    );
    until(
        &b,
        "the fourth point",
        "return document.querySelectorAll('svg#trend circle.point').length === 4",
    )
    .await;
    shot(&b, &shots, "upload").await;

    // A campaign: its tables, and its scenario jobs, each linking back to it.
    let r = c
        .post(s.url("/v1/campaigns"))
        .json(&json!({"presets": ["g0", "g25"], "duration_s": 0.4}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let campaign = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    b.goto(&format!("{base}/#/jobs/{campaign}")).await.unwrap();
    until(
        &b,
        "the campaign's tables",
        "return document.querySelector('#campaign-result table#campaign-decoupled') !== null",
    )
    .await;
    shot(&b, &shots, "campaign").await;
    b.find(Locator::Css("a#job-children"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    until(
        &b,
        "the campaign's scenario jobs",
        "return document.querySelector('#jobs-parent') !== null && document.querySelectorAll('table#jobs tr[data-job]').length === 2",
    )
    .await;
    let kinds = b
        .execute(
            "return [...document.querySelectorAll('table#jobs tr[data-job] td:nth-child(2)')].map((td) => td.textContent)",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(kinds, json!(["campaign-scenario", "campaign-scenario"]));
    shot(&b, &shots, "campaign-jobs").await;
    b.find(Locator::Css("table#jobs tr[data-job] a.view"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let parent = until(
        &b,
        "the scenario job's campaign link",
        "const a = document.querySelector('a#job-parent'); return a && a.getAttribute('href')",
    )
    .await;
    assert_eq!(parent, json!(format!("#/jobs/{campaign}")));

    // Jobs: the queue.
    b.goto(&format!("{base}/#/jobs")).await.unwrap();
    until(
        &b,
        "the jobs table",
        "return document.querySelectorAll('table#jobs tr[data-job]').length >= 4",
    )
    .await;
    assert_eq!(count(&b, "form#simulate").await, 1);
    shot(&b, &shots, "jobs").await;
    let errors = console_errors(&driver, &b).await;
    assert!(errors.is_empty(), "console errors: {errors:#?}");

    // A read token: the same pages without a single write control.
    sign_in(&b, &base, READ).await;
    b.goto(&format!("{base}/#/assets/gearbox-7")).await.unwrap();
    until(
        &b,
        "the read-only records table",
        "return document.querySelectorAll('table#records tr[data-record]').length === 4",
    )
    .await;
    for css in ["form#upload", "button.baseline-toggle", "button.delete"] {
        assert_eq!(count(&b, css).await, 0, "{css} for a read token");
    }
    shot(&b, &shots, "asset-read-token").await;
    b.goto(&format!("{base}/#/jobs")).await.unwrap();
    until(
        &b,
        "the jobs table",
        "return document.querySelectorAll('table#jobs tr[data-job]').length >= 4",
    )
    .await;
    for css in ["form#simulate", "form#campaign", "button.cancel"] {
        assert_eq!(count(&b, css).await, 0, "{css} for a read token");
    }
    let errors = console_errors(&driver, &b).await;
    assert!(errors.is_empty(), "console errors: {errors:#?}");
    b.close().await.unwrap();
}
