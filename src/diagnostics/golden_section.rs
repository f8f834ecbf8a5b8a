//! Golden-section search for the maximum of a unimodal function of one variable, used to
//! locate peaks (of a correlation, of a spectral line energy) between samples.

/// The maximiser of `f` on [lo, hi], to within `tol`, for `f` unimodal there. Each step
/// keeps the sub-interval holding the larger of two interior values, shrinking the interval
/// by the golden ratio with one new evaluation.
pub fn maximise(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fc, mut fd) = (f(c), f(d));
    while hi - lo > tol {
        if fc >= fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - g * (hi - lo);
            fc = f(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + g * (hi - lo);
            fd = f(d);
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_vertex_of_a_parabola_and_an_edge_maximum() {
        let x = maximise(|x| -(x - 0.3141).powi(2), -1.0, 2.0, 1e-9);
        assert!((x - 0.3141).abs() < 1e-8, "{x}");
        // Increasing on the interval: the search ends at its top.
        let y = maximise(|x| x, 0.0, 1.0, 1e-9);
        assert!((y - 1.0).abs() < 1e-8, "{y}");
        // An interval already narrower than the tolerance returns its middle.
        assert_eq!(maximise(|x| x, 2.0, 2.0, 1e-3), 2.0);
    }
}
