//! IRatio against a healthy baseline (paper eq 14): IRatio = (X_i − X_0)/X_0 × 100 %, with
//! X_0 the mean of the same indicator over the records marked as baseline. When X_0 is zero or
//! there is no baseline the IRatio is undefined and says why (never a silent 0 or infinity).

use serde::Serialize;

/// Mean and spread of one indicator over the baseline records.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaselineStats {
    /// Baseline records with a defined value.
    pub count: usize,
    /// Mean X_0 (None without values).
    pub mean: Option<f64>,
    /// Sample standard deviation (n − 1; None below two values).
    pub std: Option<f64>,
}

/// Baseline statistics of the defined values (undefined indicator values are skipped).
pub fn baseline_stats<I: IntoIterator<Item = Option<f64>>>(values: I) -> BaselineStats {
    let v: Vec<f64> = values.into_iter().flatten().collect();
    let count = v.len();
    if count == 0 {
        return BaselineStats {
            count,
            mean: None,
            std: None,
        };
    }
    let mean = v.iter().sum::<f64>() / count as f64;
    let std = (count >= 2)
        .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (count - 1) as f64).sqrt());
    BaselineStats {
        count,
        mean: Some(mean),
        std,
    }
}

/// Why an IRatio has no value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum IRatioUndefined {
    /// No record is marked as baseline.
    #[error("no baseline records: mark at least one healthy record as baseline")]
    NoBaseline,
    /// The baseline records have no value for this indicator.
    #[error("the indicator is undefined on every baseline record")]
    BaselineUndefined,
    /// X_0 = 0.
    #[error("the baseline mean is zero, so a relative change is undefined")]
    BaselineZero,
    /// The record itself has no value.
    #[error("the indicator is undefined for this record")]
    ValueUndefined,
}

/// Eq 14 in percent.
pub fn iratio_percent(
    value: Option<f64>,
    baseline: &BaselineStats,
    baseline_records: usize,
) -> Result<f64, IRatioUndefined> {
    if baseline_records == 0 {
        return Err(IRatioUndefined::NoBaseline);
    }
    let x0 = baseline.mean.ok_or(IRatioUndefined::BaselineUndefined)?;
    if x0 == 0.0 || !x0.is_finite() {
        return Err(IRatioUndefined::BaselineZero);
    }
    let x = value.ok_or(IRatioUndefined::ValueUndefined)?;
    Ok((x - x0) / x0 * 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_table_3_iratios_follow_from_eq_14() {
        // Table 3: FM4 b0g0 = 1.60, b1g0 = 1.77 → 10.94 % (the table's values are rounded;
        // 1.77/1.60 − 1 = 10.63 %, the printed 10.94 % comes from unrounded FM4s).
        let b = baseline_stats([Some(1.60)]);
        let r = iratio_percent(Some(1.77), &b, 1).unwrap();
        assert!((r - 10.625).abs() < 1e-9);
        // Table 5: M6A g0 = 485.34, g75 = 6237.50 → 1185.18 %.
        let b = baseline_stats([Some(485.34)]);
        let r = iratio_percent(Some(6237.50), &b, 1).unwrap();
        assert!((r - 1185.18).abs() < 0.01, "{r}");
    }

    #[test]
    fn mean_of_several_baseline_records_and_undefined_cases() {
        let b = baseline_stats([Some(2.0), Some(4.0), None]);
        assert_eq!(b.count, 2);
        assert_eq!(b.mean, Some(3.0));
        assert!((b.std.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(iratio_percent(Some(6.0), &b, 3), Ok(100.0));
        assert_eq!(
            iratio_percent(None, &b, 3),
            Err(IRatioUndefined::ValueUndefined)
        );
        assert_eq!(
            iratio_percent(Some(1.0), &b, 0),
            Err(IRatioUndefined::NoBaseline)
        );
        let zero = baseline_stats([Some(0.0)]);
        assert_eq!(
            iratio_percent(Some(1.0), &zero, 1),
            Err(IRatioUndefined::BaselineZero)
        );
        let none = baseline_stats([None]);
        assert_eq!(
            iratio_percent(Some(1.0), &none, 1),
            Err(IRatioUndefined::BaselineUndefined)
        );
    }
}
