//! State of one degree of freedom.

use serde::{Deserialize, Serialize};

/// Position and velocity of one degree of freedom, in physical units.
///
/// The paper's eq. 2 writes the damped system in `(y, z)` with `tau y' = z`;
/// here the velocity is kept as `v = y'` (units per second) and
/// `z = tau v` is available through [`DofState::z`]. Accelerations are not part
/// of the state: the systems return them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofState {
    /// Position `y` (the demonstration's units, e.g. metres).
    pub y: f64,
    /// Velocity `v = y'` (units per second).
    pub v: f64,
}

impl DofState {
    /// A state at position `y` moving with velocity `v`.
    pub const fn new(y: f64, v: f64) -> Self {
        Self { y, v }
    }

    /// A state at rest at position `y`.
    pub const fn at_rest(y: f64) -> Self {
        Self { y, v: 0.0 }
    }

    /// The scaled velocity of eq. 2, `z = tau v`.
    pub fn z(&self, tau: f64) -> f64 {
        tau * self.v
    }
}
