//! The figures the API and the CLI both draw, from what the analysis and the gear model
//! produce: a record's waveforms and spectra (from its record object and its stored spectra
//! document, as JSON, the form both have), a mesh's stiffness, a simulated column.

use serde_json::Value;

use crate::analysis::report::{SpectraReport, Waveforms};
use crate::gear::mesh_stiffness_report::MeshStiffnessReport;

use super::{
    render_curves, render_spectrum, render_waveforms, Curve, CurvesPlot, Peak, PlotError, Size,
    SpectrumKind, SpectrumPlot, WaveformPlot,
};

/// The plots of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordFigure {
    /// The synchronous average and the difference signal against the target's angle.
    Waveforms,
    /// The amplitude spectrum (Hz).
    Amplitude,
    /// The order spectrum of the average.
    Order,
    /// The Welch PSD.
    Psd,
    /// The order-tracked encoder-shaft speed against time (records analysed without an
    /// encoder whose angle was tracked from the vibration).
    Speed,
}

impl RecordFigure {
    /// Parses `waveforms`, `amplitude`, `order`, `psd`.
    pub fn parse(s: &str) -> Option<RecordFigure> {
        Some(match s {
            "waveforms" => RecordFigure::Waveforms,
            "amplitude" => RecordFigure::Amplitude,
            "order" => RecordFigure::Order,
            "psd" => RecordFigure::Psd,
            "speed" => RecordFigure::Speed,
            _ => return None,
        })
    }

    /// Its name in URLs and file names.
    pub fn name(self) -> &'static str {
        match self {
            RecordFigure::Waveforms => "waveforms",
            RecordFigure::Amplitude => "amplitude",
            RecordFigure::Order => "order",
            RecordFigure::Psd => "psd",
            RecordFigure::Speed => "speed",
        }
    }

    /// Every figure of a record.
    #[cfg(test)]
    pub const ALL: [RecordFigure; 5] = [
        RecordFigure::Waveforms,
        RecordFigure::Amplitude,
        RecordFigure::Order,
        RecordFigure::Psd,
        RecordFigure::Speed,
    ];
}

/// How a record figure is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordFigureOptions {
    /// Figure title.
    pub title: String,
    /// A dB axis for spectra.
    pub log: bool,
    /// Highest frequency (Hz) or order drawn.
    pub x_max: Option<f64>,
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

fn missing(what: &str) -> PlotError {
    PlotError::Empty(format!("the record has no {what}"))
}

