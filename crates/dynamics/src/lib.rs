//! Transformation systems for cyclic DMPs: damped spring (eq. 2), undamped mass-spring (eq. 7), phase oscillator, integrators.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)
