//! Transformation systems: the damped spring (eq. 2) and the undamped
//! start-up system (eqs. 7-8), with a moving goal.

use serde::{Deserialize, Serialize};

use crate::{
    error::{Error, Result, positive},
    state::DofState,
};

/// A second-order transformation system: acceleration from state, goal and
/// forcing term, and its inverse, the learning target of a recorded sample.
///
/// `tau = T / (2 pi)` must be positive and finite. The functions are on the
/// real-time path and do not check it; take it from a validated source such
/// as [`crate::PhaseOscillator::tau`] (learning code validates its periods once).
pub trait TransformationSystem {
    /// Acceleration `y''` of `state` for goal `goal`, goal velocity `goal_vel`
    /// (goal acceleration zero), time constant `tau` and forcing term `f`.
    fn acceleration(&self, state: DofState, goal: f64, goal_vel: f64, tau: f64, f: f64) -> f64;

    /// The forcing term that makes the system produce acceleration `a` at
    /// position `y` and velocity `v`: the learning target of a sample.
    ///
    /// `target(y, v, acceleration(DofState { y, v }, g, gd, tau, f), g, gd, tau)`
    /// returns `f` up to rounding.
    fn target(&self, y: f64, v: f64, a: f64, goal: f64, goal_vel: f64, tau: f64) -> f64;
}

/// Gains of the damped system, for configuration files.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DampedConfig {
    /// Damping gain `alpha` (dimensionless). Default `10` (the paper's value).
    pub alpha: f64,
    /// Stiffness gain `beta` (dimensionless). Default `2.5 = alpha / 4`,
    /// critical damping.
    pub beta: f64,
}

impl Default for DampedConfig {
    fn default() -> Self {
        Self {
            alpha: 10.0,
            beta: 2.5,
        }
    }
}

/// The damped spring system of eq. 2, the limit-cycle generator:
///
/// $$\tau \dot z = \alpha (\beta (g - y) - z) + f, \quad \tau \dot y = z.$$
///
/// With a moving goal `g(t)` of velocity `g'` (and zero goal acceleration) it
/// is written in the error coordinate `e = y - g`:
///
/// $$\tau^2 \ddot e = \alpha (-\beta e - \tau \dot e) + f, \quad \dot e = \dot y - \dot g,$$
///
/// so that `y'' = (alpha (beta (g - y) - tau (y' - g')) + f) / tau^2`. With
/// `g' = 0` this is exactly eq. 2 (`z = tau y'`). The learning target inverts it:
///
/// $$f = \tau^2 (\ddot y - \ddot g) - \alpha (\beta (g - y) - \tau (\dot y - \dot g)),
///   \quad \ddot g = 0.$$
///
/// The unforced system is critically damped for `beta = alpha / 4`
/// (characteristic root `-alpha / (2 tau)`, double).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DampedConfig", into = "DampedConfig")]
pub struct DampedSystem {
    alpha: f64,
    beta: f64,
}

impl DampedSystem {
    /// A damped system with gains `alpha` and `beta`; both must be positive and finite.
    pub fn new(alpha: f64, beta: f64) -> Result<Self> {
        let alpha = positive(alpha, |value| Error::InvalidGain {
            name: "alpha",
            value,
        })?;
        let beta = positive(beta, |value| Error::InvalidGain {
            name: "beta",
            value,
        })?;
        Ok(Self { alpha, beta })
    }

    /// A damped system from its configuration.
    pub fn from_config(config: &DampedConfig) -> Result<Self> {
        Self::new(config.alpha, config.beta)
    }

    /// A critically damped system, `beta = alpha / 4`.
    pub fn critically_damped(alpha: f64) -> Result<Self> {
        Self::new(alpha, alpha / 4.0)
    }

    /// Damping gain `alpha`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Stiffness gain `beta`.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// The spring-damper part `alpha (beta (g - y) - tau (y' - g'))`.
    fn spring(&self, y: f64, v: f64, goal: f64, goal_vel: f64, tau: f64) -> f64 {
        self.alpha * (self.beta * (goal - y) - tau * (v - goal_vel))
    }
}

impl Default for DampedSystem {
    /// `alpha = 10`, `beta = 2.5` (the paper's gains, critically damped).
    fn default() -> Self {
        let DampedConfig { alpha, beta } = DampedConfig::default();
        Self { alpha, beta }
    }
}

impl TryFrom<DampedConfig> for DampedSystem {
    type Error = Error;
    fn try_from(config: DampedConfig) -> Result<Self> {
        Self::from_config(&config)
    }
}

impl From<DampedSystem> for DampedConfig {
    fn from(system: DampedSystem) -> Self {
        Self {
            alpha: system.alpha,
            beta: system.beta,
        }
    }
}

impl TransformationSystem for DampedSystem {
    /// $$\ddot y = \frac{\alpha (\beta (g - y) - \tau (\dot y - \dot g)) + f}{\tau^2}$$
    fn acceleration(&self, state: DofState, goal: f64, goal_vel: f64, tau: f64, f: f64) -> f64 {
        (self.spring(state.y, state.v, goal, goal_vel, tau) + f) / (tau * tau)
    }

    /// $$f = \tau^2 \ddot y - \alpha (\beta (g - y) - \tau (\dot y - \dot g))$$
    fn target(&self, y: f64, v: f64, a: f64, goal: f64, goal_vel: f64, tau: f64) -> f64 {
        tau * tau * a - self.spring(y, v, goal, goal_vel, tau)
    }
}

/// The undamped start-up system of eqs. 7-8 with `k = omega^2 = 1 / tau^2`:
///
/// $$\tau^2 (\ddot y - \ddot g) = (g - y) + \hat f, \quad \ddot g = 0,$$
///
/// and its learning target `f_hat = tau^2 y'' - (g - y)`. The goal velocity
/// does not enter (the system has no damping term); it is accepted so that
/// both systems share [`TransformationSystem`].
///
/// It conserves energy, so integrate it with [`crate::ExactStep::undamped`]
/// (exact: a rotation per step), [`crate::Integrator::SemiImplicitEuler`]
/// or [`crate::Integrator::Rk4`]; explicit Euler would pump energy into it
/// (its amplification per step is `sqrt(1 + (omega dt)^2) > 1`), which is why
/// it is not offered.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UndampedSystem;

impl UndampedSystem {
    /// The undamped system (it has no parameters; its stiffness is `1 / tau^2`).
    pub const fn new() -> Self {
        Self
    }
}

impl TransformationSystem for UndampedSystem {
    /// $$\ddot y = \frac{(g - y) + \hat f}{\tau^2}$$
    fn acceleration(&self, state: DofState, goal: f64, _goal_vel: f64, tau: f64, f: f64) -> f64 {
        ((goal - state.y) + f) / (tau * tau)
    }

    /// $$\hat f = \tau^2 \ddot y - (g - y)$$
    fn target(&self, y: f64, _v: f64, a: f64, goal: f64, _goal_vel: f64, tau: f64) -> f64 {
        tau * tau * a - (goal - y)
    }
}
