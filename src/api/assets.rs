//! Assets and their fault trends (what dashboards call).

use axum::extract::{Path, Query, State};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};

use crate::analysis::trend::evaluate;
use crate::diagnostics::indicators::INDICATOR_KEYS;
use crate::queue::finish::history_entry;

use super::problem::Problem;
use super::time_format::rfc3339;
use super::{check_asset, AppState};

/// `GET /v1/assets`.
pub async fn list(State(state): State<AppState>) -> Result<Response, Problem> {
    let assets = state.store.list_assets().await?;
    let items: Vec<Value> = assets
        .iter()
        .map(|a| {
            json!({
                "name": a.name,
                "records": a.records,
                "baseline_records": a.baseline_records,
                "last_measured_at": a.last_measured_at.map(rfc3339),
                "created_at": rfc3339(a.created_at),
                "links": {
                    "records": format!("/v1/assets/{}/records", a.name),
                    "trend": format!("/v1/assets/{}/trend?indicator=fm4", a.name),
                }
            })
        })
        .collect();
    Ok(Json(json!({ "assets": items })).into_response())
}

/// Parameters of the trend.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrendQuery {
    /// Indicator key (`fm4`, `m6a`, `kurtosis`, ... `na4`).
    pub indicator: String,
    /// Signal column (default: the asset's only or first channel).
    pub channel: Option<String>,
}

/// `GET /v1/assets/{asset}/trend?indicator=fm4`: the indicator over the analysed records in
/// measurement order, each with its IRatio against the current baseline mean, the baseline
/// statistics, and NA4 over the history.
pub async fn trend(
    State(state): State<AppState>,
    Path(asset): Path<String>,
    q: Result<Query<TrendQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    check_asset(&asset)?;
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    if !INDICATOR_KEYS.contains(&q.indicator.as_str()) {
        return Err(Problem::bad_request(format!(
            "indicator must be one of {}, got {:?}",
            INDICATOR_KEYS.join(", "),
            q.indicator
        ))
        .field("indicator"));
    }
    if !state.store.asset_exists(&asset).await? {
        return Err(Problem::not_found(format!("no asset {asset:?}")));
    }
    let channels = state.store.asset_channels(&asset).await?;
    let channel =
        match &q.channel {
            Some(c) if channels.contains(c) => c.clone(),
            Some(c) => {
                return Err(Problem::not_found(format!(
                    "asset {asset:?} has no analysed channel {c:?} (it has {channels:?})"
                ))
                .field("channel"))
            }
            None => match channels.first() {
                Some(c) => c.clone(),
                None => return Ok(Json(json!({
                    "asset": asset, "indicator": q.indicator, "channel": null, "points": [],
                    "baseline": { "count": 0, "mean": null, "std": null, "records": 0 }, "na4": [],
                }))
                .into_response()),
            },
        };
    let history = state.store.history(&asset, &channel).await?;
    let entries: Vec<_> = history.iter().map(history_entry).collect();
    let evaluated = evaluate(&entries);
    let key = q.indicator.as_str();
    let points: Vec<Value> = history
        .iter()
        .zip(&evaluated.indicators)
        .map(|(p, ind)| {
            let (values, undefined) = evaluated.iratios(ind);
            json!({
                "record_id": p.record_id,
                "measured_at": rfc3339(p.measured_at),
                "label": p.label,
                "baseline": p.baseline,
                "value": ind.get(key),
                "iratio_percent": values.get(key).copied().flatten(),
                "iratio_undefined": undefined.get(key),
            })
        })
        .collect();
    let na4: Vec<Value> = history
        .iter()
        .zip(&evaluated.indicators)
        .map(|(p, ind)| json!({ "record_id": p.record_id, "measured_at": rfc3339(p.measured_at), "value": ind.na4 }))
        .collect();
    let stats = evaluated.baseline.get(key).copied();
    Ok(Json(json!({
        "asset": asset,
        "channel": channel,
        "indicator": key,
        "baseline": {
            "records": evaluated.baseline_records,
            "count": stats.map(|s| s.count),
            "mean": stats.and_then(|s| s.mean),
            "std": stats.and_then(|s| s.std),
        },
        "points": points,
        "na4": na4,
    }))
    .into_response())
}
