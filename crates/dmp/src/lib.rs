//! Learning cyclic skills from demonstrations with rhythmic dynamical systems.
//!
//! The facade composes the pipeline crates; each is re-exported as a module.

pub use cyclic_basis as basis;
pub use cyclic_dynamics as dynamics;
pub use cyclic_phase as phase;
pub use cyclic_regression as regression;
pub use cyclic_signal as signal;

pub mod metrics;
