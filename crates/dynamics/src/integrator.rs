//! Time integration of one degree of freedom.

use serde::{Deserialize, Serialize};

use crate::{
    error::{self, Result},
    state::DofState,
};

/// One-step integrators for `y'' = a(t, y, y')`.
///
/// The caller supplies the acceleration as a closure
/// `FnMut(t_offset, y, v) -> a`, where `t_offset` is the time since the start
/// of the step (seconds). The integrator calls it once (semi-implicit Euler)
/// or four times (RK4, at offsets `0, dt/2, dt/2, dt`), so a forcing term can
/// be evaluated at the sub-step phases `phi + omega t_offset` and a moving goal
/// at `g + g' t_offset`. Both are allocation-free.
///
/// For the two transformation systems with `tau` fixed over a step,
/// [`crate::ExactStep`] is exact for the unforced system and second order
/// with the forcing term, at the cost of one Euler step.
///
/// Explicit (forward) Euler is deliberately absent: on the undamped system
/// (eq. 7) it multiplies the energy by `1 + (omega dt)^2` every step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler, first order, the default:
    /// `v += a(0, y, v) dt; y += v dt` (the new velocity moves the position).
    /// On the undamped system it conserves a modified energy exactly, so the
    /// energy oscillates by `O(omega dt)` but never drifts.
    #[default]
    SemiImplicitEuler,
    /// Classic fourth-order Runge-Kutta.
    Rk4,
}

impl Integrator {
    /// Advances `state` by `dt` seconds.
    ///
    /// Returns the acceleration at the start of the step, `a(0, y, v)` of the
    /// state passed in (the value to record beside that state). `Err` if `dt`
    /// is not positive and finite; `state` is then unchanged and `accel` is not
    /// called.
    pub fn step<F>(self, state: &mut DofState, dt: f64, mut accel: F) -> Result<f64>
    where
        F: FnMut(f64, f64, f64) -> f64,
    {
        let dt = error::time_step(dt)?;
        let DofState { y, v } = *state;
        match self {
            Self::SemiImplicitEuler => {
                let a = accel(0.0, y, v);
                let v_new = v + a * dt;
                state.v = v_new;
                state.y = y + v_new * dt;
                Ok(a)
            }
            Self::Rk4 => {
                let half = 0.5 * dt;
                let a1 = accel(0.0, y, v);
                let (y2, v2) = (y + half * v, v + half * a1);
                let a2 = accel(half, y2, v2);
                let (y3, v3) = (y + half * v2, v + half * a2);
                let a3 = accel(half, y3, v3);
                let (y4, v4) = (y + dt * v3, v + dt * a3);
                let a4 = accel(dt, y4, v4);
                let sixth = dt / 6.0;
                state.y = y + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4);
                state.v = v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
                Ok(a1)
            }
        }
    }

    /// Number of acceleration evaluations per step (1 or 4).
    pub fn evaluations_per_step(self) -> usize {
        match self {
            Self::SemiImplicitEuler => 1,
            Self::Rk4 => 4,
        }
    }
}
