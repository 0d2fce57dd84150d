//! Cyclic demonstrations: trajectories, CSV validation, smoothing, extrema, instantaneous period, amplitude and baselines.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)
