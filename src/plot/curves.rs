//! Curves against a common abscissa, with a legend: a mesh's stiffness over a planet
//! revolution (healthy and cracked), a simulated signal over time.

use plotters::prelude::*;

use super::decimate::min_max;
use super::error::PlotError;
use super::frame::{
    axis_label, caption, drawing, extent, padded, svg, tick_label, Ticks, GREY, PALETTE,
};
use super::size::Size;

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Its name in the legend.
    pub name: String,
    /// Abscissae, ascending.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// What a curves plot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvesPlot {
    /// Figure title.
    pub title: String,
    /// Abscissa name and unit.
    pub x_title: (String, String),
    /// Ordinate name and unit.
    pub y_title: (String, String),
    /// The curves (colours in this order).
    pub curves: Vec<Curve>,
    /// Figure size.
    pub size: Size,
}

/// Renders the curves as SVG.
pub fn render_curves(p: &CurvesPlot) -> Result<String, PlotError> {
    let curves: Vec<(&str, Vec<(f64, f64)>)> = p
        .curves
        .iter()
        .map(|c| {
            let pts =
                c.x.iter()
                    .zip(&c.y)
                    .map(|(x, y)| (*x, *y))
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
            (c.name.as_str(), pts)
        })
        .collect();
    let all = || curves.iter().flat_map(|c| c.1.iter());
    let Some((x0, x1)) = extent(all().map(|q| q.0)) else {
        return Err(PlotError::Empty(format!("{}: no point", p.title)));
    };
    let (y0, y1) = extent(all().map(|q| q.1)).unwrap_or((0.0, 1.0));
    let (y0, y1) = padded(y0, y1, 0.08);
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        padded(x0, x1, 0.0)
    };
    svg(p.size, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&p.title, caption())
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing)?;
        let (xt, yt) = (Ticks::new(x0, x1), Ticks::new(y0, y1));
        chart
            .configure_mesh()
            .x_desc(xt.title(&p.x_title.0, &p.x_title.1))
            .y_desc(yt.title(&p.y_title.0, &p.y_title.1))
            .x_label_formatter(&|x| xt.label(*x))
            .y_label_formatter(&|y| yt.label(*y))
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(drawing)?;
        for (i, (name, pts)) in curves.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    min_max(pts, x0, x1, 800),
                    colour.stroke_width(if i == 0 { 2 } else { 1 }),
                ))
                .map_err(drawing)?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        if curves.len() > 1 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(GREY)
                .label_font(tick_label())
                .draw()
                .map_err(drawing)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_have_a_legend_and_titles() {
        let x: Vec<f64> = (0..500).map(|i| i as f64).collect();
        let svg = render_curves(&CurvesPlot {
            title: "sun-planet mesh stiffness".into(),
            x_title: ("planet angle".into(), "degrees".into()),
            y_title: ("mesh stiffness".into(), "N/m".into()),
            curves: vec![
                Curve {
                    name: "healthy".into(),
                    x: x.clone(),
                    y: x.iter().map(|v| 4e8 + 1e6 * v.sin()).collect(),
                },
                Curve {
                    name: "crack 50 %".into(),
                    x,
                    y: (0..500).map(|i| 3.8e8 + i as f64).collect(),
                },
            ],
            size: Size::default(),
        })
        .unwrap();
        for t in [
            "planet angle (degrees)",
            "mesh stiffness (×10⁸ N/m)",
            "healthy",
            "crack 50 %",
        ] {
            assert!(svg.contains(t), "{t}");
        }
        assert!(render_curves(&CurvesPlot {
            title: "t".into(),
            x_title: ("x".into(), String::new()),
            y_title: ("y".into(), String::new()),
            curves: vec![],
            size: Size::default(),
        })
        .is_err());
    }
}
