//! Helpers shared by the benchmark binaries (each uses some of them).

#![allow(dead_code)]

pub mod load;
pub mod server;

/// Best and median of a set of timings (s); the median of an even count is the mean of the
/// two middle values.
pub fn best_median(times: &[f64]) -> (f64, f64) {
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let median = if n % 2 == 1 {
        t[n / 2]
    } else {
        0.5 * (t[n / 2 - 1] + t[n / 2])
    };
    (t[0], median)
}
