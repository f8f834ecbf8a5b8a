//! A record's synchronous average and its difference signal (the signal the paper's FM4 and
//! M6A are computed from, eq 13) over one revolution of the target shaft, in two panels that
//! share the angle axis (degrees).

use plotters::prelude::*;

use super::decimate::min_max;
use super::error::PlotError;
use super::frame::{
    axis_label, caption, drawing, extent, padded, svg, tick_label, Ticks, BLUE, VERMILION,
};
use super::size::Size;

/// What a waveform plot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveformPlot {
    /// Figure title.
    pub title: String,
    /// The averaged shaft (`planet`, `sun`, ...), for the axis title.
    pub target: String,
    /// Angle of each point (degrees, 0 to 360).
    pub angle_deg: Vec<f64>,
    /// The synchronous average (signal units).
    pub asa: Vec<f64>,
    /// The difference signal (signal units).
    pub difference: Vec<f64>,
    /// Figure size.
    pub size: Size,
}

/// Renders the two panels as SVG.
pub fn render_waveforms(p: &WaveformPlot) -> Result<String, PlotError> {
    if p.angle_deg.is_empty() || p.asa.len() != p.angle_deg.len() {
        return Err(PlotError::Empty(format!(
            "{}: no synchronous average",
            p.title
        )));
    }
    let x_title = format!("angle of the {} shaft (degrees)", p.target);
    svg(p.size, |root| {
        let root = root.titled(&p.title, caption()).map_err(drawing)?;
        let panels = root.split_evenly((2, 1));
        let series = [
            ("synchronous average", &p.asa, BLUE),
            ("difference signal", &p.difference, VERMILION),
        ];
        for (panel, (y_name, values, colour)) in panels.iter().zip(series) {
            let pts: Vec<(f64, f64)> = p
                .angle_deg
                .iter()
                .zip(values.iter())
                .map(|(a, v)| (*a, *v))
                .filter(|(a, v)| a.is_finite() && v.is_finite())
                .collect();
            let (y0, y1) = extent(pts.iter().map(|q| q.1)).unwrap_or((-1.0, 1.0));
            let (y0, y1) = padded(y0, y1, 0.08);
            let ticks = Ticks::new(y0, y1);
            let y_title = ticks.title(y_name, "signal units");
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                // In eighths of a turn, so that the ticks fall on multiples of 45°.
                .build_cartesian_2d(0.0..8.0, y0..y1)
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .x_desc(x_title.as_str())
                .y_desc(y_title.as_str())
                .x_labels(9)
                .x_label_formatter(&|x| format!("{:.0}", x * 45.0))
                .y_label_formatter(&|y| ticks.label(*y))
                .axis_desc_style(axis_label())
                .label_style(tick_label())
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(drawing)?;
            chart
                .draw_series(LineSeries::new(
                    min_max(&pts, 0.0, 360.0, 800)
                        .into_iter()
                        .map(|(a, v)| (a / 45.0, v)),
                    colour.stroke_width(1),
                ))
                .map_err(drawing)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_panels_share_the_angle_axis() {
        let n = 1024;
        let angle: Vec<f64> = (0..n).map(|i| i as f64 * 360.0 / n as f64).collect();
        let asa: Vec<f64> = angle
            .iter()
            .map(|a| (24.0 * a.to_radians()).sin())
            .collect();
        let diff: Vec<f64> = angle
            .iter()
            .map(|a| if (*a - 180.0).abs() < 2.0 { 1.0 } else { 0.0 })
            .collect();
        let svg = render_waveforms(&WaveformPlot {
            title: "rig · a1: waveforms".into(),
            target: "planet".into(),
            angle_deg: angle,
            asa,
            difference: diff,
            size: Size::default(),
        })
        .unwrap();
        assert_eq!(
            svg.matches("angle of the planet shaft (degrees)").count(),
            2
        );
        assert!(svg.contains("synchronous average (signal units)"));
        assert!(svg.contains("difference signal (signal units)"));
        // The two data lines (the axes' ticks are polylines too).
        assert_eq!(
            svg.matches("stroke=\"#0072B2\" stroke-width=\"1\" points")
                .count(),
            1
        );
        assert_eq!(
            svg.matches("stroke=\"#D55E00\" stroke-width=\"1\" points")
                .count(),
            1
        );
        for deg in ["\n45\n", "\n180\n", "\n360\n"] {
            assert!(svg.contains(deg), "{deg:?}");
        }
    }
}
