//! Indicators over an asset's history: NA4 against the running mean residual variance, the
//! baseline statistics and each record's IRatio (eq 14). Shared by the CLI (the files given,
//! the first K as baseline) and the service (an asset's stored records and their baseline
//! flags), so both compute them the same way.

use crate::diagnostics::baseline::{
    baseline_stats, iratio_percent, BaselineStats, IRatioUndefined,
};
use crate::diagnostics::indicators::{na4_at, na4_series, Indicators, Moments, INDICATOR_KEYS};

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
    let baseline: Vec<&Indicators> = history
        .iter()
        .zip(&indicators)
        .filter(|(h, _)| h.baseline)
        .map(|(_, i)| i)
        .collect();
    EvaluatedHistory {
        baseline_records: baseline.len(),
        baseline: baseline_table(&baseline),
        indicators,
    }
}

/// Each indicator's statistics over the baseline records' indicators.
fn baseline_table(baseline: &[&Indicators]) -> Keyed<BaselineStats> {
    Keyed(
        INDICATOR_KEYS
            .iter()
            .map(|k| (*k, baseline_stats(baseline.iter().map(|i| i.get(k)))))
            .collect(),
    )
}

/// IRatio (eq 14) of every indicator against a baseline table, and the reasons of the
/// undefined ones.
fn iratios_against(
    baseline: &Keyed<BaselineStats>,
    baseline_records: usize,
    indicators: &Indicators,
) -> (Keyed<Option<f64>>, Keyed<String>) {
    let mut values = Vec::with_capacity(INDICATOR_KEYS.len());
    let mut undefined = Vec::new();
    for (k, stats) in &baseline.0 {
        match iratio_percent(indicators.get(k), stats, baseline_records) {
            Ok(v) => values.push((*k, Some(v))),
            Err(why) => {
                values.push((*k, None));
                undefined.push((*k, why.to_string()));
            }
        }
    }
    (Keyed(values), Keyed(undefined))
}

impl EvaluatedHistory {
    /// IRatio of every indicator of `indicators` against the baseline, and the reasons of
    /// the undefined ones.
    pub fn iratios(&self, indicators: &Indicators) -> (Keyed<Option<f64>>, Keyed<String>) {
        iratios_against(&self.baseline, self.baseline_records, indicators)
    }

    /// IRatio (eq 14) of the one indicator `key` of `indicators`, or why it is undefined: as
    /// [`Self::iratios`] gives it, for a caller that needs a few keys of many records.
    pub fn iratio(&self, key: &str, indicators: &Indicators) -> Result<f64, IRatioUndefined> {
        match self.baseline.get(key) {
            Some(stats) => iratio_percent(indicators.get(key), stats, self.baseline_records),
            None if self.baseline_records == 0 => Err(IRatioUndefined::NoBaseline),
            None => Err(IRatioUndefined::BaselineUndefined),
        }
    }
}

/// Count and total of the residual variance m2 over the first records of a history in
/// chronological order: NA4's running mean variance is `sum_m2 / count`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VariancePrefix {
    /// Records.
    pub count: usize,
    /// Σ m2 over them.
    pub sum_m2: f64,
}

/// A baseline record of a stored history, as seen by a record being added to it.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredBaseline {
    /// Its stored indicators (`na4` is recomputed).
    pub indicators: Indicators,
    /// Its residual's moments (`n`, `m2`, `m4` are used).
    pub residual: Moments,
    /// The variance prefix of the stored history up to and including it.
    pub prefix: VariancePrefix,
    /// Whether it comes after the new record in chronological order.
    pub after_new: bool,
}

/// A record being added to a stored history, evaluated as [`evaluate`] would evaluate the
/// whole history with it, from what the store can aggregate without reading every record:
/// the variance prefix before the new record and the baseline records.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatedRecord {
    /// The new record's indicators with NA4 over the history up to it.
    pub indicators: Indicators,
    /// Baseline records (the new one included when it is one).
    pub baseline_records: usize,
    /// Indicator key → statistics over the baseline records.
    pub baseline: Keyed<BaselineStats>,
}

