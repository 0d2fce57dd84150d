//! The switching supervisor of the paper's Section IV: an undamped
//! mass-spring system (eq. 7) for the start-up half-cycle and for
//! baseline/amplitude transitions, the damped system (eq. 2) for the steady
//! cycles, and a smooth hand-over at zero-velocity events.
//!
//! $$\tau^2 \ddot y = (g - y) + \hat f(s) \quad \text{(start-up, transitions, eq. 7)},$$
//! $$\tau^2 \ddot y = \alpha (\beta (g(\phi) + \delta(t) - y) - \tau (\dot y - \dot g)) + f(\phi)
//!   \quad \text{(steady, eq. 2)},$$
//!
//! with `tau = T / (2 pi)`, the start-up indexed by the clock phase
//! `s = phi_0 + 2 pi t / T`, the damped system by the canonical phase
//! `phi` (eq. 3) and the hand-over offset `delta` fading from the value that
//! makes the acceleration continuous to 0 (DESIGN.md, "Switching supervisor").
//!
//! [`Supervisor`] runs a [`Plan`] step by step, allocation-free, and records
//! every switch as an [`Event`].
mod error;
mod events;
mod handover;
mod plan;
mod runtime;

// The whole public surface, in one place.
pub use crate::{
    error::{Error, Result},
    events::{ActiveSystem, Event},
    plan::{DampedPlan, DofPlan, Plan, SwitchingConfig, TransitionPlan, UndampedPlan},
    runtime::Supervisor,
};
