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
    /// Time stamps and values differ in length.
    #[error("length mismatch: {t_len} time stamps but {x_len} values")]
    LengthMismatch {
        /// Number of time stamps.
        t_len: usize,
        /// Number of values.
        x_len: usize,
    },
    /// A time stamp or value is NaN or infinite.
    #[error("non-finite {what} at sample {index}")]
    NonFinite {
        /// `"time"` or `"value"`.
        what: &'static str,
        /// Sample index.
        index: usize,
    },
    /// Time stamps must increase strictly.
    #[error("time does not increase at sample {index}: {previous} then {current}")]
    NonIncreasingTime {
        /// Index of the offending sample.
        index: usize,
        /// Time stamp before it.
        previous: f64,
        /// Its time stamp.
        current: f64,
    },
    /// A configuration field or argument is out of its valid range.
    #[error("invalid {name}: {value} (expected {expected})")]
    InvalidParameter {
        /// Field or argument name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The autocorrelation shows no repeating pattern.
    #[error(
        "no period found: autocorrelation has no maximum above {threshold} within {max_lag_seconds} s"
    )]
    NoPeriod {
        /// Relative height a maximum must reach.
        threshold: f64,
        /// Longest lag searched, in the input's time unit.
        max_lag_seconds: f64,
    },
    /// Too few peaks or valleys for the requested quantity.
    #[error("too few extrema: {found}, need at least {required}")]
    TooFewExtrema {
        /// Extrema found.
        found: usize,
        /// Extrema needed.
        required: usize,
    },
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
