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
//!
//! ```
//! use cyclic_basis::{BasisConfig, GaussianConfig};
//! use cyclic_dynamics::DofState;
//! use cyclic_supervisor::{
//!     ActiveSystem, DampedPlan, DofPlan, Plan, Supervisor, SwitchingConfig, UndampedPlan,
//! };
//! use std::f64::consts::PI;
//! // A start from rest at the top of the stroke: the undamped spring about the
//! // baseline 0 swings down, and the DOF hands over at the first valley.
//! let dof = DofPlan {
//!     startup: UndampedPlan {
//!         basis: GaussianConfig { n_kernels: 10, width_factor: 1.0 },
//!         s_start: 0.0,
//!         s_end: 2.0 * PI,
//!         weights: vec![0.0; 10],
//!         goal: 0.0,
//!         amplitude: 0.1,
//!     },
//!     damped: DampedPlan { weights: vec![0.0; 50], goal: 0.1, goal_per_cycle: 0.0, amplitude: 0.1 },
//!     transitions: Vec::new(),
//!     final_position: 0.0,
//! };
//! let plan = Plan {
//!     alpha: 10.0,
//!     beta: 2.5,
//!     basis: BasisConfig::default(),
//!     reference: 0,
//!     initial_phase: 0.0,
//!     handover_phase: PI,
//!     valley_phase: PI,
//!     dofs: vec![dof],
//!     switching: SwitchingConfig::default(),
//! };
//! let mut sup = Supervisor::new(&plan, 2.0, &[DofState::at_rest(0.1)], None)?;
//! while sup.t() < 1.2 {
//!     sup.step(0.001)?;
//! }
//! let e = sup.events()[0];
//! assert_eq!((e.from, e.to), (ActiveSystem::Startup, ActiveSystem::Damped));
//! assert!((e.t - 1.0).abs() < 0.002 && (e.y + 0.1).abs() < 1e-4);
//! assert!((e.a_after - e.a_before).abs() < 1e-9);
//! assert!(sup.step(-1.0).is_err());
//! # Ok::<(), cyclic_supervisor::Error>(())
//! ```
mod error;
mod events;
mod handover;
mod plan;
mod runtime;

// The whole public surface, in one place.
pub use crate::{
    error::{Error, Result},
    events::{ActiveSystem, Event},
    plan::{
        DampedPlan, DofPlan, MAX_TRANSITIONS, Plan, SwitchingConfig, TransitionPlan, UndampedPlan,
    },
    runtime::{Supervisor, Visit},
};
