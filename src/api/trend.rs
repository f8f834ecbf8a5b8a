//! An asset's fault trend: `GET /v1/assets/{asset}/trend` (JSON, or CSV with `format=csv`)
//! and `GET /v1/assets/{asset}/trend.svg`. The whole history is evaluated (NA4 over it, the
//! IRatio of every record against the current baseline mean); `from` and `to` only select
//! which records are returned.

use axum::extract::{Path, RawQuery, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::Json;
use std::collections::BTreeMap;

use serde::Serialize;

use crate::analysis::trend::{evaluate, EvaluatedHistory};
use crate::diagnostics::indicators::{indicator_name, INDICATOR_KEYS};
use crate::jobs::asset_history::history_entry;
use crate::plot::{render_trend, Size, TrendAxis, TrendPlot, TrendPoint};
use crate::store::HistoryPoint;

use super::asset_name::check_asset;
use super::problem::Problem;
use super::state::AppState;
use super::time_format::{parse_time, rfc3339};

/// What a trend request asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct TrendRequest {
    /// Indicator keys, in the order asked.
    pub indicators: Vec<&'static str>,
    /// Signal column (default: the asset's first analysed one).
    pub channel: Option<String>,
    /// First measurement time returned (ms).
    pub from: Option<i64>,
    /// Last measurement time returned (ms).
    pub to: Option<i64>,
    /// CSV instead of JSON.
    pub csv: bool,
    /// The JSON's `na4` series (`na4=false` leaves it out: a dashboard drawing the points
    /// does not read it, and on a long history it is a quarter of the answer).
    pub na4: bool,
}

fn indicator_key(v: &str) -> Result<&'static str, Problem> {
    INDICATOR_KEYS
        .iter()
        .find(|k| **k == v)
        .copied()
        .ok_or_else(|| {
            Problem::bad_request(format!(
                "indicator must be one of {}, got {v:?}",
                INDICATOR_KEYS.join(", ")
            ))
            .field("indicator")
        })
}

/// Parses the query: `indicator` (repeatable or comma-separated), `channel`, `from`, `to`,
/// `format` (`json`, `csv`) and `na4` (`true`, `false`), the last two not for the plot.
pub fn parse_trend_query(raw: &str, plot: bool) -> Result<TrendRequest, Problem> {
    let pairs: Vec<(String, String)> = serde_urlencoded::from_str(raw)
        .map_err(|e| Problem::bad_request(format!("malformed query string: {e}")))?;
    let mut r = TrendRequest {
        indicators: Vec::new(),
        channel: None,
        from: None,
        to: None,
        csv: false,
        na4: true,
    };
    for (k, v) in &pairs {
        match k.as_str() {
            "indicator" => {
                for part in v.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                    let key = indicator_key(part)?;
                    if !r.indicators.contains(&key) {
                        r.indicators.push(key);
                    }
                }
            }
            "channel" => r.channel = Some(v.clone()),
            "from" => r.from = Some(parse_time("from", v).map_err(|m| bad(m, "from"))?),
            "to" => r.to = Some(parse_time("to", v).map_err(|m| bad(m, "to"))?),
            "format" if !plot => {
                r.csv = match v.as_str() {
                    "json" => false,
                    "csv" => true,
                    other => {
                        return Err(bad(
                            format!("format must be json or csv, got {other:?}"),
                            "format",
                        ))
                    }
                }
            }
            "na4" if !plot => {
                r.na4 = match v.as_str() {
                    "true" => true,
                    "false" => false,
                    other => {
                        return Err(bad(
                            format!("na4 must be true or false, got {other:?}"),
                            "na4",
                        ))
                    }
                }
            }
            other => return Err(bad(format!("unknown parameter {other:?}"), other)),
        }
    }
    if r.indicators.is_empty() {
        return Err(bad(
            format!("give an indicator: {}", INDICATOR_KEYS.join(", ")),
            "indicator",
        ));
    }
    if plot && r.indicators.len() > 1 {
        return Err(bad("a trend plot shows one indicator", "indicator"));
    }
    if let (Some(a), Some(b)) = (r.from, r.to) {
        if a > b {
            return Err(bad("from is after to", "from"));
        }
    }
    Ok(r)
}

