//! The crate's one error type.

/// Everything that can go wrong reading or analysing a demonstration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // --- trajectory and CSV input ---
    /// The input holds no bytes at all.
    #[error("{source_name}: the file is empty")]
    Empty {
        /// File name or other label of the input.
        source_name: String,
    },
    // --- analysis ---
    /// The signal has fewer samples than the analysis needs.
    #[error("too few samples: {found}, need at least {required}")]
    TooFewSamples {
        /// Samples given.
        found: usize,
        /// Samples needed.
        required: usize,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
