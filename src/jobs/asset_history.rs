//! An asset's stored history as the trend computation takes it: the store keeps indicator
//! documents and residual moments as rows, [`crate::analysis::trend`] works on typed
//! entries. The job that places a new record, the trend route and the store's tests convert
//! alike through here, so a record is judged against the same history wherever it is read.

use crate::analysis::trend::{EvaluatedRecord, HistoryEntry, StoredBaseline, VariancePrefix};
use crate::diagnostics::indicators::{Indicators, Moments};
use crate::store::{BaselineRow, ChannelPlacement, HistoryPoint};

/// Converts a stored history point into an entry of the trend computation (an unreadable
/// indicator document reads as all-undefined: one corrupted row must not hide the trend).
pub fn history_entry(p: &HistoryPoint) -> HistoryEntry {
    HistoryEntry {
        indicators: p.indicators,
        residual: Moments {
            n: p.residual_n.max(0) as usize,
            mean: 0.0,
            m2: p.residual_m2,
            m4: p.residual_m4,
            m6: 0.0,
            m8: 0.0,
        },
        baseline: p.baseline,
    }
}

/// A stored baseline row as the trend computation takes it (an unreadable indicator
/// document reads as all-undefined, as in [`history_entry`]).
pub fn stored_baseline(b: &BaselineRow) -> StoredBaseline {
    StoredBaseline {
        indicators: serde_json::from_str::<Indicators>(&b.indicators).unwrap_or_default(),
        residual: Moments {
            n: b.residual_n.max(0) as usize,
            mean: 0.0,
            m2: b.residual_m2,
            m4: b.residual_m4,
            m6: 0.0,
            m8: 0.0,
        },
        prefix: VariancePrefix {
            count: b.prefix_count.max(0) as usize,
            sum_m2: b.prefix_sum_m2,
        },
        after_new: b.after,
    }
}

/// Evaluates a record at its place in one channel's stored history (NA4 over the records
/// before it, the baseline statistics, the IRatio), as evaluating the whole history would:
/// the job that finishes a record and the latest point of an asset go through here.
pub fn evaluate_placed(entry: &HistoryEntry, place: &ChannelPlacement) -> EvaluatedRecord {
    let before = VariancePrefix {
        count: place.before_count.max(0) as usize,
        sum_m2: place.before_sum_m2,
    };
    let baselines: Vec<StoredBaseline> = place.baselines.iter().map(stored_baseline).collect();
    EvaluatedRecord::place(entry, before, &baselines)
}