fn bad(detail: impl Into<String>, field: &str) -> Problem {
    Problem::bad_request(detail).field(field.to_string())
}

/// One channel's history, evaluated.
pub struct ChannelTrend {
    /// The channel.
    pub channel: String,
    /// Every analysed channel of the asset, in the order of their first appearance.
    pub channels: Vec<String>,
    /// Its analysed records in measurement order.
    pub history: Vec<HistoryPoint>,
    /// NA4, baseline statistics.
    pub evaluated: EvaluatedHistory,
}

/// Loads and evaluates a channel of an asset (None when nothing was analysed yet).
pub async fn load_trend(
    state: &AppState,
    asset: &str,
    channel: Option<&str>,
) -> Result<Option<ChannelTrend>, Problem> {
    if !state.store.asset_exists(asset).await? {
        return Err(Problem::not_found(format!("no asset {asset:?}")));
    }
    let channels = state.store.asset_channels(asset).await?;
    let channel = match channel {
        Some(c) if channels.iter().any(|x| x == c) => c.to_string(),
        Some(c) => {
            return Err(Problem::not_found(format!(
                "asset {asset:?} has no analysed channel {c:?} (it has {channels:?})"
            ))
            .field("channel"))
        }
        None => match channels.first() {
            Some(c) => c.clone(),
            None => return Ok(None),
        },
    };
    let history = state.store.history(asset, &channel).await?;
    let entries: Vec<_> = history.iter().map(history_entry).collect();
    let evaluated = evaluate(&entries);
    Ok(Some(ChannelTrend {
        channel,
        channels,
        history,
        evaluated,
    }))
}

impl ChannelTrend {
    /// The records within [from, to], with their evaluated indicators.
    fn selected<'a>(
        &'a self,
        r: &'a TrendRequest,
    ) -> impl Iterator<
        Item = (
            &'a HistoryPoint,
            &'a crate::diagnostics::indicators::Indicators,
        ),
    > + 'a {
        self.history
            .iter()
            .zip(&self.evaluated.indicators)
            .filter(move |(p, _)| {
                r.from.is_none_or(|f| p.measured_at >= f) && r.to.is_none_or(|t| p.measured_at <= t)
            })
    }

    fn baseline_json(&self, key: &str) -> BaselineJson {
        let stats = self.evaluated.baseline.get(key).copied();
        BaselineJson {
            count: stats.map(|s| s.count),
            mean: stats.and_then(|s| s.mean),
            records: self.evaluated.baseline_records,
            std: stats.and_then(|s| s.std),
        }
    }
}

// The trend's JSON, serialized straight from the evaluated history (no intermediate `Value`
// tree, a few thousand map inserts fewer per request). Fields in alphabetical order, the
// order `serde_json`'s maps give, so the answer is the same text as with `json!`.

#[derive(Serialize)]
struct BaselineJson {
    count: Option<usize>,
    mean: Option<f64>,
    records: usize,
    std: Option<f64>,
}

#[derive(Serialize)]
struct PointJson<'a> {
    baseline: bool,
    iratio_percent: Option<f64>,
    iratio_undefined: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    iratios_percent: Option<BTreeMap<&'static str, Option<f64>>>,
    label: Option<&'a str>,
    measured_at: String,
    record_id: &'a str,
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    values: Option<BTreeMap<&'static str, Option<f64>>>,
}

#[derive(Serialize)]
struct Na4Json<'a> {
    measured_at: String,
    record_id: &'a str,
    value: Option<f64>,
}

#[derive(Serialize)]
struct TrendJson<'a> {
    asset: &'a str,
    baseline: BaselineJson,
    baselines: BTreeMap<&'static str, BaselineJson>,
    /// Null when the asset has no analysed channel.
    channel: Option<&'a str>,
    channels: &'a [String],
    indicator: &'static str,
    indicators: &'a [&'static str],
    /// Left out with `na4=false`.
    #[serde(skip_serializing_if = "Option::is_none")]
    na4: Option<Vec<Na4Json<'a>>>,
    points: Vec<PointJson<'a>>,
}

