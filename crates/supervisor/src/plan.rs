//! What the supervisor runs: the learned systems of every DOF and the
//! schedule parameters. Built by the facade's learner, serialized inside a
//! model.

use serde::{Deserialize, Serialize};

use cyclic_basis::{BasisConfig, GaussianConfig};

/// An undamped mass-spring system (paper eqs. 7-10) over a span of phase:
/// `tau^2 y'' = (g - y) + A * sum_i w_i psi_i(s) / sum_i psi_i(s)`, with
/// Gaussian kernels `psi_i` on `[s_start, s_end]`.
///
/// The start-up system is indexed by the *clock* phase
/// `s = phi_0 + 2 pi t / T` (t from the start of the reproduction); a
/// transition system by the canonical phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UndampedPlan {
    /// Gaussian kernels (count, width relative to the spacing).
    pub basis: GaussianConfig,
    /// First kernel center (rad).
    pub s_start: f64,
    /// Last kernel center (rad).
    pub s_end: f64,
    /// Weights `w_i`, one per kernel (per unit amplitude).
    pub weights: Vec<f64>,
    /// Goal `g` of the spring (demo units): the median baseline.
    pub goal: f64,
    /// Amplitude `A` the forcing term is multiplied by.
    pub amplitude: f64,
}

/// The damped system (eq. 2) of the steady cycles, switching form: the goal
/// is the *peak level* (the paper's choice, Section IV).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampedPlan {
    /// Von Mises weights `w_i` (per unit amplitude), one per kernel of
    /// [`Plan::basis`].
    pub weights: Vec<f64>,
    /// Goal: the peak level at the start of the motion (demo units).
    pub goal: f64,
    /// Goal velocity per stroke: the goal moves as
    /// `g(phi) = goal + goal_per_cycle * (phi - phi_handover) / (2 pi)`
    /// (0 for a coordinate that does not translate).
    pub goal_per_cycle: f64,
    /// Amplitude `A`.
    pub amplitude: f64,
}

/// Most transitions one DOF's plan may have: [`ActiveSystem::Transition`]
/// indexes them with a `u16`.
///
/// [`ActiveSystem::Transition`]: crate::ActiveSystem::Transition
pub const MAX_TRANSITIONS: usize = 1 << 16;

/// A baseline/amplitude change (paper Figs. 6-7): the half-cycle around it
/// is reproduced by an undamped transition system, then the damped system
/// takes over with the new goal and amplitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionPlan {
    /// Unwrapped canonical phase at which the transition system takes over
    /// (rad, on the same branch as [`Plan::initial_phase`]).
    pub at_phase: f64,
    /// The transition system, indexed by the canonical phase.
    pub system: UndampedPlan,
    /// Damped goal after the change.
    pub new_goal: f64,
    /// Amplitude after the change.
    pub new_amplitude: f64,
}

/// Everything one DOF needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofPlan {
    /// The start-up system (clock phase).
    pub startup: UndampedPlan,
    /// The steady damped system.
    pub damped: DampedPlan,
    /// Baseline/amplitude changes, in increasing `at_phase`.
    pub transitions: Vec<TransitionPlan>,
    /// Where the motion comes to rest at the end (demo units): the mean
    /// final position of the demonstrations.
    pub final_position: f64,
}

/// Schedule parameters (DESIGN.md, "Switching supervisor").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchingConfig {
    /// Motion onset: the detrended velocity must exceed this fraction of
    /// `omega A` before a sign change counts as an extremum. Default `0.1`.
    pub onset_fraction: f64,
    /// Phase-based fallback: switch if no extremum happened within this
    /// many periods of the start. Default `1.5`.
    pub fallback_periods: f64,
    /// The hand-over goal offset `delta` fades to 0 over this many periods
    /// (smoothstep). Default `0.5`.
    pub blend_periods: f64,
    /// The forcing term fades out over the last this-many periods. Default `0.5`.
    pub ending_periods: f64,
}

impl Default for SwitchingConfig {
    fn default() -> Self {
        Self {
            onset_fraction: 0.1,
            fallback_periods: 1.5,
            blend_periods: 0.5,
            ending_periods: 0.5,
        }
    }
}

/// The whole switching scheme of a model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Damping gain `alpha` of eq. 2.
    pub alpha: f64,
    /// Stiffness gain `beta` of eq. 2.
    pub beta: f64,
    /// Von Mises basis of the damped systems.
    pub basis: BasisConfig,
    /// Index of the phase reference DOF.
    pub reference: usize,
    /// Mean initial phase of the demonstrations (rad): the canonical and
    /// clock phases start here.
    pub initial_phase: f64,
    /// Unwrapped phase of the reference DOF's first hand-over extremum in
    /// the demonstrations (rad): the canonical phase is set to it at the
    /// reference DOF's hand-over (0 + 2 pi k for a peak, `phi_v + 2 pi k` for
    /// a valley).
    pub handover_phase: f64,
    /// Phase of the reference coordinate's valleys (rad, in `[0, 2 pi)`).
    pub valley_phase: f64,
    /// Per DOF, in column order.
    pub dofs: Vec<DofPlan>,
    /// Schedule parameters.
    pub switching: SwitchingConfig,
}
