//! The store's part of `/metrics`: jobs by state and each exported asset's latest
//! indicator values with their IRatio, read at scrape time (see [`crate::metrics`] for the
//! cardinality bound).

use crate::diagnostics::indicators::INDICATOR_KEYS;
use crate::metrics::{IndicatorSample, Snapshot};

use super::latest_point::load_latest;
use super::problem::Problem;
use super::state::AppState;

/// Reads the snapshot: at most `state.metrics_max_assets` assets, every analysed channel of
/// each, the latest record's value and IRatio of every defined indicator.
pub async fn snapshot(state: &AppState) -> Result<Snapshot, Problem> {
    let counts = state.store.count_by_state().await?;
    let assets = state.store.list_assets().await?;
    let exported = assets.len().min(state.metrics_max_assets);
    let mut indicators = Vec::new();
    for asset in &assets[..exported] {
        for channel in state.store.asset_channels(&asset.name).await? {
            let Some(t) = load_latest(state, &asset.name, &channel).await? else {
                continue;
            };
            let latest = &t.evaluated.indicators;
            let (ratios, _) = t.evaluated.iratios();
            for key in INDICATOR_KEYS {
                let Some(value) = latest.get(key).filter(|v| v.is_finite()) else {
                    continue;
                };
                indicators.push(IndicatorSample {
                    asset: asset.name.clone(),
                    channel: channel.clone(),
                    indicator: key,
                    value,
                    iratio_percent: ratios.get(key).copied().flatten().filter(|v| v.is_finite()),
                });
            }
        }
    }
    Ok(Snapshot {
        jobs_by_state: counts
            .iter()
            .map(|(s, n)| (s.as_str().to_string(), *n))
            .collect(),
        indicators,
        assets_omitted: (assets.len() - exported) as i64,
    })
}
