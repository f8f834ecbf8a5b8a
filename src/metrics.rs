//! Service metrics in the OpenMetrics text format (through `prometheus-client`): HTTP
//! request latencies per route, job run durations per kind and outcome, the writes of job
//! outcomes that the store refused, connections, the build, and (read from the store at
//! scrape time, see [`Snapshot`]) jobs by state and each asset's latest indicator values
//! with their IRatio, so Prometheus or Grafana can alert on a threshold.
//!
//! Cardinality: the HTTP labels are bounded by the router (methods outside the standard set
//! count as `OTHER`, unmatched paths as `unmatched`); the indicator gauges hold one series per
//! (asset, channel, indicator) for at most `serve --metrics-max-assets` assets (in name
//! order; `motorgear_indicator_assets_omitted` counts the others), each the latest record's
//! value only, so a long history adds nothing.

use std::sync::atomic::{AtomicI64, AtomicU64};

use prometheus_client::encoding::text::{encode_eof, encode_registry};
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::metrics::info::Info;
use prometheus_client::registry::Registry;

/// The content type of [`Metrics::render`]'s text.
pub const CONTENT_TYPE: &str = "application/openmetrics-text; version=1.0.0; charset=utf-8";

/// Upper bounds (seconds) of the latency histogram buckets.
const BUCKETS: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 10.0, 60.0,
];

fn latency_histogram() -> Histogram {
    Histogram::new(BUCKETS)
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct HttpLabels {
    method: &'static str,
    route: String,
    status: u16,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct JobLabels {
    kind: String,
    outcome: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct StoreWriteLabels {
    op: &'static str,
}

/// A write of a job attempt's outcome, named in `motorgear_store_write_failures_total`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutcomeWrite {
    /// The completion with its result.
    Complete,
    /// A failure for good.
    Fail,
    /// A failure with a retry after the backoff.
    Retry,
    /// The cancellation a user asked for.
    Cancel,
    /// The release of a job stopped at shutdown.
    Release,
}

impl OutcomeWrite {
    /// Every write, so each series exists (at 0) from the start: an alert on its rate then
    /// needs no special case for a series that appears only with the first failure.
    pub const ALL: [OutcomeWrite; 5] = [
        OutcomeWrite::Complete,
        OutcomeWrite::Fail,
        OutcomeWrite::Retry,
        OutcomeWrite::Cancel,
        OutcomeWrite::Release,
    ];

    /// The `op` label.
    pub fn name(self) -> &'static str {
        match self {
            OutcomeWrite::Complete => "complete",
            OutcomeWrite::Fail => "fail",
            OutcomeWrite::Retry => "retry",
            OutcomeWrite::Cancel => "cancel",
            OutcomeWrite::Release => "release",
        }
    }
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct BuildLabels {
    version: &'static str,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct StateLabels {
    state: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct IndicatorLabels {
    asset: String,
    channel: String,
    indicator: &'static str,
}

/// One indicator of an asset's channel: its latest record's value and IRatio (%).
#[derive(Debug, Clone, PartialEq)]
pub struct IndicatorSample {
    /// Asset name.
    pub asset: String,
    /// Channel (signal column).
    pub channel: String,
    /// Indicator key (`fm4`, `m6a`, ...).
    pub indicator: &'static str,
    /// The latest record's value.
    pub value: f64,
    /// Its IRatio against the asset's baseline (%), when defined.
    pub iratio_percent: Option<f64>,
}

/// What the store says at scrape time.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    /// Jobs per state.
    pub jobs_by_state: Vec<(String, i64)>,
    /// The latest indicators of the exported assets.
    pub indicators: Vec<IndicatorSample>,
    /// Assets left out by the export limit.
    pub assets_omitted: i64,
}

/// The registry of the process-lifetime metrics.
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    http: Family<HttpLabels, Histogram, fn() -> Histogram>,
    jobs: Family<JobLabels, Histogram, fn() -> Histogram>,
    /// Connections open now.
    pub connections_open: Gauge<i64, AtomicI64>,
    /// Connections answered 503 for being over `--max-connections`.
    pub connections_refused: Counter<u64, AtomicU64>,
    store_write_failures: Family<StoreWriteLabels, Counter<u64, AtomicU64>>,
}

impl Default for Metrics {
    fn default() -> Self {
        let mut registry = Registry::with_prefix("motorgear");
        let http: Family<HttpLabels, Histogram, fn() -> Histogram> =
            Family::new_with_constructor(latency_histogram);
        let jobs: Family<JobLabels, Histogram, fn() -> Histogram> =
            Family::new_with_constructor(latency_histogram);
        let connections_open = Gauge::<i64, AtomicI64>::default();
        let connections_refused = Counter::<u64, AtomicU64>::default();
        let store_write_failures = Family::<StoreWriteLabels, Counter<u64, AtomicU64>>::default();
        for op in OutcomeWrite::ALL {
            // Creating the series is all this needs (the guard only holds the family's lock).
            drop(store_write_failures.get_or_create(&StoreWriteLabels { op: op.name() }));
        }
        registry.register(
            "build",
            "The running build",
            Info::new(BuildLabels {
                version: env!("CARGO_PKG_VERSION"),
            }),
        );
        registry.register(
            "http_request_seconds",
            "HTTP request latency by method, route and status",
            http.clone(),
        );
        registry.register(
            "job_run_seconds",
            "Run time of job attempts by kind and outcome",
            jobs.clone(),
        );
        registry.register(
            "connections_open",
            "HTTP connections open",
            connections_open.clone(),
        );
        registry.register(
            "connections_refused",
            "Connections answered 503 over --max-connections",
            connections_refused.clone(),
        );
        registry.register(
            "store_write_failures",
            "Writes of a job attempt's outcome that the store refused, by operation",
            store_write_failures.clone(),
        );
        Metrics {
            registry,
            http,
            jobs,
            connections_open,
            connections_refused,
            store_write_failures,
        }
    }
}

/// The methods recorded by name; any other (a client may send any token) counts as `OTHER`,
/// so the label set stays bounded.
fn method_label(method: &str) -> &'static str {
    match method {
        "GET" => "GET",
        "HEAD" => "HEAD",
        "POST" => "POST",
        "PUT" => "PUT",
        "PATCH" => "PATCH",
        "DELETE" => "DELETE",
        "OPTIONS" => "OPTIONS",
        _ => "OTHER",
    }
}

