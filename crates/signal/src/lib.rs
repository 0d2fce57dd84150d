//! Cyclic demonstrations as signals: trajectories, CSV validation, smoothing,
//! extrema, instantaneous period and amplitude, and baselines.
//!
//! The analysis half works on slices `t: &[f64], x: &[f64]` (time stamps
//! strictly increasing, possibly irregular):
//!
//! ```
//! use cyclic_signal::{AnalysisConfig, Analyzer};
//! let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
//! let x: Vec<f64> = t.iter().map(|&s| 0.5 + 0.1 * (2.0 * std::f64::consts::PI * s / 1.6).cos()).collect();
//! let a = Analyzer::new(AnalysisConfig::default())?.analyze(&t, &x)?;
//! assert!((a.rough_period - 1.6).abs() < 0.01);
//! assert!((a.mean_amplitude() - 0.1).abs() < 1e-3);
//! # Ok::<(), cyclic_signal::Error>(())
//! ```

mod analysis;
mod baseline;
mod detrend;
mod error;
mod extrema;
mod fft;
mod instantaneous;
mod rough_period;
mod smoothing;
mod stretches;
mod util;

pub use crate::{
    analysis::{Analysis, AnalysisConfig, Analyzer, MIN_SAMPLES},
    baseline::{BaselineChange, PeakLine, Segments, constant_baseline, per_cycle_median, segments},
    error::{Error, Result},
    extrema::Extremum,
    smoothing::{MAX_ORDER, Smoothed, SmoothingReport, smooth_with_derivatives},
    stretches::Stretch,
};
