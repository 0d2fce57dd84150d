//! Cyclic demonstrations as signals: trajectories, CSV validation, smoothing,
//! extrema, instantaneous period and amplitude, and baselines.
//!
//! A [`Trajectory`] holds one validated demonstration:
//!
//! ```
//! use cyclic_signal::{CsvOptions, Trajectory};
//! let text = "t,y\n0.00,0.65\n0.01,0.64\n0.02,0.62\n0.03,0.59\n";
//! let demo = Trajectory::from_csv_reader(text.as_bytes(), "demo.csv", &CsvOptions::default())?;
//! assert_eq!(demo.names(), ["y"]);
//! # Ok::<(), cyclic_signal::Error>(())
//! ```
//!
//! The analysis works on slices `t: &[f64], x: &[f64]` (time stamps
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
mod csv;
mod detrend;
mod error;
mod extrema;
mod instantaneous;
mod rough_period;
mod smoothing;
mod stretches;
mod trajectory;
mod util;

pub use crate::{
    analysis::{Analysis, AnalysisConfig, Analyzer, MIN_SAMPLES},
    baseline::{BaselineChange, PeakLine, Segments, constant_baseline, per_cycle_median, segments},
    csv::CsvOptions,
    error::{Error, Result},
    extrema::Extremum,
    smoothing::{MAX_ORDER, Smoothed, SmoothingReport, smooth_with_derivatives},
    stretches::Stretch,
    trajectory::{MIN_TRAJECTORY_SAMPLES, SamplingReport, Trajectory, check_same_coordinates},
};