impl Metrics {
    /// Records one HTTP request.
    pub fn observe_http(&self, method: &str, route: &str, status: u16, seconds: f64) {
        let labels = HttpLabels {
            method: method_label(method),
            route: route.to_string(),
            status,
        };
        self.http.get_or_create(&labels).observe(seconds);
    }

    /// Records one job attempt's run time.
    pub fn observe_job(&self, kind: &str, outcome: &str, seconds: f64) {
        let labels = JobLabels {
            kind: kind.to_string(),
            outcome: outcome.to_string(),
        };
        self.jobs.get_or_create(&labels).observe(seconds);
    }

    /// Counts a write of an attempt's outcome that the store refused.
    pub fn store_write_failed(&self, op: OutcomeWrite) {
        self.store_write_failures
            .get_or_create(&StoreWriteLabels { op: op.name() })
            .inc();
    }

    /// How many writes of `op` the store refused so far.
    #[cfg(test)]
    pub(crate) fn store_write_failures(&self, op: OutcomeWrite) -> u64 {
        self.store_write_failures
            .get_or_create(&StoreWriteLabels { op: op.name() })
            .get()
    }

    /// Renders everything: the process metrics, then the store's [`Snapshot`] (a registry
    /// of its own, built for this scrape, so concurrent scrapes never see each other's).
    pub fn render(&self, snap: &Snapshot) -> String {
        let scrape = snapshot_registry(snap);
        let mut out = String::new();
        // Writing to a String cannot fail.
        let _ = encode_registry(&mut out, &self.registry);
        let _ = encode_registry(&mut out, &scrape);
        let _ = encode_eof(&mut out);
        out
    }
}

