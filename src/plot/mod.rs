//! SVG plots of what motorgear computes, for the API and the CLI alike: an asset's fault
//! trend, a record's synchronous average and difference signal, its spectra with labelled
//! peaks, a mesh's stiffness, a simulated series.
//!
//! Pure rendering: each plot takes plain data ([`TrendPlot`], [`SpectrumPlot`],
//! [`WaveformPlot`], [`CurvesPlot`]) and returns the SVG text, deterministic for the same
//! input. Drawn with `plotters`' SVG backend; text is measured with the DejaVu Sans embedded
//! in the binary (`assets/fonts`, Bitstream Vera licence), so nothing is read from the
//! system, and written as SVG `<text>` that the viewer renders in its sans-serif face.
//! Figures are 900 × 500 by default; long series are reduced to the minimum and maximum of
//! each pixel column before drawing ([`decimate`]), so no peak disappears.

mod curves;
pub mod decimate;
mod error;
pub mod figures;
mod frame;
mod size;
mod spectrum;
mod trend;
mod waveform;

pub use curves::{render_curves, Curve, CurvesPlot};
pub use error::PlotError;
pub use size::Size;
pub use spectrum::{render_spectrum, Peak, SpectrumKind, SpectrumPlot};
pub use trend::{render_trend, TrendAxis, TrendPlot, TrendPoint};
pub use waveform::{render_waveforms, WaveformPlot};
