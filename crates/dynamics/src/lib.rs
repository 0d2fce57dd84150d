//! Transformation systems for cyclic DMPs: the damped spring (eq. 2), the
//! undamped start-up system (eqs. 7-8), the forcing term (eq. 4), the phase
//! oscillator (eq. 3), integrators and smooth parameter changes.
//!
//! Conventions: `tau = T / (2 pi)`; the state of a degree of freedom is its
//! position and velocity ([`DofState`]), `z = tau y'`.
//!
//! $$\tau^2 \ddot y = \alpha (\beta (g - y) - \tau (\dot y - \dot g)) + f
//!   \quad \text{(damped, eq. 2)}, \qquad
//!   \tau^2 \ddot y = (g - y) + \hat f \quad \text{(undamped, eq. 7)},$$
//!
//! $$f = A \sum_i w_i \bar\psi_i(\phi) \quad \text{(eq. 4)}, \qquad
//!   \tau \dot\phi = 1 \quad \text{(eq. 3)}.$$
//!
//! Two ways to step a degree of freedom: [`Integrator`] (semi-implicit Euler,
//! RK4) for any acceleration closure, and [`ExactStep`], the exact
//! discretization of the two transformation systems, which are linear in the
//! error `e = y - g`: with `tau` and the gains fixed over a step and the
//! forcing term held linearly between its values at the step's ends
//! (first-order hold),
//!
//! $$x_{n+1} = \Phi x_n + \Gamma_0 f_n + \Gamma_1 (f_{n+1} - f_n), \quad
//!   x = (e, \dot e), \quad \Phi = e^{M \Delta t}.$$
//!
//! It is exact to rounding without forcing and for linear forcing, at any
//! `dt` (also `dt > tau`), never pumps energy into the undamped system, and is
//! second order for smooth forcing at about the cost of an Euler step (one
//! forcing evaluation per step: `f_{n+1}` is the next step's `f_n`); prefer
//! it whenever `tau` is constant over a step, which holds for both systems here.
//!
//! Everything here is on the real-time path: `f64`, no allocation in any step
//! function, deterministic.
//!
//! ```
//! use cyclic_dynamics::{
//!     DampedSystem, DofState, Integrator, PhaseOscillator, TransformationSystem, forcing,
//! };
//! let system = DampedSystem::default(); // alpha 10, beta 2.5
//! let mut osc = PhaseOscillator::new(0.0, 1.9)?;
//! let mut state = DofState::at_rest(0.1);
//! let weights = [0.5, -0.5];
//! let psi = [0.7, 0.3]; // normalised features at the current phase
//! let f = forcing(&weights, &psi, 0.05)?;
//! let tau = osc.tau();
//! let a = Integrator::SemiImplicitEuler.step(&mut state, 0.01, |_, y, v| {
//!     system.acceleration(DofState { y, v }, 0.0, 0.0, tau, f)
//! })?;
//! osc.step(0.01)?;
//! assert!(a < 0.0 && state.y < 0.1);
//! # Ok::<(), cyclic_dynamics::Error>(())
//! ```
mod error;
mod exact;
mod filter;
mod forcing;
mod integrator;
mod oscillator;
mod state;
mod system;

// The whole public surface, in one place.
pub use crate::{
    error::{Error, Result, positive_finite},
    exact::ExactStep,
    filter::{FilterConfig, GoalFilter, ParameterFilter, smoothstep, smoothstep_derivative},
    forcing::{ForcingTable, forcing, forcing_unchecked},
    integrator::Integrator,
    oscillator::PhaseOscillator,
    state::DofState,
    system::{DampedConfig, DampedSystem, TransformationSystem, UndampedSystem},
};