fn trend_json(asset: &str, r: &TrendRequest, t: Option<&ChannelTrend>) -> Response {
    let first = r.indicators[0];
    let Some(t) = t else {
        // An asset with no analysed channel.
        return Json(TrendJson {
            asset,
            baseline: BaselineJson {
                count: Some(0),
                mean: None,
                records: 0,
                std: None,
            },
            baselines: BTreeMap::new(),
            channel: None,
            channels: &[],
            indicator: first,
            indicators: &r.indicators,
            na4: r.na4.then(Vec::new),
            points: Vec::new(),
        })
        .into_response();
    };
    let many = r.indicators.len() > 1;
    let points: Vec<PointJson> = t
        .selected(r)
        .map(|(p, ind)| {
            // Only the indicators asked for, not all ten with a reason text for each
            // undefined one: a thousand points per request.
            let per = |k: &str| t.evaluated.iratio(k, ind).ok();
            let firsts = t.evaluated.iratio(first, ind);
            PointJson {
                baseline: p.baseline,
                iratio_percent: firsts.ok(),
                iratio_undefined: firsts.err().map(|why| why.to_string()),
                iratios_percent: many.then(|| r.indicators.iter().map(|k| (*k, per(k))).collect()),
                label: p.label.as_deref(),
                measured_at: rfc3339(p.measured_at),
                record_id: &p.record_id,
                value: ind.get(first),
                values: many.then(|| r.indicators.iter().map(|k| (*k, ind.get(k))).collect()),
            }
        })
        .collect();
    let na4: Option<Vec<Na4Json>> = r.na4.then(|| {
        t.selected(r)
            .map(|(p, ind)| Na4Json {
                measured_at: rfc3339(p.measured_at),
                record_id: &p.record_id,
                value: ind.na4,
            })
            .collect()
    });
    Json(TrendJson {
        asset,
        baseline: t.baseline_json(first),
        baselines: r
            .indicators
            .iter()
            .map(|k| (*k, t.baseline_json(k)))
            .collect(),
        channel: Some(&t.channel),
        channels: &t.channels,
        indicator: first,
        indicators: &r.indicators,
        na4,
        points,
    })
    .into_response()
}

/// The trend as CSV: one row per record, each indicator's value and IRatio.
fn trend_csv(r: &TrendRequest, t: Option<&ChannelTrend>) -> String {
    let mut out = String::from("measured_at,record_id,channel,baseline");
    for k in &r.indicators {
        out.push_str(&format!(",{k},{k}_iratio_percent"));
    }
    out.push('\n');
    let Some(t) = t else {
        return out;
    };
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for (p, ind) in t.selected(r) {
        out.push_str(&format!(
            "{},{},{},{}",
            rfc3339(p.measured_at),
            p.record_id,
            t.channel,
            p.baseline
        ));
        for k in &r.indicators {
            out.push_str(&format!(
                ",{},{}",
                cell(ind.get(k)),
                cell(t.evaluated.iratio(k, ind).ok())
            ));
        }
        out.push('\n');
    }
    out
}

/// `GET /v1/assets/{asset}/trend`.
pub async fn trend(
    State(state): State<AppState>,
    Path(asset): Path<String>,
    RawQuery(q): RawQuery,
) -> Result<Response, Problem> {
    check_asset(&asset)?;
    let r = parse_trend_query(q.as_deref().unwrap_or(""), false)?;
    let t = load_trend(&state, &asset, r.channel.as_deref()).await?;
    if r.csv {
        return Ok((
            [(header::CONTENT_TYPE, "text/csv; charset=utf-8")],
            trend_csv(&r, t.as_ref()),
        )
            .into_response());
    }
    Ok(trend_json(&asset, &r, t.as_ref()))
}

