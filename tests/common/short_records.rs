//! Short records for tests and benches that need many of them: 4 shaft periods each of the
//! healthy real record's `a1` (2151 samples a period on that rig), each from another offset.
//! Shared by tests/dashboard_browser.rs (through [`super::records::upload_many`]) and
//! benches/dashboard_load.rs.

use std::path::Path;

/// The rig's shaft period (samples).
pub const PERIOD: usize = 2151;
/// Shaft periods in each record.
pub const REVOLUTIONS: usize = 4;

/// `n` single-column CSVs (`a1`), each `REVOLUTIONS * PERIOD` samples long.
pub fn short_records(n: usize) -> Vec<Vec<u8>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gfd_healthy_30hz_load0.csv");
    let text = std::fs::read_to_string(&path).expect("the healthy record");
    let a1: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap_or(""))
        .collect();
    let len = REVOLUTIONS * PERIOD;
    let span = a1.len() - len;
    (0..n)
        .map(|i| {
            let from = (i * 7919) % span;
            let mut s = String::with_capacity(len * 10 + 3);
            s.push_str("a1\n");
            for v in &a1[from..from + len] {
                s.push_str(v);
                s.push('\n');
            }
            s.into_bytes()
        })
        .collect()
}
