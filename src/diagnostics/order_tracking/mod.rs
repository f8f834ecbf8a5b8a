//! Tacholess order tracking: the shaft's angle at every sample from the vibration itself, for
//! records without an encoder whose speed varies (Bonnardot, Antoni, Randall & El Badaoui
//! 2005, "Enhanced unsupervised order tracking"; Combet & Gelman 2007, "An automated
//! methodology for performing time synchronous averaging of a gearbox signal without speed
//! sensor").
//!
//! 1. [`ridge`]: a first speed profile from the ridge of a short-time Fourier transform in
//!    the band where the tracked order (by default the mesh) can be, nominal ± the speed
//!    range; the ridge is a penalised path (dynamic programming, continuity enforced) and
//!    its frequency is refined between bins by a parabola through the log power.
//! 2. [`angle_domain`]: the record resampled at uniform steps of the current angle estimate;
//!    there the tracked line sits at a fixed order, so a fixed band-pass in the order domain
//!    follows its instantaneous frequency.
//! 3. [`demodulation`]: the analytic signal of one harmonic of the tracked order by FFT
//!    (band-pass, negative orders zeroed), its unwrapped phase minus the phase it would have
//!    at a perfect angle, divided by its order: the angle's error. On long records the same
//!    bins' analytic signal is computed at a low rate ([`baseband`], [`decimation`]): the
//!    line brought to baseband, decimated by a zero-delay windowed-sinc low-pass, band-passed
//!    there and its phase interpolated back to every grid point.
//! 4. [`tracker`]: the iteration, first on the tracked order alone in a band bounded by the
//!    planet-passing sidebands, then in a narrower band bounded by the carrier's sidebands with
//!    several harmonics (and channels) combined by their SNR, until the correction of the
//!    tracked order's phase falls below [`params::CONVERGED_CYCLES`]; then the quality
//!    figures and the checks of [`failure::TrackFailure`].
//!
//! The output is the encoder shaft's angle (rad) at every sample, which the analysis turns
//! into an [`crate::diagnostics::encoder::AngleTrack`] exactly as an angle encoder's samples.
//! Everything here is in samples (frequencies in cycles per sample), so no sample rate is
//! needed.

pub mod angle_domain;
pub mod band;
pub mod baseband;
pub mod decimation;
pub mod demodulation;
pub mod failure;
pub mod params;
pub mod ridge;
#[cfg(test)]
pub mod synthetic;
pub mod tracker;

pub use failure::TrackFailure;
pub use params::TrackParams;
pub use tracker::{track_angle, TrackedAngle};
