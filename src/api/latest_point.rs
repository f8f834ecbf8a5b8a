//! The latest analysed record of an asset's channel, evaluated against the asset's stored
//! history without reading that history whole: the assets listing and the `/metrics`
//! scrape ask it of every asset, so their cost must not grow with the records stored (a
//! whole history read and evaluated per asset made `GET /v1/assets` take 8 ms for one asset
//! of 1000 records). Two index reads: the last point, then its place (the variance prefix
//! before it and the baseline records), evaluated as the job that finished it did.

use crate::analysis::trend::EvaluatedRecord;
use crate::jobs::asset_history::{evaluate_placed, history_entry};
use crate::store::HistoryPoint;

use super::problem::Problem;
use super::state::AppState;

/// The latest point of a channel with its evaluation.
pub struct LatestPoint {
    /// The channel.
    pub channel: String,
    /// The record's stored point.
    pub point: HistoryPoint,
    /// Its indicators (NA4 over the history up to it), the baseline statistics, IRatio.
    pub evaluated: EvaluatedRecord,
}

/// The latest analysed record of `channel` of `asset` (None when nothing of it was
/// analysed, or the record went away between the two reads).
pub async fn load_latest(
    state: &AppState,
    asset: &str,
    channel: &str,
) -> Result<Option<LatestPoint>, Problem> {
    let Some(point) = state.store.latest_point(asset, channel).await? else {
        return Ok(None);
    };
    let Some(place) = state
        .store
        .placement(asset, &point.record_id, channel)
        .await?
    else {
        return Ok(None);
    };
    let evaluated = evaluate_placed(&history_entry(&point), &place.channel);
    Ok(Some(LatestPoint {
        channel: channel.to_string(),
        point,
        evaluated,
    }))
}
