//! The IRatio levels an asset's status is judged against.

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
