//! An asset's fault trend: one indicator of one channel against the measurement time, the
//! baseline records marked, the baseline mean with its ±3σ band, and the IRatio (eq 14,
//! (X − X₀)/X₀ · 100 %) on the right-hand axis, which is the same scale relabelled.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use time::OffsetDateTime;

use super::error::PlotError;
use super::frame::{
    axis_label, caption, drawing, extent, padded, svg, tick_label, Ticks, BLUE, GREEN, GREY, SKY,
    VERMILION,
};
use super::size::Size;

/// What the abscissa of a trend counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrendAxis {
    /// Measurement time: `x` is milliseconds since the epoch (UTC).
    MeasuredAt,
    /// The order the records were given in (the CLI's files): `x` is 1, 2, 3 ...
    Order,
}

/// One record of the trend.
#[derive(Debug, Clone, PartialEq)]
pub struct TrendPoint {
    /// Measurement time (ms since the epoch) or position, as the plot's axis says.
    pub x: f64,
    /// The indicator's value (None where undefined).
    pub value: Option<f64>,
    /// A baseline (healthy) record.
    pub baseline: bool,
}

/// What a trend plot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct TrendPlot {
    /// Figure title, e.g. `gearbox-7 · a1`.
    pub title: String,
    /// The indicator's name as the paper writes it (`FM4`, `M6A`, `Kurtosis`, ...).
    pub indicator: String,
    /// What `x` is.
    pub axis: TrendAxis,
    /// The records in time order.
    pub points: Vec<TrendPoint>,
    /// Mean of the indicator over the baseline records (X₀).
    pub baseline_mean: Option<f64>,
    /// Its standard deviation over the baseline records.
    pub baseline_std: Option<f64>,
    /// Figure size.
    pub size: Size,
}

/// A time label: the date, with the time of day when the span is short.
fn date_label(ms: f64, span_ms: f64) -> String {
    let Ok(t) = OffsetDateTime::from_unix_timestamp_nanos(ms as i128 * 1_000_000) else {
        return String::new();
    };
    if span_ms < 2.0 * 86_400_000.0 {
        format!(
            "{:02}-{:02} {:02}:{:02}",
            u8::from(t.month()),
            t.day(),
            t.hour(),
            t.minute()
        )
    } else {
        format!("{}-{:02}-{:02}", t.year(), u8::from(t.month()), t.day())
    }
}

/// Renders the trend as SVG.
pub fn render_trend(p: &TrendPlot) -> Result<String, PlotError> {
    let pts: Vec<(f64, f64, bool)> = p
        .points
        .iter()
        .filter_map(|q| {
            q.value
                .filter(|v| v.is_finite())
                .map(|v| (q.x, v, q.baseline))
        })
        .collect();
    if pts.is_empty() {
        return Err(PlotError::Empty(format!(
            "no record of {} has a defined {}",
            p.title, p.indicator
        )));
    }
    let band = match (p.baseline_mean, p.baseline_std) {
        (Some(m), Some(s)) if m.is_finite() && s.is_finite() => Some((m, m - 3.0 * s, m + 3.0 * s)),
        (Some(m), _) if m.is_finite() => Some((m, m, m)),
        _ => None,
    };
    let (t0, t1) = extent(pts.iter().map(|q| q.0)).unwrap_or((0.0, 1.0));
    let (t0, t1) = padded(t0, t1, 0.04);
    let ys = pts
        .iter()
        .map(|q| q.1)
        .chain(band.iter().flat_map(|b| [b.1, b.2]));
    let (y0, y1) = extent(ys).unwrap_or((0.0, 1.0));
    let (y0, y1) = padded(y0, y1, 0.08);
    // Room above the data for the legend (upper left), so that it never hides a point.
    let y1 = y1 + 0.3 * (y1 - y0);
    let span = t1 - t0;
    svg(p.size, |root| {
        let title = format!("{}: {} trend", p.title, p.indicator);
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(title, caption())
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70);
        // The IRatio axis: the value axis relabelled, defined for a positive baseline mean.
        let iratio = band.map(|b| b.0).filter(|m| *m > 0.0);
        if iratio.is_some() {
            builder.right_y_label_area_size(70);
        }
        let mut chart = builder
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(drawing)?;
        let axis = p.axis;
        let x_fmt = move |x: &f64| match axis {
            TrendAxis::MeasuredAt => date_label(*x, span),
            // Records are counted: label whole positions only.
            TrendAxis::Order if (x - x.round()).abs() < 1e-9 => format!("{x:.0}"),
            TrendAxis::Order => String::new(),
        };
        let x_labels = match axis {
            TrendAxis::MeasuredAt => 7,
            TrendAxis::Order => 12,
        };
        let x_title = match axis {
            TrendAxis::MeasuredAt => "measured at (UTC)",
            TrendAxis::Order => "record (in the order given)",
        };
        let ticks = Ticks::new(y0, y1);
        let y_fmt = |y: &f64| ticks.label(*y);
        let y_title = ticks.title(&p.indicator, "");
        // The primary axes and grid, before the secondary axis (which draws nothing of them).
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(x_title)
            .y_desc(y_title.as_str())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .x_labels(x_labels)
            .light_line_style(WHITE.mix(0.0));
        if axis == TrendAxis::Order {
            mesh.disable_x_mesh();
        }
        mesh.draw().map_err(drawing)?;
        match iratio {
            Some(m) => {
                let to_ratio = |y: f64| (y - m) / m * 100.0;
                let mut chart = chart.set_secondary_coord(t0..t1, to_ratio(y0)..to_ratio(y1));
                chart
                    .configure_secondary_axes()
                    .y_desc("IRatio (%) against the baseline mean")
                    .y_label_formatter(&|r: &f64| format!("{r:.0}"))
                    .axis_desc_style(axis_label())
                    .label_style(tick_label())
                    .draw()
                    .map_err(drawing)?;
                draw_content(&mut chart, &pts, band, (t0, t1))
            }
            None => draw_content(&mut chart, &pts, band, (t0, t1)),
        }
    })
}