impl EvaluatedRecord {
    /// Evaluates `new`, placed after `before` (the variance prefix of the stored records
    /// that precede it), against the stored baseline records.
    pub fn place(
        new: &HistoryEntry,
        before: VariancePrefix,
        stored_baselines: &[StoredBaseline],
    ) -> EvaluatedRecord {
        let own = VariancePrefix {
            count: before.count + 1,
            sum_m2: before.sum_m2 + new.residual.m2,
        };
        let indicators = Indicators {
            na4: na4_at(&new.residual, own.count, own.sum_m2),
            ..new.indicators
        };
        let mut baseline: Vec<Indicators> = stored_baselines
            .iter()
            .map(|b| {
                // A baseline record after the new one has the new record in its prefix.
                let (count, sum_m2) = if b.after_new {
                    (b.prefix.count + 1, b.prefix.sum_m2 + new.residual.m2)
                } else {
                    (b.prefix.count, b.prefix.sum_m2)
                };
                Indicators {
                    na4: na4_at(&b.residual, count, sum_m2),
                    ..b.indicators
                }
            })
            .collect();
        if new.baseline {
            baseline.push(indicators);
        }
        let refs: Vec<&Indicators> = baseline.iter().collect();
        EvaluatedRecord {
            indicators,
            baseline_records: baseline.len(),
            baseline: baseline_table(&refs),
        }
    }

    /// IRatio of the record's indicators against the baseline, and the reasons of the
    /// undefined ones.
    pub fn iratios(&self) -> (Keyed<Option<f64>>, Keyed<String>) {
        iratios_against(&self.baseline, self.baseline_records, &self.indicators)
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
    fn one_indicators_iratio_is_the_one_of_the_whole_table() {
        // Defined (fm4), undefined values (the others), and a history without a baseline.
        for flags in [[true, false, true], [false, false, false]] {
            let h = [
                entry(2.0, 1.0, 3.0, flags[0]),
                entry(9.0, 1.0, 3.0, flags[1]),
                entry(4.0, 1.0, 3.0, flags[2]),
            ];
            let e = evaluate(&h);
            for ind in &e.indicators {
                let (values, undefined) = e.iratios(ind);
                for k in INDICATOR_KEYS {
                    let one = e.iratio(k, ind);
                    assert_eq!(one.ok(), values.get(k).copied().flatten(), "{k}");
                    assert_eq!(one.err().map(|w| w.to_string()).as_ref(), undefined.get(k));
                }
            }
        }
        assert_eq!(
            evaluate(&[entry(2.0, 1.0, 3.0, true)]).iratio(
                "fm4",
                &Indicators {
                    fm4: Some(3.0),
                    ..Default::default()
                }
            ),
            Ok(50.0)
        );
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

    #[test]
    fn placing_a_record_agrees_with_evaluating_the_whole_history() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for trial in 0..200 {
            let len = rng.gen_range(0..12);
            let random_entry = |rng: &mut rand::rngs::StdRng| {
                let mut e = entry(
                    rng.gen_range(1.0..10.0),
                    rng.gen_range(0.1..4.0),
                    rng.gen_range(0.1..40.0),
                    rng.gen_bool(0.3),
                );
                e.indicators.m6a = rng.gen_bool(0.8).then(|| rng.gen_range(1.0..50.0));
                e
            };
            let stored: Vec<HistoryEntry> = (0..len).map(|_| random_entry(&mut rng)).collect();
            let new = random_entry(&mut rng);
            let at = rng.gen_range(0..=len);
            // What the store aggregates: prefixes over the stored records alone.
            let mut prefixes = Vec::with_capacity(len);
            let mut p = VariancePrefix::default();
            for e in &stored {
                p.count += 1;
                p.sum_m2 += e.residual.m2;
                prefixes.push(p);
            }
            let before = if at == 0 {
                VariancePrefix::default()
            } else {
                prefixes[at - 1]
            };
            let baselines: Vec<StoredBaseline> = stored
                .iter()
                .zip(&prefixes)
                .enumerate()
                .filter(|(_, (e, _))| e.baseline)
                .map(|(i, (e, p))| StoredBaseline {
                    indicators: e.indicators,
                    residual: e.residual,
                    prefix: *p,
                    after_new: i >= at,
                })
                .collect();
            let placed = EvaluatedRecord::place(&new, before, &baselines);
            let mut whole = stored.clone();
            whole.insert(at, new.clone());
            let full = evaluate(&whole);
            let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                (a, b) => a == b,
            };
            assert!(
                close(placed.indicators.na4, full.indicators[at].na4),
                "trial {trial}"
            );
            assert_eq!(placed.baseline_records, full.baseline_records);
            let (ir_placed, why_placed) = placed.iratios();
            let (ir_full, why_full) = full.iratios(&full.indicators[at]);
            for (k, v) in &ir_full.0 {
                assert!(close(*ir_placed.get(k).unwrap(), *v), "trial {trial} {k}");
                let (a, b) = (
                    placed.baseline.get(k).unwrap(),
                    full.baseline.get(k).unwrap(),
                );
                assert_eq!(a.count, b.count);
                assert!(
                    close(a.mean, b.mean) && close(a.std, b.std),
                    "trial {trial} {k}"
                );
            }
            assert_eq!(why_placed.0, why_full.0);
        }
    }
}
