//! Sub-sample location of a peak: the vertex of the parabola through three equally spaced
//! values around a discrete maximum (used for the autocorrelation peak of the period and the
//! STFT ridge of the order tracker).

/// The vertex offset (in steps, within ±0.5) of the parabola through `a`, `b`, `c` at
/// −1, 0, +1; 0 when they are not concave.
pub fn vertex_offset(a: f64, b: f64, c: f64) -> f64 {
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_of_a_sampled_parabola() {
        // y = -(x - 0.3)^2 at -1, 0, 1: the vertex is at 0.3.
        let y = |x: f64| -(x - 0.3) * (x - 0.3);
        assert!((vertex_offset(y(-1.0), y(0.0), y(1.0)) - 0.3).abs() < 1e-12);
        assert_eq!(vertex_offset(1.0, 0.0, 1.0), 0.0);
    }
}
