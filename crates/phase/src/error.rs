//! The crate's one error type.

/// Everything a caller can get wrong when estimating phase.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A per-sample slice does not have as many samples as the time axis.
    #[error("slice `{name}` has {found} samples, expected {expected}")]
    LengthMismatch {
        /// Name of the offending slice.
        name: &'static str,
        /// Length of the time axis.
        expected: usize,
        /// Length of the slice.
        found: usize,
    },
    /// A slice that must hold data is empty.
    #[error("`{name}` is empty")]
    Empty {
        /// Name of the empty slice.
        name: &'static str,
    },
    /// Fewer samples than the method needs.
    #[error("too few samples: {found}, need at least {required}")]
    TooFewSamples {
        /// Samples given.
        found: usize,
        /// Samples needed.
        required: usize,
    },
    /// A value is NaN or infinite.
    #[error("`{name}[{index}]` is not finite ({value})")]
    NonFinite {
        /// Name of the slice.
        name: &'static str,
        /// Sample index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// An instantaneous period is zero or negative.
    #[error("period[{index}] = {value} is not positive")]
    NonPositivePeriod {
        /// Sample index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// An instantaneous amplitude is negative.
    #[error("amplitude[{index}] = {value} is negative")]
    NegativeAmplitude {
        /// Sample index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// Times (sample times or event times) do not strictly increase.
    #[error("`{name}` does not strictly increase at index {index} ({previous} then {value})")]
    NonIncreasing {
        /// Name of the slice.
        name: &'static str,
        /// Index of the first offending value.
        index: usize,
        /// The value before it.
        previous: f64,
        /// The offending value.
        value: f64,
    },
    /// A protophase given to the map fit decreases or steps by `2 pi` or more.
    #[error("protophase step {step} at index {index} is outside [0, 2 pi)")]
    BadProtophaseStep {
        /// Index of the sample after the step.
        index: usize,
        /// The step `theta[index] - theta[index - 1]`.
        step: f64,
    },
    /// The velocity never reaches the onset threshold.
    #[error("the motion never starts: |v| stays below {fraction} w A over {samples} samples")]
    NoMotion {
        /// Onset fraction in use.
        fraction: f64,
        /// Samples inspected.
        samples: usize,
    },
    /// An empty list of demonstrations.
    #[error("no demonstrations given")]
    NoDemos,
    /// No demonstration holds a complete protophase cycle to fit the phase map.
    #[error("no complete steady cycle in {demos} demonstrations to fit the phase map")]
    NoSteadyCycle {
        /// Demonstrations inspected.
        demos: usize,
    },
    /// Too few peaks for the peak-interpolated phase.
    #[error("{found} peaks, need at least {required}")]
    TooFewPeaks {
        /// Peaks given.
        found: usize,
        /// Peaks needed.
        required: usize,
    },
    /// The spectrum has no usable peak (e.g. a constant signal).
    #[error("no spectral peak between {min_frequency} and {max_frequency} Hz-equivalent")]
    NoSpectralPeak {
        /// Lowest frequency searched (cycles per time unit).
        min_frequency: f64,
        /// Highest frequency searched (cycles per time unit).
        max_frequency: f64,
    },
    /// A configuration field is out of range.
    #[error("invalid config: `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Field name.
        field: &'static str,
        /// The value found.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// Tabulated phase-map values violate the map's invariants.
    #[error("invalid phase map at knot {index}: {reason}")]
    InvalidMap {
        /// Knot index.
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// One demonstration of a set failed.
    #[error("demonstration {index}: {source}")]
    Demo {
        /// Index of the demonstration in the set.
        index: usize,
        /// What went wrong with it.
        source: Box<Error>,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Tags an error with the index of the demonstration it came from.
    pub(crate) fn in_demo(self, index: usize) -> Self {
        Error::Demo {
            index,
            source: Box::new(self),
        }
    }
}