/// The peaks of `spectrum` (`amplitude` or `order`) among a record object's peaks.
fn peaks_of(report: &Value, spectrum: &str, by_order: bool) -> Vec<Peak> {
    report["peaks"]
        .as_array()
        .map(|ps| {
            ps.iter()
                .filter(|p| p["spectrum"] == spectrum)
                .filter_map(|p| {
                    let x = if by_order {
                        &p["order"]
                    } else {
                        &p["frequency_hz"]
                    };
                    Some(Peak {
                        x: x.as_f64()?,
                        y: p["amplitude"].as_f64()?,
                        label: p["label"].as_str().map(str::to_string),
                    })
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The density at each peak's frequency (the bin nearest to it).
fn on_psd(peaks: Vec<Peak>, f: &[f64], psd: &[f64]) -> Vec<Peak> {
    peaks
        .into_iter()
        .filter_map(|p| {
            let i = f.partition_point(|x| *x < p.x).min(f.len().checked_sub(1)?);
            Some(Peak {
                y: *psd.get(i)?,
                ..p
            })
        })
        .collect()
}

/// A record's spectra and waveforms as the spectra document [`record_figure`] reads (the
/// form the service stores them in: the spectra's fields and `waveforms`).
pub fn record_plot_data(spectra: Option<&SpectraReport>, waveforms: Option<&Waveforms>) -> Value {
    let mut doc = spectra
        .and_then(|s| serde_json::to_value(s).ok())
        .unwrap_or_else(|| Value::Object(Default::default()));
    if let (Some(w), Some(obj)) = (waveforms, doc.as_object_mut()) {
        if let Ok(v) = serde_json::to_value(w) {
            obj.insert("waveforms".into(), v);
        }
    }
    doc
}

/// Draws a record figure from its record object (`report`: peaks, `asa.target`) and its
/// spectra document (`data`: `amplitude`, `psd`, `order`, `waveforms`).
pub fn record_figure(
    figure: RecordFigure,
    report: &Value,
    data: &Value,
    opts: &RecordFigureOptions,
) -> Result<String, PlotError> {
    let target = report["asa"]["target"]
        .as_str()
        .unwrap_or("target")
        .to_string();
    let spectrum = |kind, x: Vec<f64>, y: Vec<f64>, peaks| {
        render_spectrum(&SpectrumPlot {
            title: opts.title.clone(),
            kind,
            x,
            y,
            order_of: target.clone(),
            peaks,
            log: opts.log,
            x_max: opts.x_max,
            size: Size::default(),
        })
    };
    match figure {
        RecordFigure::Waveforms => {
            let w = &data["waveforms"];
            if w.is_null() {
                return Err(missing("stored waveforms (analysed before they were kept)"));
            }
            render_waveforms(&WaveformPlot {
                title: opts.title.clone(),
                target,
                angle_deg: numbers(&w["angle_rad"])
                    .iter()
                    .map(|a| a.to_degrees())
                    .collect(),
                asa: numbers(&w["asa"]),
                difference: numbers(&w["difference"]),
                size: Size::default(),
            })
        }
        RecordFigure::Amplitude => {
            let s = &data["amplitude"];
            if s.is_null() {
                return Err(missing(
                    "amplitude spectrum (no sample rate: give fs or a time column)",
                ));
            }
            let peaks = peaks_of(report, "amplitude", false);
            spectrum(
                SpectrumKind::Amplitude,
                numbers(&s["frequency_hz"]),
                numbers(&s["amplitude"]),
                peaks,
            )
        }
        RecordFigure::Psd => {
            let s = &data["psd"];
            if s.is_null() {
                return Err(missing("PSD (no sample rate: give fs or a time column)"));
            }
            let (f, d) = (numbers(&s["frequency_hz"]), numbers(&s["psd_per_hz"]));
            let peaks = on_psd(peaks_of(report, "amplitude", false), &f, &d);
            spectrum(SpectrumKind::Psd, f, d, peaks)
        }
        RecordFigure::Order => {
            let s = &data["order"];
            if s.is_null() {
                return Err(missing("order spectrum"));
            }
            let peaks = peaks_of(report, "order", true);
            spectrum(
                SpectrumKind::Order,
                numbers(&s["order"]),
                numbers(&s["amplitude"]),
                peaks,
            )
        }
        RecordFigure::Speed => speed_figure(report, &data["waveforms"]["speed"], &opts.title),
    }
}

/// The tracked encoder-shaft speed against time, with the profile's mean as a reference
/// line (`asa.order_tracking.mean_speed_hz`).
fn speed_figure(report: &Value, speed: &Value, title: &str) -> Result<String, PlotError> {
    if speed.is_null() {
        return Err(missing(
            "tracked speed (its angle was not tracked from the vibration, or it has no sample rate)",
        ));
    }
    let time_s = numbers(&speed["time_s"]);
    let mut curves = vec![Curve {
        name: "tracked speed".into(),
        x: time_s.clone(),
        y: numbers(&speed["speed_hz"]),
    }];
    if let (Some(mean), Some(t0), Some(t1)) = (
        report["asa"]["order_tracking"]["mean_speed_hz"].as_f64(),
        time_s.first(),
        time_s.last(),
    ) {
        curves.push(Curve {
            name: format!("mean {mean:.3} Hz"),
            x: vec![*t0, *t1],
            y: vec![mean, mean],
        });
    }
    let shaft = report["asa"]["encoder_shaft"].as_str().unwrap_or("encoder");
    render_curves(&CurvesPlot {
        title: title.to_string(),
        x_title: ("time".into(), "s".into()),
        y_title: (format!("{shaft} shaft speed"), "Hz".into()),
        curves,
        size: Size::default(),
    })
}

/// A mesh's stiffness over a planet revolution, healthy and (when given) cracked.
pub fn mesh_stiffness_figure(
    healthy: &MeshStiffnessReport,
    cracked: Option<(&MeshStiffnessReport, f64)>,
) -> Result<String, PlotError> {
    let deg = |r: &MeshStiffnessReport| r.angle_rad.iter().map(|a| a.to_degrees()).collect();
    let mut curves = vec![Curve {
        name: "healthy".into(),
        x: deg(healthy),
        y: healthy.stiffness_n_per_m.clone(),
    }];
    if let Some((c, level)) = cracked {
        curves.push(Curve {
            name: format!("crack level {:.0} %", level * 100.0),
            x: deg(c),
            y: c.stiffness_n_per_m.clone(),
        });
    }
    render_curves(&CurvesPlot {
        title: format!(
            "{} mesh stiffness (potential energy method, eqs 6-7)",
            healthy.pair
        ),
        x_title: (
            "planet roll relative to the carrier".into(),
            "degrees".into(),
        ),
        y_title: ("mesh stiffness".into(), "N/m".into()),
        curves,
        size: Size::default(),
    })
}

/// A simulated (or recorded) column against time.
pub fn series_figure(
    title: &str,
    time_s: Vec<f64>,
    column: &str,
    unit: &str,
    values: Vec<f64>,
) -> Result<String, PlotError> {
    render_curves(&CurvesPlot {
        title: title.to_string(),
        x_title: ("time".into(), "s".into()),
        y_title: (column.to_string(), unit.to_string()),
        curves: vec![Curve {
            name: column.to_string(),
            x: time_s,
            y: values,
        }],
        size: Size::default(),
    })
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    #[test]
    fn a_record_object_and_its_spectra_make_every_figure() {
        let report = json!({
            "asa": {"target": "planet", "encoder_shaft": "sun", "order_tracking": {"mean_speed_hz": 25.0}},
            "peaks": [
                {"spectrum": "amplitude", "frequency_hz": 160.0, "order": 24.0, "amplitude": 2.0, "label": "mesh_hz"},
                {"spectrum": "order", "frequency_hz": 160.0, "order": 24.0, "amplitude": 1.5, "label": "mesh_order"}
            ]
        });
        let f: Vec<f64> = (0..2000).map(|i| i as f64).collect();
        let a: Vec<f64> = f
            .iter()
            .map(|x| if *x == 160.0 { 2.0 } else { 0.01 })
            .collect();
        let n = 256;
        let data = json!({
            "amplitude": {"frequency_hz": f, "amplitude": a},
            "psd": {"frequency_hz": f, "psd_per_hz": a},
            "order": {"order": (0..128).collect::<Vec<_>>(), "amplitude": (0..128).map(|o| if o == 24 { 1.5 } else { 0.0 }).collect::<Vec<_>>()},
            "waveforms": {
                "angle_rad": (0..n).map(|k| k as f64 * std::f64::consts::TAU / n as f64).collect::<Vec<_>>(),
                "asa": (0..n).map(|k| (k as f64).sin()).collect::<Vec<_>>(),
                "difference": (0..n).map(|k| (k as f64).cos()).collect::<Vec<_>>(),
                "speed": {
                    "time_s": (0..50).map(|k| k as f64 * 0.1).collect::<Vec<_>>(),
                    "speed_hz": (0..50).map(|k| 25.0 + (k as f64 * 0.3).sin()).collect::<Vec<_>>(),
                },
            }
        });
        let opts = RecordFigureOptions {
            title: "rig · a1".into(),
            log: false,
            x_max: None,
        };
        for fig in RecordFigure::ALL {
            let svg = record_figure(fig, &report, &data, &opts).unwrap();
            assert!(svg.contains("rig · a1"), "{fig:?}");
        }
        let svg = record_figure(RecordFigure::Order, &report, &data, &opts).unwrap();
        assert!(svg.contains("mesh_order · order 24"));
        assert!(svg.contains("order of the planet shaft"));
        let svg = record_figure(RecordFigure::Amplitude, &report, &data, &opts).unwrap();
        assert!(svg.contains("mesh_hz · 160 Hz"));
        let svg = record_figure(RecordFigure::Speed, &report, &data, &opts).unwrap();
        assert!(
            svg.contains("sun shaft speed"),
            "the speed axis names the shaft"
        );
        assert!(svg.contains("mean 25.000 Hz"), "the mean speed's line");
        let e = record_figure(RecordFigure::Speed, &json!({}), &json!({}), &opts).unwrap_err();
        assert!(e.to_string().contains("tracked speed"));
        let e = record_figure(RecordFigure::Waveforms, &report, &json!({}), &opts).unwrap_err();
        assert!(e.to_string().contains("waveforms"));
        assert_eq!(RecordFigure::parse("psd"), Some(RecordFigure::Psd));
        assert_eq!(RecordFigure::parse("nope"), None);
    }
}
