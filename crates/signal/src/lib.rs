//! Cyclic demonstrations as signals: trajectories, CSV validation, smoothing,
//! extrema, instantaneous period and amplitude, and baselines.
//!
//! ```
//! use cyclic_signal::{CsvOptions, Trajectory};
//! let text = "t,y\n0.00,0.65\n0.01,0.64\n0.02,0.62\n0.03,0.59\n";
//! let demo = Trajectory::from_csv_reader(text.as_bytes(), "demo.csv", &CsvOptions::default())?;
//! assert_eq!(demo.names(), ["y"]);
//! # Ok::<(), cyclic_signal::Error>(())
//! ```

mod csv;
mod error;
mod trajectory;

pub use crate::{
    csv::CsvOptions,
    error::{Error, Result},
    trajectory::{MIN_SAMPLES, SamplingReport, Trajectory, check_same_coordinates},
};
