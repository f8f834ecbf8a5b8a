//! What every plot shares: the embedded font, the palette, axis ranges and tick labels, and
//! the SVG surface.

use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::error::PlotError;
use super::size::Size;

/// The face text is measured with (and named in the SVG).
pub const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font once.
pub fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file checked in with the source; a failure would be
        // a broken checkout, and plotting then reports its drawing error.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Colours: a colour-blind-safe set (Okabe-Ito), then grey for context.
pub const BLUE: RGBColor = RGBColor(0, 114, 178);
pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
pub const VERMILION: RGBColor = RGBColor(213, 94, 0);
pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
pub const SKY: RGBColor = RGBColor(86, 180, 233);
pub const GREY: RGBColor = RGBColor(120, 120, 120);

/// The palette in order, for several curves.
pub const PALETTE: [RGBColor; 6] = [BLUE, VERMILION, GREEN, ORANGE, PURPLE, SKY];

/// Maps a drawing error to ours.
pub fn drawing<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Drawing(format!("{e:?}"))
}

/// A range covering `lo..=hi` with a margin of `pad` (fraction) each side, never empty.
pub fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi > lo {
        let m = (hi - lo) * pad;
        (lo - m, hi + m)
    } else {
        let m = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - m, hi + m)
    }
}

/// The finite extent of some values.
pub fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Tick labels of an axis over [`lo`, `hi`]: as many decimals as the tick spacing needs, and
/// values outside 10⁻³..10⁵ shown scaled, the power of ten going into the axis title.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ticks {
    /// The power of ten the labels are divided by.
    pub exp: i32,
    decimals: usize,
    /// Below this magnitude a label is 0 (rounding noise of the tick positions).
    zero: f64,
}

impl Ticks {
    /// Labels for an axis over [`lo`, `hi`] with about ten ticks.
    pub fn new(lo: f64, hi: f64) -> Ticks {
        let top = lo.abs().max(hi.abs());
        let exp = if top > 0.0 && !(1e-3..1e5).contains(&top) {
            top.log10().floor() as i32
        } else {
            0
        };
        let step = ((hi - lo).abs() / 10.0) / 10f64.powi(exp);
        let decimals = if step > 0.0 && step.is_finite() {
            (-(step.log10().floor()) as i64).clamp(0, 6) as usize
        } else {
            0
        };
        Ticks {
            exp,
            decimals,
            zero: (hi - lo).abs() * 1e-9,
        }
    }

    /// A tick's label.
    pub fn label(&self, v: f64) -> String {
        if v.abs() <= self.zero {
            return "0".into();
        }
        format!("{:.*}", self.decimals, v / 10f64.powi(self.exp))
    }

    /// An axis title with the scale, e.g. `mesh stiffness (×10⁸ N/m)` from
    /// `mesh stiffness`, `N/m`.
    pub fn title(&self, name: &str, unit: &str) -> String {
        match (self.exp, unit.is_empty()) {
            (0, true) => name.to_string(),
            (0, false) => format!("{name} ({unit})"),
            (e, true) => format!("{name} (×10{})", superscript(e)),
            (e, false) => format!("{name} (×10{} {unit})", superscript(e)),
        }
    }
}

/// An exponent in superscript digits.
fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A single value's label (peaks, times): short, in exponent form outside 1e-3..1e5.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        trim(format!("{v:.2}"))
    } else {
        trim(format!("{v:.3}"))
    }
}

fn trim(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Draws on a fresh SVG surface of `size` and returns the SVG text.
pub fn svg(
    size: Size,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    fonts();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (size.width, size.height)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        draw(&root)?;
        root.present().map_err(drawing)?;
    }
    Ok(out)
}

/// The caption font.
pub fn caption() -> TextStyle<'static> {
    (FONT, 18).into_font().into()
}

/// The axis label font.
pub fn axis_label() -> TextStyle<'static> {
    (FONT, 14).into_font().into()
}

/// The tick label font.
pub fn tick_label() -> TextStyle<'static> {
    (FONT, 12).into_font().into()
}

/// The annotation font (peak labels).
pub fn note() -> TextStyle<'static> {
    (FONT, 11).into_font().into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_ranges() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(160.24), "160");
        assert_eq!(tick(0.0125), "0.013");
        assert_eq!(tick(2e6), "2.0e6");
        assert_eq!(padded(1.0, 1.0, 0.05), (0.9, 1.1));
        assert_eq!(padded(0.0, 10.0, 0.1), (-1.0, 11.0));
        assert_eq!(extent([3.0, f64::NAN, -1.0]), Some((-1.0, 3.0)));
        assert_eq!(extent([f64::NAN]), None);
        let t = Ticks::new(3.8e8, 4.05e8);
        assert_eq!(t.exp, 8);
        assert_eq!(t.label(4.0e8), "4.00");
        assert_eq!(
            t.title("mesh stiffness", "N/m"),
            "mesh stiffness (×10⁸ N/m)"
        );
        let t = Ticks::new(-1.1, 1.1);
        assert_eq!(
            (t.exp, t.label(-2.2e-16), t.label(0.4)),
            (0, "0".into(), "0.4".into())
        );
        assert_eq!(Ticks::new(0.0, 20000.0).label(4000.0), "4000");
        assert_eq!(
            Ticks::new(0.0, 2e-5).title("PSD", "units²/Hz"),
            "PSD (×10⁻⁵ units²/Hz)"
        );
    }
}
