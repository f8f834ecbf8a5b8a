//! Why a plot could not be drawn.

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// Nothing to draw (no point, or no finite value).
    #[error("nothing to plot: {0}")]
    Empty(String),
    /// The drawing library failed (a bug).
    #[error("drawing failed: {0}")]
    Drawing(String),
}