/// `GET /v1/assets/{asset}/trend.svg`.
pub async fn trend_svg(
    State(state): State<AppState>,
    Path(asset): Path<String>,
    RawQuery(q): RawQuery,
) -> Result<Response, Problem> {
    check_asset(&asset)?;
    let r = parse_trend_query(q.as_deref().unwrap_or(""), true)?;
    let key = r.indicators[0];
    let Some(t) = load_trend(&state, &asset, r.channel.as_deref()).await? else {
        return Err(Problem::conflict(format!(
            "asset {asset:?} has no analysed record yet"
        )));
    };
    let stats = t.evaluated.baseline.get(key).copied();
    let plot = TrendPlot {
        title: format!("{asset} · {}", t.channel),
        indicator: indicator_name(key).to_string(),
        axis: TrendAxis::MeasuredAt,
        points: t
            .selected(&r)
            .map(|(p, ind)| TrendPoint {
                x: p.measured_at as f64,
                value: ind.get(key),
                baseline: p.baseline,
            })
            .collect(),
        baseline_mean: stats.and_then(|s| s.mean),
        baseline_std: stats.and_then(|s| s.std),
        size: Size::default(),
    };
    super::plots::svg_response(tokio::task::spawn_blocking(move || render_trend(&plot)).await)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trend of an asset without an analysed channel is the text of the `json!` map it
    /// was built as (keys sorted).
    #[tokio::test]
    async fn empty_trend_is_the_text_it_was() {
        let r = TrendRequest {
            indicators: vec!["fm4", "rms"],
            channel: None,
            from: None,
            to: None,
            csv: false,
            na4: true,
        };
        let body = trend_json("gb-1", &r, None).into_body();
        let text = axum::body::to_bytes(body, 1 << 16).await.unwrap();
        let before = serde_json::json!({
            "asset": "gb-1", "indicator": "fm4", "indicators": r.indicators, "channel": null, "channels": [],
            "points": [], "na4": [],
            "baseline": { "count": 0, "mean": null, "std": null, "records": 0 },
            "baselines": {},
        });
        assert_eq!(text, serde_json::to_vec(&before).unwrap());
        // Without the NA4 series the member is absent, not an empty list.
        let r = TrendRequest { na4: false, ..r };
        let body = trend_json("gb-1", &r, None).into_body();
        let v: serde_json::Value =
            serde_json::from_slice(&axum::body::to_bytes(body, 1 << 16).await.unwrap()).unwrap();
        assert!(
            v.get("na4").is_none() && v["points"] == serde_json::json!([]),
            "{v}"
        );
    }

    #[test]
    fn trend_queries() {
        let r =
            parse_trend_query("indicator=fm4&indicator=m6a,kurtosis&channel=a1", false).unwrap();
        assert_eq!(r.indicators, vec!["fm4", "m6a", "kurtosis"]);
        assert_eq!(r.channel.as_deref(), Some("a1"));
        let r =
            parse_trend_query("indicator=fm4&format=csv&from=2026-01-01T00:00:00Z", false).unwrap();
        assert!(r.csv && r.from.is_some() && r.na4);
        assert!(
            !parse_trend_query("indicator=fm4&na4=false", false)
                .unwrap()
                .na4
        );
        for (q, field) in [
            ("indicator=nope", "indicator"),
            ("", "indicator"),
            ("indicator=fm4&format=xml", "format"),
            ("indicator=fm4&from=yesterday", "from"),
            ("indicator=fm4&bogus=1", "bogus"),
            ("indicator=fm4&na4=no", "na4"),
            (
                "indicator=fm4&from=2026-02-01T00:00:00Z&to=2026-01-01T00:00:00Z",
                "from",
            ),
        ] {
            let e = parse_trend_query(q, false).unwrap_err();
            assert_eq!(e.field.as_deref(), Some(field), "{q}");
        }
        assert!(parse_trend_query("indicator=fm4&indicator=m6a", true).is_err());
        assert!(parse_trend_query("indicator=fm4&format=csv", true).is_err());
        assert!(parse_trend_query("indicator=fm4&na4=false", true).is_err());
    }
}
