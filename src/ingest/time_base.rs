//! Checking that a time column is a uniform sampling grid.

use std::cmp::Ordering;

use super::error::{ColumnRef, IngestError, IngestErrorKind};
use super::numeric_csv::ColumnTable;

/// Largest distance of a time from the uniform grid, in sample periods.
const MAX_DEVIATION_SAMPLES: f64 = 0.5;

/// A uniform sampling grid: sample `n` is at `t0_s + n · dt_s` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeBase {
    /// Time of the first sample, in seconds.
    pub t0_s: f64,
    /// Sample period, in seconds (the sampling rate is `1 / dt_s`).
    pub dt_s: f64,
}

impl TimeBase {
    /// The sampling rate, in Hz.
    pub fn fs_hz(&self) -> f64 {
        1.0 / self.dt_s
    }

    /// The time of sample `n`, in seconds.
    #[cfg(test)]
    pub fn time_of(&self, n: usize) -> f64 {
        self.t0_s + n as f64 * self.dt_s
    }
}

/// Checks that the time column `name` (seconds) of `table` is strictly increasing
/// and uniformly sampled, and returns its grid.
///
/// The period is `(t_last − t_first) / (rows − 1)`; every step must be within
/// half a period of it (a single missing or doubled sample anywhere), and every
/// time within half a period of its grid point (slow drift). Times printed with
/// a resolution finer than a quarter period pass.
pub fn uniform_time(table: &ColumnTable, name: &str) -> Result<TimeBase, IngestError> {
    let Some(column) = table.column(name) else {
        return Err(IngestError::new(
            &table.file,
            IngestErrorKind::MissingColumn {
                name: name.to_string(),
                available: table.header.clone(),
            },
        ));
    };
    let at_row = |row: usize, kind| {
        IngestError::new(&table.file, kind)
            .at_line(table.line_of_row(row))
            .in_column(ColumnRef {
                index: column.index,
                name: column.name.clone(),
            })
    };
    let t = column.values.as_slice();
    let (Some(&t0), Some(&t_last)) = (t.first(), t.last()) else {
        return Err(IngestError::new(
            &table.file,
            IngestErrorKind::TooFewRows { rows: 0 },
        ));
    };
    if t.len() < 2 {
        return Err(IngestError::new(
            &table.file,
            IngestErrorKind::TooFewRows { rows: t.len() },
        ));
    }
    // The usual case, a good grid, in one pass; any fault found is then located by the
    // checks below, in their order.
    if let Some(base) = good_grid(t) {
        return Ok(base);
    }
    for (n, pair) in t.windows(2).enumerate() {
        if let [previous, value] = *pair {
            // Incomparable (NaN) times are refused too.
            if value.partial_cmp(&previous) != Some(Ordering::Greater) {
                return Err(at_row(
                    n + 1,
                    IngestErrorKind::TimeNotIncreasing { previous, value },
                ));
            }
        }
    }
    let last = t.len() - 1;
    let dt = (t_last - t0) / last as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(at_row(
            last,
            IngestErrorKind::TimeNotUniform {
                dt_s: dt,
                deviation_samples: f64::INFINITY,
            },
        ));
    }
    for (n, pair) in t.windows(2).enumerate() {
        let step = (pair[1] - pair[0]) / dt;
        if (step - 1.0).abs() > MAX_DEVIATION_SAMPLES {
            return Err(at_row(
                n + 1,
                IngestErrorKind::TimeNotUniform {
                    dt_s: dt,
                    deviation_samples: step - 1.0,
                },
            ));
        }
    }
    for (n, &tn) in t.iter().enumerate() {
        // Measured from the nearer end of the record, so that the rounding error of
        // the grid stays a few ulps of the span even for 1e8 samples.
        let expected = if n <= last / 2 {
            t0 + n as f64 * dt
        } else {
            t_last - (last - n) as f64 * dt
        };
        let deviation = (tn - expected) / dt;
        if deviation.is_nan() || deviation.abs() > MAX_DEVIATION_SAMPLES {
            return Err(at_row(
                n,
                IngestErrorKind::TimeNotUniform {
                    dt_s: dt,
                    deviation_samples: deviation,
                },
            ));
        }
    }
    Ok(TimeBase { t0_s: t0, dt_s: dt })
}

