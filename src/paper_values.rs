//! The paper's published indicators (tables 3-5), to set beside a campaign's own: FM4, M6A
//! and Kurtosis of each of the nine scenarios. Tables 3 and 4 share b0g0 and b1g0.

use serde::{Deserialize, Serialize};

/// One scenario's values as the paper prints them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperValues {
    /// FM4 of the difference signal.
    pub fm4: f64,
    /// M6A of the difference signal.
    pub m6a: f64,
    /// Kurtosis of the synchronous average.
    pub kurtosis: f64,
    /// The paper's table.
    pub table: u8,
}

/// The paper's values of a scenario named as its presets are, if it is one of the nine.
pub fn paper_values(scenario: &str) -> Option<PaperValues> {
    let (fm4, m6a, kurtosis, table) = match scenario {
        "b0g0" => (1.60, 3.01, 4.96, 3),
        "b1g0" => (1.77, 3.96, 5.14, 3),
        "b1g25" => (1.88, 4.95, 5.15, 3),
        "b1g75" => (46.86, 4884.70, 58.43, 3),
        "b0g25" => (1.70, 3.86, 4.96, 4),
        "b0g75" => (46.92, 4913.40, 59.29, 4),
        "g0" => (12.34, 485.34, 6.09, 5),
        "g25" => (33.54, 2718.70, 6.11, 5),
        "g75" => (55.13, 6237.50, 65.64, 5),
        _ => return None,
    };
    Some(PaperValues {
        fm4,
        m6a,
        kurtosis,
        table,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::campaign::PAPER_SCENARIOS;

    #[test]
    fn every_paper_scenario_has_its_values() {
        for s in PAPER_SCENARIOS {
            assert!(paper_values(s).is_some(), "{s}");
        }
        assert_eq!(paper_values("g75").unwrap().m6a, 6237.50);
        assert!(paper_values("g50").is_none());
    }
}
