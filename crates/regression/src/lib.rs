//! Weight regression for DMP forcing terms: batch least squares, ridge, LWR and recursive least squares.
//!
//! (Being built; see `docs/ARCHITECTURE.md`.)
