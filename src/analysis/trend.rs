//! Indicators over an asset's history: NA4 against the running mean residual variance, the
//! baseline statistics and each record's IRatio (eq 14). Shared by the CLI (the files given,
//! the first K as baseline) and the service (an asset's stored records and their baseline
//! flags), so both compute them the same way.

use crate::diagnostics::baseline::{baseline_stats, iratio_percent, BaselineStats};
use crate::diagnostics::indicators::{na4_series, Indicators, Moments, INDICATOR_KEYS};

use super::report::Keyed;

/// One record of a history, in chronological order.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryEntry {
    /// Its indicators (its `na4` is ignored: recomputed from the history).
    pub indicators: Indicators,
    /// Its residual's moments.
    pub residual: Moments,
    /// Whether it is a healthy baseline record.
    pub baseline: bool,
}

/// A history evaluated: NA4 per entry and the baseline statistics of every indicator.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatedHistory {
    /// Indicators of every entry with NA4 over the history up to it.
    pub indicators: Vec<Indicators>,
    /// Baseline records.
    pub baseline_records: usize,
    /// Indicator key → statistics over the baseline records.
    pub baseline: Keyed<BaselineStats>,
}

/// Computes NA4 along the history and the baseline statistics.
pub fn evaluate(history: &[HistoryEntry]) -> EvaluatedHistory {
    let na4 = na4_series(&history.iter().map(|h| h.residual).collect::<Vec<_>>());
    let indicators: Vec<Indicators> = history
        .iter()
        .zip(na4)
        .map(|(h, v)| Indicators {
            na4: v,
            ..h.indicators
        })
        .collect();
    let baseline_records = history.iter().filter(|h| h.baseline).count();
    let baseline = Keyed(
        INDICATOR_KEYS
            .iter()
            .map(|k| {
                (
                    *k,
                    baseline_stats(
                        history
                            .iter()
                            .zip(&indicators)
                            .filter(|(h, _)| h.baseline)
                            .map(|(_, i)| i.get(k)),
                    ),
                )
            })
            .collect(),
    );
    EvaluatedHistory {
        indicators,
        baseline_records,
        baseline,
    }
}

impl EvaluatedHistory {
    /// IRatio of every indicator of `indicators` against the baseline, and the reasons of
    /// the undefined ones.
    pub fn iratios(&self, indicators: &Indicators) -> (Keyed<Option<f64>>, Keyed<String>) {
        let mut values = Vec::with_capacity(INDICATOR_KEYS.len());
        let mut undefined = Vec::new();
        for (k, stats) in &self.baseline.0 {
            match iratio_percent(indicators.get(k), stats, self.baseline_records) {
                Ok(v) => values.push((*k, Some(v))),
                Err(why) => {
                    values.push((*k, None));
                    undefined.push((*k, why.to_string()));
                }
            }
        }
        (Keyed(values), Keyed(undefined))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(fm4: f64, m2: f64, m4: f64, baseline: bool) -> HistoryEntry {
        HistoryEntry {
            indicators: Indicators {
                fm4: Some(fm4),
                ..Default::default()
            },
            residual: Moments {
                n: 10,
                mean: 0.0,
                m2,
                m4,
                m6: 0.0,
                m8: 0.0,
            },
            baseline,
        }
    }

    #[test]
    fn baseline_flags_anywhere_in_the_history_define_x0() {
        let h = [
            entry(2.0, 1.0, 3.0, true),
            entry(9.0, 1.0, 3.0, false),
            entry(4.0, 1.0, 3.0, true),
        ];
        let e = evaluate(&h);
        assert_eq!(e.baseline_records, 2);
        assert_eq!(e.baseline.get("fm4").unwrap().mean, Some(3.0));
        let (ir, why) = e.iratios(&e.indicators[1]);
        assert_eq!(ir.get("fm4"), Some(&Some(200.0)));
        assert!(why.get("m6a").unwrap().contains("undefined"));
        assert_eq!(e.indicators[2].na4, Some(3.0));
    }
}