/// The grid of `t` (at least two times) when it passes every check of [`uniform_time`],
/// found in one pass over the times; `None` when one fails.
fn good_grid(t: &[f64]) -> Option<TimeBase> {
    let (t0, t_last) = (*t.first()?, *t.last()?);
    let last = t.len() - 1;
    let dt = (t_last - t0) / last as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return None;
    }
    let mut ok = true;
    for (n, pair) in t.windows(2).enumerate() {
        let (previous, value) = (pair[0], pair[1]);
        let step = (value - previous) / dt;
        // The deviation of `value` (time n + 1) from its grid point, as below.
        let m = n + 1;
        let expected = if m <= last / 2 {
            t0 + m as f64 * dt
        } else {
            t_last - (last - m) as f64 * dt
        };
        let deviation = (value - expected) / dt;
        ok &= value > previous
            && (step - 1.0).abs() <= MAX_DEVIATION_SAMPLES
            && deviation.abs() <= MAX_DEVIATION_SAMPLES;
    }
    // Time 0 is its own grid point: its deviation is 0.
    ok.then_some(TimeBase { t0_s: t0, dt_s: dt })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ingest::Column;

    fn table(times: Vec<f64>) -> ColumnTable {
        ColumnTable {
            file: "run.csv".into(),
            header: vec!["vib".into(), "time".into()],
            rows: times.len(),
            columns: vec![Column {
                name: "time".into(),
                index: 2,
                values: times,
            }],
        }
    }

    fn printed(times: impl Iterator<Item = f64>, decimals: usize) -> Vec<f64> {
        times
            .map(|t| format!("{t:.decimals$}").parse().unwrap())
            .collect()
    }

    #[test]
    fn uniform_grid() {
        let tb = uniform_time(&table(vec![1.0, 1.5, 2.0, 2.5]), "time").unwrap();
        assert_eq!(
            tb,
            TimeBase {
                t0_s: 1.0,
                dt_s: 0.5
            }
        );
        assert_eq!(tb.fs_hz(), 2.0);
        assert_eq!(tb.time_of(2), 2.0);
    }

    #[test]
    fn times_printed_with_six_decimals() {
        let fs = 30_000.0;
        let times = printed((0..300_000).map(|n| 12.5 + n as f64 / fs), 6);
        let tb = uniform_time(&table(times), "time").unwrap();
        assert!((tb.fs_hz() - fs).abs() < 1e-2, "{}", tb.fs_hz());
        assert!((tb.t0_s - 12.5).abs() < 1e-12);
    }

    #[test]
    fn long_record_is_accepted() {
        let dt = 1.0 / 51_200.0;
        let times: Vec<f64> = (0..10_000_000u64).map(|n| n as f64 * dt).collect();
        let tb = uniform_time(&table(times), "time").unwrap();
        assert!((tb.dt_s - dt).abs() < 1e-15);
    }

    #[test]
    fn not_increasing() {
        let e = uniform_time(&table(vec![0.0, 0.1, 0.2, 0.2, 0.4]), "time").unwrap_err();
        assert_eq!(
            e.kind,
            IngestErrorKind::TimeNotIncreasing {
                previous: 0.2,
                value: 0.2
            }
        );
        assert_eq!(e.line, Some(5));
        assert_eq!(
            e.column,
            Some(ColumnRef {
                index: 2,
                name: "time".into()
            })
        );
        assert!(e
            .to_string()
            .starts_with(r#"run.csv, line 5, column 2 ("time"): time"#));
        let e = uniform_time(&table(vec![0.0, -1.0]), "time").unwrap_err();
        assert_eq!(e.line, Some(3));
    }

    #[test]
    fn gap_drift_and_jitter() {
        // A gap of one missing sample after row 30 of 101.
        let times: Vec<f64> = (0..101)
            .map(|n| if n < 30 { n as f64 } else { n as f64 + 1.0 } * 1e-3)
            .collect();
        let e = uniform_time(&table(times), "time").unwrap_err();
        let IngestErrorKind::TimeNotUniform {
            dt_s,
            deviation_samples,
        } = e.kind
        else {
            panic!("{e}");
        };
        assert!((dt_s - 1.01e-3).abs() < 1e-12);
        assert!(deviation_samples.abs() > 0.5);
        assert!(e.line.is_some());
        // A jitter of 0.7 sample periods at row 10.
        let mut times: Vec<f64> = (0..100).map(|n| n as f64 * 1e-3).collect();
        times[10] += 0.7e-3;
        let e = uniform_time(&table(times), "time").unwrap_err();
        assert_eq!(e.line, Some(12));
        assert!(e.to_string().contains("--fs"));
        // A slow drift: the rate changes half-way.
        let times: Vec<f64> = (0..1000)
            .map(|n| {
                if n < 500 {
                    n as f64
                } else {
                    500.0 + (n - 500) as f64 * 1.01
                }
            })
            .collect();
        assert!(matches!(
            uniform_time(&table(times), "time").unwrap_err().kind,
            IngestErrorKind::TimeNotUniform { .. }
        ));
    }

    #[test]
    fn one_missing_sample_in_the_middle() {
        let mut t: Vec<f64> = (0..1001).map(|n| n as f64 * 0.001).collect();
        t.remove(500);
        let e = uniform_time(&table(t), "time").unwrap_err();
        // Row 500 (line 502) is the first after the gap.
        assert_eq!(e.line, Some(502));
        assert!(matches!(e.kind, IngestErrorKind::TimeNotUniform { .. }));
    }

    #[test]
    fn too_few_rows_and_missing_column() {
        for times in [vec![], vec![1.0]] {
            let n = times.len();
            let e = uniform_time(&table(times), "time").unwrap_err();
            assert_eq!(e.kind, IngestErrorKind::TooFewRows { rows: n });
        }
        let e = uniform_time(&table(vec![0.0, 1.0]), "t").unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::MissingColumn { .. }));
    }
}
