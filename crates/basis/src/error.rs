//! The crate's error type.

/// Everything a caller can get wrong when building or evaluating a basis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A basis needs at least one kernel.
    #[error("a basis needs at least one kernel, found {found}")]
    TooFewKernels {
        /// Kernels requested.
        found: usize,
        /// Minimum number of kernels.
        required: usize,
    },
    /// The width (factor) must be finite and positive.
    #[error("kernel width factor must be finite and > 0, found {width}")]
    InvalidWidth {
        /// The rejected width factor.
        width: f64,
    },
    /// An explicitly given center is not finite.
    #[error("kernel center {index} is not finite: {value}")]
    NonFiniteCenter {
        /// Index of the center.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The number of explicit centers differs from `n_kernels`.
    #[error("{found} centers given for {expected} kernels")]
    CenterCount {
        /// Centers given.
        found: usize,
        /// Kernels configured.
        expected: usize,
    },
    /// The phase interval of a Gaussian basis is empty, reversed or not finite.
    #[error("phase interval [{s0}, {s1}] must be finite with s0 < s1")]
    InvalidInterval {
        /// Interval start.
        s0: f64,
        /// Interval end.
        s1: f64,
    },
    /// An output buffer has the wrong length.
    #[error("buffer has length {found}, the basis has {expected} kernels")]
    BufferLength {
        /// Length of the buffer passed.
        found: usize,
        /// Number of kernels.
        expected: usize,
    },
    /// The phase at which the basis is evaluated is not finite.
    #[error("phase is not finite: {phase}")]
    NonFinitePhase {
        /// The rejected phase.
        phase: f64,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