/// The band, the mean, the line through the records and the markers, with a legend.
fn draw_content<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    pts: &[(f64, f64, bool)],
    band: Option<(f64, f64, f64)>,
    (t0, t1): (f64, f64),
) -> Result<(), PlotError>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    if let Some((m, lo, hi)) = band {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(t0, lo), (t1, hi)],
                SKY.mix(0.18).filled(),
            )))
            .map_err(drawing)?
            .label("baseline mean ± 3σ")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], SKY.mix(0.35).filled()));
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(t0, m), (t1, m)],
                6,
                4,
                GREEN.stroke_width(1),
            )))
            .map_err(drawing)?;
    }
    chart
        .draw_series(LineSeries::new(
            pts.iter().map(|q| (q.0, q.1)),
            GREY.mix(0.6).stroke_width(1),
        ))
        .map_err(drawing)?;
    let outside = |y: f64| band.is_some_and(|(_, lo, hi)| y < lo || y > hi);
    chart
        .draw_series(pts.iter().filter(|q| !q.2).map(|q| {
            let colour = if outside(q.1) { VERMILION } else { BLUE };
            Circle::new((q.0, q.1), 4, colour.filled())
        }))
        .map_err(drawing)?
        .label("records (red: outside the band)")
        .legend(|(x, y)| Circle::new((x + 9, y), 4, BLUE.filled()));
    chart
        .draw_series(pts.iter().filter(|q| q.2).map(|q| {
            EmptyElement::at((q.0, q.1)) + Rectangle::new([(-4, -4), (4, 4)], GREEN.filled())
        }))
        .map_err(drawing)?
        .label("baseline records")
        .legend(|(x, y)| Rectangle::new([(x + 5, y - 4), (x + 13, y + 4)], GREEN.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(GREY)
        .label_font(tick_label())
        .draw()
        .map_err(drawing)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(points: Vec<TrendPoint>, mean: Option<f64>) -> TrendPlot {
        TrendPlot {
            title: "gearbox-7 · a1".into(),
            indicator: "FM4".into(),
            axis: TrendAxis::MeasuredAt,
            points,
            baseline_mean: mean,
            baseline_std: mean.map(|_| 0.1),
            size: Size::default(),
        }
    }

    fn point(day: i64, v: f64, baseline: bool) -> TrendPoint {
        TrendPoint {
            x: (1_767_225_600_000 + day * 86_400_000) as f64,
            value: Some(v),
            baseline,
        }
    }

    #[test]
    fn a_trend_has_its_axes_points_and_band() {
        let svg = render_trend(&plot(
            vec![
                point(0, 3.0, true),
                point(10, 3.2, true),
                point(20, 6.5, false),
            ],
            Some(3.1),
        ))
        .unwrap();
        assert!(svg.starts_with("<svg"));
        for text in [
            "FM4 trend",
            "measured at (UTC)",
            "IRatio (%) against the baseline mean",
            "baseline records",
            "2026-01-",
        ] {
            assert!(svg.contains(text), "{text}");
        }
        // One circle for the record outside the band (in red), two baseline squares.
        assert_eq!(svg.matches("<circle").count(), 1 + 1);
        assert!(svg.contains("fill=\"#D55E00\""));
        // Deterministic.
        let again = render_trend(&plot(
            vec![
                point(0, 3.0, true),
                point(10, 3.2, true),
                point(20, 6.5, false),
            ],
            Some(3.1),
        ))
        .unwrap();
        assert_eq!(svg, again);
    }

    #[test]
    fn without_a_baseline_there_is_no_iratio_axis_and_no_point_is_an_error() {
        let svg = render_trend(&plot(vec![point(0, 3.0, false)], None)).unwrap();
        assert!(!svg.contains("IRatio"));
        let e = render_trend(&plot(
            vec![TrendPoint {
                x: 0.0,
                value: None,
                baseline: false,
            }],
            None,
        ))
        .unwrap_err();
        assert!(matches!(e, PlotError::Empty(_)));
    }
}
