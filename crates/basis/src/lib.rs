//! Basis functions for cyclic DMPs: von Mises kernels on the phase circle and Gaussian kernels on a phase interval.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)
