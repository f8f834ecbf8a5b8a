//! A spectrum with its labelled peaks: the amplitude spectrum (Hz) or the Welch PSD of the
//! raw signal, or the order spectrum of the synchronous average, on a linear or a dB axis.
//! The peaks are those the analysis reported (its labels name the nearest characteristic
//! frequency or order: mesh harmonics, sidebands, motor lines).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::decimate::min_max;
use super::error::PlotError;
use super::frame::{
    axis_label, caption, drawing, extent, note, padded, svg, tick, tick_label, Ticks, BLUE,
    VERMILION,
};
use super::size::Size;

/// Which spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumKind {
    /// Amplitude spectrum of the raw signal (peak amplitude per bin).
    Amplitude,
    /// Welch power spectral density.
    Psd,
    /// Order spectrum of the synchronous average.
    Order,
}

/// A peak to mark.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// Frequency (Hz) or order.
    pub x: f64,
    /// Its amplitude (or density), as in the spectrum.
    pub y: f64,
    /// The characteristic line it is next to (`mesh_hz×2`, `order 24`), if any.
    pub label: Option<String>,
}

/// What a spectrum plot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumPlot {
    /// Figure title.
    pub title: String,
    /// Which spectrum.
    pub kind: SpectrumKind,
    /// Abscissae: frequency (Hz) or order, ascending.
    pub x: Vec<f64>,
    /// Amplitude (signal units, peak) or density (units²/Hz).
    pub y: Vec<f64>,
    /// The shaft the orders count revolutions of (for the axis title).
    pub order_of: String,
    /// The peaks to mark.
    pub peaks: Vec<Peak>,
    /// A dB axis (relative to the largest value) instead of a linear one.
    pub log: bool,
    /// Highest abscissa drawn.
    pub x_max: Option<f64>,
    /// Figure size.
    pub size: Size,
}

/// Decibels below the largest value kept on a dB axis.
const DB_RANGE: f64 = 100.0;

impl SpectrumPlot {
    fn x_title(&self) -> String {
        match self.kind {
            SpectrumKind::Order => format!("order of the {} shaft (per revolution)", self.order_of),
            _ => "frequency (Hz)".into(),
        }
    }

    /// The ordinate's name and unit.
    fn y_title(&self) -> (&'static str, &'static str) {
        match (self.kind, self.log) {
            (SpectrumKind::Psd, false) => ("PSD", "signal units² / Hz"),
            (SpectrumKind::Psd, true) => ("PSD", "dB re the largest"),
            (_, false) => ("amplitude, peak", "signal units"),
            (_, true) => ("amplitude", "dB re the largest"),
        }
    }

    /// The value as drawn: linear, or dB re `top` (floored `DB_RANGE` below it).
    fn level(&self, v: f64, top: f64) -> f64 {
        if !self.log {
            return v;
        }
        let factor = if self.kind == SpectrumKind::Psd {
            10.0
        } else {
            20.0
        };
        (factor * (v.max(f64::MIN_POSITIVE) / top).log10()).max(-DB_RANGE)
    }
}

/// A peak's text: its label and where it is.
fn peak_text(kind: SpectrumKind, p: &Peak) -> String {
    let at = match kind {
        SpectrumKind::Order => format!("order {}", tick(p.x)),
        _ => format!("{} Hz", tick(p.x)),
    };
    match &p.label {
        Some(l) if !l.is_empty() => format!("{l} · {at}"),
        _ => at,
    }
}

/// Renders the spectrum as SVG.
pub fn render_spectrum(p: &SpectrumPlot) -> Result<String, PlotError> {
    let x_max = p.x_max.unwrap_or(f64::INFINITY);
    let raw: Vec<(f64, f64)> =
        p.x.iter()
            .zip(&p.y)
            .map(|(x, y)| (*x, *y))
            .filter(|(x, y)| x.is_finite() && y.is_finite() && *x <= x_max)
            .collect();
    let Some((xa, xb)) = extent(raw.iter().map(|q| q.0)) else {
        return Err(PlotError::Empty(format!("{}: an empty spectrum", p.title)));
    };
    let top = extent(raw.iter().map(|q| q.1.abs()))
        .map_or(1.0, |e| e.1)
        .max(f64::MIN_POSITIVE);
    let pts: Vec<(f64, f64)> = min_max(&raw, xa, xb, 800)
        .into_iter()
        .map(|(x, y)| (x, p.level(y, top)))
        .collect();
    let (y0, y1) = extent(pts.iter().map(|q| q.1)).unwrap_or((0.0, 1.0));
    let (y0, y1) = if p.log {
        (y0.max(-DB_RANGE), 0.0)
    } else {
        (y0.min(0.0), y1)
    };
    let (y0, y1) = padded(y0, y1, 0.12);
    let y1 = y1 + (y1 - y0) * 0.08;
    let peaks: Vec<(f64, f64, String)> = p
        .peaks
        .iter()
        .filter(|k| k.x.is_finite() && k.y.is_finite() && k.x >= xa && k.x <= xb)
        .map(|k| (k.x, p.level(k.y, top), peak_text(p.kind, k)))
        .collect();
    svg(p.size, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&p.title, caption())
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(76)
            .build_cartesian_2d(xa..xb, y0..y1)
            .map_err(drawing)?;
        let (xt, yt) = (Ticks::new(xa, xb), Ticks::new(y0, y1));
        let (name, unit) = p.y_title();
        chart
            .configure_mesh()
            .x_desc(p.x_title())
            .y_desc(yt.title(name, unit))
            .x_label_formatter(&|x| xt.label(*x))
            .y_label_formatter(&|y| yt.label(*y))
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(drawing)?;
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(1)))
            .map_err(drawing)?;
        draw_peaks(&mut chart, &peaks)
    })
}

