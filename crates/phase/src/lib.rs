//! Phase estimation for cyclic demonstrations: instantaneous, constant-frequency and peak-interpolated phase.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)
