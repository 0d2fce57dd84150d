//! The facade's error type: every lower crate's error, plus the facade's own.

/// Everything that can go wrong learning, reproducing or loading a model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or analysing a demonstration failed.
    #[error(transparent)]
    Signal(#[from] cyclic_signal::Error),
    /// Phase estimation failed.
    #[error(transparent)]
    Phase(#[from] cyclic_phase::Error),
    /// A basis configuration is invalid.
    #[error(transparent)]
    Basis(#[from] cyclic_basis::Error),
    /// The weight regression failed.
    #[error(transparent)]
    Regression(#[from] cyclic_regression::Error),
    /// A dynamical-system parameter is invalid.
    #[error(transparent)]
    Dynamics(#[from] cyclic_dynamics::Error),
    /// The switching supervisor rejected its plan or a setting.
    #[error(transparent)]
    Supervisor(#[from] cyclic_supervisor::Error),
    /// A demonstration has too few cycles of its reference coordinate.
    #[error(
        "demo {demo} ({source_name}): reference `{reference}` has {found} cycles, need at least {required}"
    )]
    TooFewCycles {
        /// 0-based demonstration index.
        demo: usize,
        /// The demonstration's source label.
        source_name: String,
        /// Reference coordinate.
        reference: String,
        /// Complete cycles found.
        found: usize,
        /// Cycles needed.
        required: usize,
    },
    /// The demonstrations' period is too short for their sampling: fewer
    /// than [`crate::MIN_SAMPLES_PER_CYCLE`] samples per cycle (noise taken
    /// for cycles), so no model can be learned or stepped at that rate.
    #[error(
        "mean period {period:.4} s is only {samples_per_cycle:.1} samples of {dt} s per cycle (need at least {required}): the cycles found are noise, not motion"
    )]
    UnresolvedPeriod {
        /// Mean period of the reference coordinate (s).
        period: f64,
        /// Median sampling step of the demonstrations (s).
        dt: f64,
        /// `period / dt`.
        samples_per_cycle: f64,
        /// The minimum, [`crate::MIN_SAMPLES_PER_CYCLE`].
        required: f64,
    },
    /// The phase reference coordinate of a demonstration has no usable cycles.
    #[error("demo {demo} ({source_name}): reference coordinate `{reference}`: {message}")]
    Reference {
        /// 0-based demonstration index.
        demo: usize,
        /// The demonstration's source label.
        source_name: String,
        /// Reference coordinate.
        reference: String,
        /// What the analysis said.
        message: String,
    },
    /// The requested reference coordinate does not exist.
    #[error("no coordinate `{name}` to use as the phase reference (available: {available})")]
    UnknownReference {
        /// The requested name.
        name: String,
        /// The coordinates, comma separated.
        available: String,
    },
    /// A learner setting is out of range.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidConfig {
        /// Setting name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A reproduction or runner setting is out of range.
    #[error("invalid {name} {value}: {reason}")]
    InvalidSpec {
        /// Setting name (`period`, `dt`, `duration`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A per-DOF vector has the wrong length.
    #[error("{what} has {found} values, the model has {expected} coordinates")]
    DofCount {
        /// Which input.
        what: &'static str,
        /// Values given.
        found: usize,
        /// Coordinates in the model.
        expected: usize,
    },
    /// The reproduced state stopped being finite: the settings make the
    /// integration unstable (gains far too stiff for the time step).
    #[error(
        "the motion diverged at t = {t} s: coordinate {dof} is no longer finite (gains too stiff for the time step?)"
    )]
    Diverged {
        /// Time of the first non-finite sample (s).
        t: f64,
        /// 0-based coordinate index.
        dof: usize,
    },
    /// The time step is beyond the integrator's stability limit on the damped
    /// system (eq. 2) at the requested period
    /// ([`crate::max_stable_dt`]): the motion would blow up.
    #[error(
        "dt {dt} s is too large for period {period} s: with {integrator} the damped system (alpha {alpha}, beta {beta}) is stable only for dt below {max_dt:.4e} s; use a smaller dt or rk4"
    )]
    UnstableStep {
        /// The time step asked for (s).
        dt: f64,
        /// The largest stable time step (s).
        max_dt: f64,
        /// The reproduction period (s).
        period: f64,
        /// The integrator's name.
        integrator: &'static str,
        /// The model's gains.
        alpha: f64,
        /// The model's gains.
        beta: f64,
    },
    /// A DOF index or name does not exist in the model.
    #[error("no coordinate {0} in the model")]
    UnknownDof(String),
    /// A model file was written by an incompatible version.
    #[error(
        "model format version {found} is not supported (this library reads version {supported})"
    )]
    UnsupportedVersion {
        /// Version in the file.
        found: u32,
        /// Version this library reads.
        supported: u32,
    },
    /// A model file could not be decoded.
    #[error("{source_name}: not a valid model file: {message}")]
    Decode {
        /// File name or label.
        source_name: String,
        /// What the decoder said.
        message: String,
    },
    /// A decoded model is inconsistent (edited by hand, corrupted).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// A model file name has no known extension.
    #[error("{0}: unknown model format (use .msgpack or .json)")]
    UnknownFormat(String),
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io {
        /// File path.
        path: String,
        /// What the operating system said.
        message: String,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `value` is positive and finite.
pub(crate) fn positive_spec(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidSpec {
            name,
            value,
            reason: "must be positive and finite",
        })
    }
}
