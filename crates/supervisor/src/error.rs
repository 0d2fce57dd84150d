//! The crate's error type.

use crate::events::ActiveSystem;

/// Everything a caller can get wrong when building or driving a
/// [`Supervisor`](crate::Supervisor).
///
/// Every variant carries the offending numbers so that the message says what
/// was passed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The plan has no degrees of freedom.
    #[error("the plan has no degrees of freedom")]
    NoDofs,
    /// The number of start states differs from the number of DOFs.
    #[error("{found} start states given for {expected} degrees of freedom")]
    StartLength {
        /// Start states passed.
        found: usize,
        /// DOFs of the plan.
        expected: usize,
    },
    /// The phase reference DOF does not exist.
    #[error("reference DOF {reference} out of range (the plan has {dofs})")]
    ReferenceOutOfRange {
        /// The plan's reference index.
        reference: usize,
        /// DOFs of the plan.
        dofs: usize,
    },
    /// A DOF index passed to a setter does not exist.
    #[error("DOF {dof} out of range (the supervisor has {dofs})")]
    UnknownDof {
        /// The index passed.
        dof: usize,
        /// DOFs of the supervisor.
        dofs: usize,
    },
    /// A weight vector's length differs from its basis' kernel count.
    #[error("DOF {dof}, system {system:?}: {found} weights for {expected} kernels")]
    WeightCount {
        /// The DOF.
        dof: usize,
        /// Which of its systems.
        system: ActiveSystem,
        /// Weights given.
        found: usize,
        /// Kernels of the basis.
        expected: usize,
    },
    /// A number of the plan or a setter argument is NaN or infinite.
    #[error("`{name}` of DOF {dof:?} must be finite, got {value}")]
    NonFinite {
        /// Which quantity.
        name: &'static str,
        /// The DOF it belongs to (`None` for plan-wide values).
        dof: Option<usize>,
        /// The value passed.
        value: f64,
    },
    /// An amplitude (or amplitude scale) is negative.
    #[error("`{name}` of DOF {dof:?} must be non-negative, got {value}")]
    NegativeAmplitude {
        /// Which amplitude.
        name: &'static str,
        /// The DOF (`None` for the amplitude scale).
        dof: Option<usize>,
        /// The value passed.
        value: f64,
    },
    /// A positive quantity (period, duration, time step, schedule fraction) is not
    /// positive and finite.
    #[error("`{name}` must be positive and finite, got {value}")]
    NotPositive {
        /// Which quantity: `"period"`, `"duration"`, `"dt"`, a schedule field.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// The onset fraction must lie in `[0, 1)`.
    #[error("onset_fraction must be finite and in [0, 1), got {value}")]
    InvalidOnsetFraction {
        /// The value passed.
        value: f64,
    },
    /// Transitions of a DOF are not in increasing `at_phase`.
    #[error("DOF {dof}: transition {index} at phase {at_phase} does not follow {previous}")]
    TransitionOrder {
        /// The DOF.
        dof: usize,
        /// Index of the offending transition.
        index: usize,
        /// Its `at_phase` (rad).
        at_phase: f64,
        /// The previous transition's `at_phase` (rad).
        previous: f64,
    },
    /// A DOF has more transitions than [`ActiveSystem::Transition`] can index.
    #[error("DOF {dof}: {found} transitions, at most {max}")]
    TooManyTransitions {
        /// The DOF.
        dof: usize,
        /// Transitions in its plan.
        found: usize,
        /// [`MAX_TRANSITIONS`](crate::MAX_TRANSITIONS).
        max: usize,
    },
    /// A basis could not be built (kernel count, width, interval).
    #[error("basis: {0}")]
    Basis(#[from] cyclic_basis::Error),
    /// A dynamics component rejected a value (gains, period, filter).
    #[error("dynamics: {0}")]
    Dynamics(#[from] cyclic_dynamics::Error),
}

/// `Result` with this crate's [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// `Ok(value)` if finite, otherwise [`Error::NonFinite`].
pub(crate) fn finite(value: f64, name: &'static str, dof: Option<usize>) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { name, dof, value })
    }
}

/// `Ok(value)` if positive and finite, otherwise [`Error::NotPositive`].
pub(crate) fn positive(value: f64, name: &'static str) -> Result<f64> {
    if cyclic_dynamics::positive_finite(value) {
        Ok(value)
    } else {
        Err(Error::NotPositive { name, value })
    }
}

/// `Ok(value)` if finite and non-negative.
pub(crate) fn amplitude(value: f64, name: &'static str, dof: Option<usize>) -> Result<f64> {
    let value = finite(value, name, dof)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::NegativeAmplitude { name, dof, value })
    }
}
