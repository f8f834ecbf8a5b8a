//! Assets (their trends are in [`super::trend`]).

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::{json, Value};

use super::latest_point::load_latest;
use super::problem::Problem;
use super::time_format::rfc3339;
use super::AppState;

/// The IRatio levels an asset's status is judged against (`serve --iratio-warning-percent`,
/// `--iratio-alarm-percent`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// At or above: `warning`.
    pub warning_percent: f64,
    /// At or above: `alarm`.
    pub alarm_percent: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            warning_percent: 100.0,
            alarm_percent: 300.0,
        }
    }
}

/// The indicators an asset's status is judged on.
const STATUS_INDICATORS: [&str; 2] = ["fm4", "m6a"];

impl Thresholds {
    /// `ok`, `warning` or `alarm` from the largest IRatio, `unknown` without one.
    pub fn status(&self, iratios: &[Option<f64>]) -> &'static str {
        let worst = iratios.iter().flatten().copied().fold(f64::NAN, f64::max);
        if worst.is_nan() {
            "unknown"
        } else if worst >= self.alarm_percent {
            "alarm"
        } else if worst >= self.warning_percent {
            "warning"
        } else {
            "ok"
        }
    }
}

/// The latest analysed record of an asset's first channel, with FM4 and M6A and their
/// IRatio, and the status they give.
async fn latest(state: &AppState, asset: &str) -> Result<Value, Problem> {
    let channels = state.store.asset_channels(asset).await?;
    let Some(first) = channels.first() else {
        return Ok(Value::Null);
    };
    let Some(t) = load_latest(state, asset, first).await? else {
        return Ok(Value::Null);
    };
    let (p, ind) = (&t.point, &t.evaluated.indicators);
    let (ratios, _) = t.evaluated.iratios();
    let mut out = json!({
        "channel": t.channel,
        "record_id": p.record_id,
        "measured_at": rfc3339(p.measured_at),
    });
    let mut levels = Vec::new();
    for k in STATUS_INDICATORS {
        let r = ratios.get(k).copied().flatten();
        levels.push(r);
        out[k] = json!({ "value": ind.get(k), "iratio_percent": r });
    }
    out["status"] = json!(state.thresholds.status(&levels));
    Ok(out)
}

/// `GET /v1/assets`: each asset with its counts and its latest FM4 and M6A with their IRatio
/// and status against the thresholds.
pub async fn list(State(state): State<AppState>) -> Result<Response, Problem> {
    let assets = state.store.list_assets().await?;
    let mut items: Vec<Value> = Vec::with_capacity(assets.len());
    for a in &assets {
        items.push(json!({
            "name": a.name,
            "records": a.records,
            "baseline_records": a.baseline_records,
            "last_measured_at": a.last_measured_at.map(rfc3339),
            "created_at": rfc3339(a.created_at),
            "latest": latest(&state, &a.name).await?,
            "links": {
                "records": format!("/v1/assets/{}/records", a.name),
                "trend": format!("/v1/assets/{}/trend?indicator=fm4", a.name),
            }
        }));
    }
    let t = state.thresholds;
    Ok(Json(json!({
        "assets": items,
        "thresholds": {
            "iratio_warning_percent": t.warning_percent,
            "iratio_alarm_percent": t.alarm_percent,
        },
    }))
    .into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_from_the_largest_iratio() {
        let t = Thresholds::default();
        assert_eq!(t.status(&[Some(20.0), Some(-50.0)]), "ok");
        assert_eq!(t.status(&[Some(20.0), Some(150.0)]), "warning");
        assert_eq!(t.status(&[None, Some(300.0)]), "alarm");
        assert_eq!(t.status(&[None, None]), "unknown");
    }
}
