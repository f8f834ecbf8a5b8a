//! Assets (their trends are in [`super::trend`]).

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::latest_point::load_latest;
use super::problem::Problem;
use super::state::AppState;
use super::time_format::rfc3339;

/// The indicators an asset's status is judged on (the fields of [`LatestJson`]).
const STATUS_INDICATORS: [&str; 2] = ["fm4", "m6a"];

// The bodies of `GET /v1/assets`, keys in alphabetical order (the order of the `serde_json`
// maps they were built as, so the answer is the same text).

/// The body of `GET /v1/assets`: every asset, and the thresholds its status is judged by.
#[derive(Serialize)]
struct AssetsJson {
    assets: Vec<AssetJson>,
    thresholds: ThresholdsJson,
}

/// The IRatio levels of [`super::thresholds::Thresholds`] (percent).
#[derive(Serialize)]
struct ThresholdsJson {
    iratio_alarm_percent: f64,
    iratio_warning_percent: f64,
}

/// One asset of the listing: its counts, its latest analysed record and its links.
#[derive(Serialize)]
struct AssetJson {
    baseline_records: i64,
    created_at: String,
    last_measured_at: Option<String>,
    /// Null until a record of the asset's first channel is analysed.
    latest: Option<LatestJson>,
    links: AssetLinks,
    name: String,
    records: i64,
}

/// The links of an asset: its records and its FM4 trend.
#[derive(Serialize)]
struct AssetLinks {
    records: String,
    trend: String,
}

/// The latest analysed record of an asset's first channel: FM4 and M6A with their IRatio,
/// and the status they give.
#[derive(Serialize)]
struct LatestJson {
    channel: String,
    fm4: IndicatorJson,
    m6a: IndicatorJson,
    measured_at: String,
    record_id: String,
    status: &'static str,
}

/// An indicator's value and its IRatio (percent; null where undefined).
#[derive(Serialize)]
struct IndicatorJson {
    iratio_percent: Option<f64>,
    value: Option<f64>,
}

/// The latest analysed record of an asset's first channel (None when nothing of it was
/// analysed).
async fn latest(state: &AppState, asset: &str) -> Result<Option<LatestJson>, Problem> {
    let channels = state.store.asset_channels(asset).await?;
    let Some(first) = channels.first() else {
        return Ok(None);
    };
    let Some(t) = load_latest(state, asset, first).await? else {
        return Ok(None);
    };
    let ind = &t.evaluated.indicators;
    let (ratios, _) = t.evaluated.iratios();
    let [fm4, m6a] = STATUS_INDICATORS.map(|k| IndicatorJson {
        iratio_percent: ratios.get(k).copied().flatten(),
        value: ind.get(k),
    });
    let status = state
        .thresholds
        .status(&[fm4.iratio_percent, m6a.iratio_percent]);
    Ok(Some(LatestJson {
        measured_at: rfc3339(t.point.measured_at),
        record_id: t.point.record_id,
        channel: t.channel,
        fm4,
        m6a,
        status,
    }))
}

/// `GET /v1/assets`: each asset with its counts and its latest FM4 and M6A with their IRatio
/// and status against the thresholds.
pub async fn list(State(state): State<AppState>) -> Result<Response, Problem> {
    let assets = state.store.list_assets().await?;
    let mut items = Vec::with_capacity(assets.len());
    for a in assets {
        items.push(AssetJson {
            baseline_records: a.baseline_records,
            created_at: rfc3339(a.created_at),
            last_measured_at: a.last_measured_at.map(rfc3339),
            latest: latest(&state, &a.name).await?,
            links: AssetLinks {
                records: format!("/v1/assets/{}/records", a.name),
                trend: format!("/v1/assets/{}/trend?indicator=fm4", a.name),
            },
            records: a.records,
            name: a.name,
        });
    }
    let t = state.thresholds;
    Ok(Json(AssetsJson {
        assets: items,
        thresholds: ThresholdsJson {
            iratio_alarm_percent: t.alarm_percent,
            iratio_warning_percent: t.warning_percent,
        },
    })
    .into_response())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The listing is the text of the `json!` maps it was built as (keys sorted).
    #[test]
    fn listing_is_the_text_it_was() {
        let indicator = |value, iratio_percent| IndicatorJson {
            iratio_percent,
            value,
        };
        let asset = |name: &str, latest| AssetJson {
            baseline_records: 2,
            created_at: "2026-01-01T00:00:00.000Z".into(),
            last_measured_at: None,
            latest,
            links: AssetLinks {
                records: format!("/v1/assets/{name}/records"),
                trend: format!("/v1/assets/{name}/trend?indicator=fm4"),
            },
            name: name.into(),
            records: 5,
        };
        let body = AssetsJson {
            assets: vec![
                asset(
                    "a",
                    Some(LatestJson {
                        channel: "a1".into(),
                        fm4: indicator(Some(3.5), Some(12.25)),
                        m6a: indicator(None, None),
                        measured_at: "2026-01-02T00:00:00.000Z".into(),
                        record_id: "r1".into(),
                        status: "ok",
                    }),
                ),
                asset("b", None),
            ],
            thresholds: ThresholdsJson {
                iratio_alarm_percent: 300.0,
                iratio_warning_percent: 100.5,
            },
        };
        let item = |name: &str, latest| {
            json!({
                "name": name, "records": 5, "baseline_records": 2, "last_measured_at": null,
                "created_at": "2026-01-01T00:00:00.000Z", "latest": latest,
                "links": {
                    "records": format!("/v1/assets/{name}/records"),
                    "trend": format!("/v1/assets/{name}/trend?indicator=fm4"),
                }
            })
        };
        let mut latest = json!({
            "channel": "a1", "record_id": "r1", "measured_at": "2026-01-02T00:00:00.000Z",
        });
        latest["fm4"] = json!({ "value": 3.5, "iratio_percent": 12.25 });
        latest["m6a"] = json!({ "value": null, "iratio_percent": null });
        latest["status"] = json!("ok");
        let before = json!({
            "assets": [item("a", latest), item("b", serde_json::Value::Null)],
            "thresholds": { "iratio_warning_percent": 100.5, "iratio_alarm_percent": 300.0 },
        });
        assert_eq!(
            serde_json::to_string(&body).unwrap(),
            serde_json::to_string(&before).unwrap()
        );
    }
}
