//! The switching supervisor of the paper's Section IV: an undamped
//! mass-spring system (eq. 7) for the start-up half-cycle and for
//! baseline/amplitude transitions, the damped system (eq. 2) for the steady
//! cycles, and a smooth hand-over at zero-velocity events.

mod plan;

pub use crate::plan::{DampedPlan, DofPlan, Plan, SwitchingConfig, TransitionPlan, UndampedPlan};
