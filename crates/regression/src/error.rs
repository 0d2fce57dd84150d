//! The crate's error type.

/// Everything that can go wrong in a fit; degenerate problems are typed errors,
/// never NaN weights.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The problem has no kernels or no right-hand sides.
    #[error("a regression needs at least one {what}")]
    EmptyDimension {
        /// `"kernel"` or `"right-hand side"`.
        what: &'static str,
    },
    /// No samples were given.
    #[error("no samples to fit")]
    NoSamples,
    /// The batch solve needs at least as many samples as kernels.
    #[error(
        "{found} samples for {required} kernels: the batch solve needs at least as many samples as kernels"
    )]
    TooFewSamples {
        /// Samples given.
        found: usize,
        /// Samples required (the number of kernels).
        required: usize,
    },
    /// A feature vector has the wrong length.
    #[error("feature vector has length {found}, expected {expected}")]
    FeatureLength {
        /// Length given.
        found: usize,
        /// Number of kernels.
        expected: usize,
    },
    /// A target vector (or slice of phases vs targets) has the wrong length.
    #[error("targets have length {found}, expected {expected}")]
    TargetLength {
        /// Length given.
        found: usize,
        /// Length expected.
        expected: usize,
    },
    /// A target is NaN or infinite.
    #[error("target of sample {sample} (right-hand side {rhs}) is not finite: {value}")]
    NonFiniteTarget {
        /// Index of the sample in the stacked problem.
        sample: usize,
        /// Index of the right-hand side (DOF).
        rhs: usize,
        /// The value.
        value: f64,
    },
    /// A feature is NaN or infinite.
    #[error("feature {index} of sample {sample} is not finite: {value}")]
    NonFiniteFeature {
        /// Index of the sample in the stacked problem.
        sample: usize,
        /// Index of the kernel.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The normal matrix is zero (every feature vanished) or could not be factored.
    #[error("normal matrix is singular (largest eigenvalue {largest_eigenvalue})")]
    Singular {
        /// Largest eigenvalue of the Gram matrix.
        largest_eigenvalue: f64,
    },
    /// The recursive update lost positive definiteness (a numerical breakdown).
    #[error("recursive least squares broke down at sample {sample} (denominator {denominator})")]
    RlsBreakdown {
        /// Index of the sample.
        sample: usize,
        /// The offending denominator $\lambda + \psi^\top P \psi$.
        denominator: f64,
    },
    /// The solution overflowed (targets or features near the `f64` range).
    #[error("weights of right-hand side {rhs} are not finite (overflow)")]
    NonFiniteWeights {
        /// Index of the right-hand side.
        rhs: usize,
    },
    /// A configuration field is out of range.
    #[error("configuration field `{field}` is out of range: {value}")]
    InvalidConfig {
        /// Name of the field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// [`crate::fit_multi_rows`] was asked for LWR, which weighs the raw
    /// kernel activations, not the normalised features it is given.
    #[error("LWR needs the raw kernel activations: fit it from a basis with `fit_multi`")]
    RowsWithoutActivations,
    /// A window of features starts past the last kernel.
    #[error("a window of features starts at kernel {first}, but there are {n_kernels} kernels")]
    WindowStart {
        /// The window's first kernel index given.
        first: usize,
        /// Number of kernels $N$.
        n_kernels: usize,
    },
    /// A sample's nearest center is past the last kernel.
    #[error("a sample's nearest center is kernel {center}, but there are {n_kernels} kernels")]
    CenterIndex {
        /// The center index given.
        center: usize,
        /// Number of kernels $N$.
        n_kernels: usize,
    },
    /// Moments, or a basis, used with another basis' quadrature tables.
    #[error("the quadrature tables are of another basis ({found:?}, expected {expected:?})")]
    QuadratureMismatch {
        /// The tables given.
        found: Option<cyclic_basis::QuadratureKey>,
        /// The tables the moments or the basis need.
        expected: Option<cyclic_basis::QuadratureKey>,
    },
    /// A sample's offset from its nearest center is outside $[-1, 1]$, where
    /// the quadrature tables hold.
    #[error("sample {sample}: offset {offset} from the nearest center is outside [-1, 1]")]
    OffsetRange {
        /// The sample's index among those added.
        sample: usize,
        /// The offset given.
        offset: f64,
    },
    /// Two residual passes of different fits were merged.
    #[error("residual passes of different fits cannot be merged (right-hand side {rhs})")]
    DifferentFits {
        /// The first right-hand side whose weights differ.
        rhs: usize,
    },
    /// The symmetric eigenvalue solver did not converge.
    #[error("symmetric eigenvalue solver did not converge")]
    EigenNoConvergence,
    /// Evaluating the basis failed.
    #[error(transparent)]
    Basis(#[from] cyclic_basis::Error),
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