/// The scrape-time gauges.
fn snapshot_registry(snap: &Snapshot) -> Registry {
    let mut r = Registry::with_prefix("motorgear");
    let jobs = Family::<StateLabels, Gauge>::default();
    let mut depth = 0;
    for (state, n) in &snap.jobs_by_state {
        jobs.get_or_create(&StateLabels {
            state: state.clone(),
        })
        .set(*n);
        if state == "queued" {
            depth = *n;
        }
    }
    r.register("jobs", "Jobs in the store by state", jobs);
    let queue = Gauge::<i64, AtomicI64>::default();
    queue.set(depth);
    r.register("queue_depth", "Jobs waiting to run", queue);
    let value = Family::<IndicatorLabels, Gauge<f64, AtomicU64>>::default();
    let iratio = Family::<IndicatorLabels, Gauge<f64, AtomicU64>>::default();
    for s in &snap.indicators {
        let labels = IndicatorLabels {
            asset: s.asset.clone(),
            channel: s.channel.clone(),
            indicator: s.indicator,
        };
        value.get_or_create(&labels).set(s.value);
        if let Some(p) = s.iratio_percent {
            iratio.get_or_create(&labels).set(p);
        }
    }
    r.register(
        "indicator",
        "The latest record's indicator value per asset, channel and indicator",
        value,
    );
    r.register(
        "indicator_iratio_percent",
        "IRatio (%) of the latest record's indicator against the asset's baseline",
        iratio,
    );
    let omitted = Gauge::<i64, AtomicI64>::default();
    omitted.set(snap.assets_omitted);
    r.register(
        "indicator_assets_omitted",
        "Assets whose indicators are not exported (over --metrics-max-assets)",
        omitted,
    );
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_openmetrics_text() {
        let m = Metrics::default();
        m.observe_http("GET", "/v1/jobs/{id}", 200, 0.003);
        m.observe_job("analyze", "succeeded", 0.2);
        m.connections_refused.inc();
        m.store_write_failed(OutcomeWrite::Complete);
        let snap = Snapshot {
            jobs_by_state: vec![("queued".into(), 3), ("running".into(), 1)],
            indicators: vec![IndicatorSample {
                asset: "gb-1".into(),
                channel: "a1".into(),
                indicator: "fm4",
                value: 4.5,
                iratio_percent: Some(-24.0),
            }],
            assets_omitted: 0,
        };
        let text = m.render(&snap);
        assert!(text.contains("motorgear_queue_depth 3"), "{text}");
        for (le, n) in [("0.005", 1), ("0.0025", 0)] {
            let bucket = format!("motorgear_http_request_seconds_bucket{{le=\"{le}\",method=\"GET\",route=\"/v1/jobs/{{id}}\",status=\"200\"}} {n}\n");
            assert!(text.contains(&bucket), "{bucket} in {text}");
        }
        assert!(text
            .contains("motorgear_job_run_seconds_count{kind=\"analyze\",outcome=\"succeeded\"} 1"));
        assert!(text.contains("motorgear_connections_open 0"));
        assert!(text.contains("motorgear_connections_refused_total 1"));
        assert!(text.contains("motorgear_store_write_failures_total{op=\"complete\"} 1"));
        assert!(text.contains("motorgear_store_write_failures_total{op=\"release\"} 0"));
        assert!(text.contains("motorgear_build_info{version=\""));
        assert!(text
            .contains("motorgear_indicator{asset=\"gb-1\",channel=\"a1\",indicator=\"fm4\"} 4.5"));
        assert!(text.contains("motorgear_indicator_iratio_percent{asset=\"gb-1\",channel=\"a1\",indicator=\"fm4\"} -24.0"));
        assert!(text.ends_with("# EOF\n"));
        // Made-up methods share one label.
        let many = Metrics::default();
        for i in 0..100 {
            many.observe_http(&format!("M{i}"), "unmatched", 405, 0.001);
        }
        let text = many.render(&Snapshot::default());
        assert_eq!(text.matches("_count{method=\"OTHER\"").count(), 1, "{text}");
    }
}