/// A label's box in pixels: left, top, right, bottom.
type LabelBox = (i32, i32, i32, i32);

fn overlaps(a: LabelBox, b: LabelBox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Where a peak's label goes: the first of a few slots above and beside its dot that does
/// not cover a label placed before it (the larger peaks are placed first), or none.
fn place_label(dot: (i32, i32), text: &str, placed: &[LabelBox]) -> Option<(i32, i32)> {
    // About 6.2 px per character at the annotation's size, 12 px high.
    let width = (text.chars().count() as f64 * 6.2).ceil() as i32;
    let slots = [
        (4, -16),
        (4, -30),
        (-width - 4, -16),
        (4, -44),
        (-width - 4, -30),
        (4, -58),
    ];
    slots.iter().copied().find(|(dx, dy)| {
        let b = (dot.0 + dx, dot.1 + dy, dot.0 + dx + width, dot.1 + dy + 12);
        b.1 > 0 && !placed.iter().any(|p| overlaps(*p, b))
    })
}

/// The peaks: a dot each, and its label where there is room for it.
fn draw_peaks<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    peaks: &[(f64, f64, String)],
) -> Result<(), PlotError> {
    let mut by_height: Vec<&(f64, f64, String)> = peaks.iter().collect();
    by_height.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut boxes: Vec<LabelBox> = Vec::new();
    let mut labels = Vec::new();
    for (x, y, text) in by_height {
        let dot = chart.backend_coord(&(*x, *y));
        // The dot itself is kept clear too.
        let slot = place_label(dot, text, &boxes);
        boxes.push((dot.0 - 3, dot.1 - 3, dot.0 + 3, dot.1 + 3));
        if let Some((dx, dy)) = slot {
            let width = (text.chars().count() as f64 * 6.2).ceil() as i32;
            boxes.push((dot.0 + dx, dot.1 + dy, dot.0 + dx + width, dot.1 + dy + 12));
        }
        labels.push((*x, *y, text.clone(), slot));
    }
    chart
        .draw_series(labels.iter().map(|(x, y, text, slot)| {
            let (dx, dy) = slot.unwrap_or((0, 0));
            let shown = if slot.is_some() {
                text.clone()
            } else {
                String::new()
            };
            EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 3, VERMILION.filled())
                + Text::new(shown, (dx, dy), note().color(&VERMILION))
        }))
        .map_err(drawing)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spectrum(kind: SpectrumKind, log: bool) -> SpectrumPlot {
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = (0..n)
            .map(|i| {
                if i == 1602 {
                    5.0
                } else {
                    0.01 + (i % 7) as f64 * 1e-3
                }
            })
            .collect();
        SpectrumPlot {
            title: "rig · a1: amplitude spectrum".into(),
            kind,
            x,
            y,
            order_of: "planet".into(),
            peaks: vec![
                Peak {
                    x: 160.2,
                    y: 5.0,
                    label: Some("mesh_hz".into()),
                },
                Peak {
                    x: 170.0,
                    y: 0.5,
                    label: None,
                },
            ],
            log,
            x_max: None,
            size: Size::default(),
        }
    }

    #[test]
    fn labels_do_not_cover_each_other() {
        let mut placed = Vec::new();
        let mut slots = Vec::new();
        for i in 0..5 {
            let dot = (100 + i * 3, 200);
            if let Some(s) = place_label(dot, "order 160", &placed) {
                let b = (dot.0 + s.0, dot.1 + s.1, dot.0 + s.0 + 56, dot.1 + s.1 + 12);
                assert!(!placed.iter().any(|p| overlaps(*p, b)));
                placed.push(b);
                slots.push(s);
            }
        }
        assert!(slots.len() >= 4, "{slots:?}");
        assert_ne!(slots[0], slots[1]);
    }

    #[test]
    fn a_spectrum_keeps_its_peak_and_labels() {
        let svg = render_spectrum(&spectrum(SpectrumKind::Amplitude, false)).unwrap();
        for t in [
            "frequency (Hz)",
            "amplitude, peak (signal units)",
            "mesh_hz · 160 Hz",
            "170 Hz",
        ] {
            assert!(svg.contains(t), "{t}");
        }
        // 200 000 bins drawn with at most four points per column, the peak among them.
        let line = svg.split("<polyline").nth(1).unwrap();
        let points = line
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        assert!(
            points.split(' ').count() <= 3200,
            "{}",
            points.split(' ').count()
        );
        let svg = render_spectrum(&spectrum(SpectrumKind::Psd, true)).unwrap();
        assert!(svg.contains("PSD (dB re the largest)"));
        let mut o = spectrum(SpectrumKind::Order, false);
        o.x_max = Some(100.0);
        let svg = render_spectrum(&o).unwrap();
        assert!(svg.contains("order of the planet shaft (per revolution)"));
        // The peaks beyond x_max are not drawn.
        assert!(!svg.contains("mesh_hz"));
    }
}
