//! Cyclic demonstrations as signals: trajectories, CSV validation, smoothing,
//! extrema, instantaneous period and amplitude, and baselines.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)

mod error;

pub use crate::error::{Error, Result};
