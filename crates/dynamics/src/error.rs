//! The crate's error type.

/// Everything a caller can get wrong when building or stepping the systems.
///
/// Every variant carries the offending number so that the message says what
/// was passed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A gain of the damped system (`alpha` or `beta`) is not positive and finite.
    #[error("gain `{name}` must be positive and finite, got {value}")]
    InvalidGain {
        /// Which gain: `"alpha"` or `"beta"`.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// A period is not positive and finite (seconds).
    #[error("period must be positive and finite, got {value} s")]
    InvalidPeriod {
        /// The value passed, in seconds.
        value: f64,
    },
    /// A time step is not positive and finite (seconds).
    #[error("time step must be positive and finite, got {value} s")]
    InvalidTimeStep {
        /// The value passed, in seconds.
        value: f64,
    },
    /// A filter time constant is not positive and finite (seconds or periods).
    #[error("filter time constant must be positive and finite, got {value}")]
    InvalidTimeConstant {
        /// The value passed.
        value: f64,
    },
    /// A time constant `tau` of a transformation system is not positive and
    /// finite (seconds).
    #[error("time constant tau must be positive and finite, got {value} s")]
    InvalidTau {
        /// The value passed, in seconds.
        value: f64,
    },
    /// The scaled step `dt / tau` (times the gains) of an exact step overflows.
    #[error(
        "time step {dt} s is out of range for tau = {tau} s: dt / tau times the gains overflows"
    )]
    StepOutOfRange {
        /// The time step, in seconds.
        dt: f64,
        /// The time constant, in seconds.
        tau: f64,
    },
    /// A value that must be finite (a phase, a filter value or target) is NaN or infinite.
    #[error("`{name}` must be finite, got {value}")]
    NonFinite {
        /// Which quantity.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// The weight vector and the feature vector of a forcing term differ in length.
    #[error("forcing term has {weights} weights but {features} features")]
    LengthMismatch {
        /// Number of weights.
        weights: usize,
        /// Number of normalised features.
        features: usize,
    },
    /// A buffer passed to a [`crate::ForcingTable`] has the wrong length.
    #[error("`{what}` has length {found}, expected {expected}")]
    BufferLength {
        /// Which buffer.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The length required.
        expected: usize,
    },
    /// A window's first kernel is not a kernel index, or the window is
    /// longer than the basis.
    #[error("window of {window} kernels from kernel {first} does not fit {n_kernels} kernels")]
    WindowOutOfRange {
        /// Index of the window's first kernel.
        first: usize,
        /// Kernels in the window.
        window: usize,
        /// Kernels in the basis.
        n_kernels: usize,
    },
}

/// `Result` with this crate's [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Whether `value` is positive and finite (`value.is_finite() && value > 0.0`),
/// by one integer comparison: the positive finite doubles are exactly those
/// whose bits are in `[1, f64::MAX.to_bits()]` (zero, the negative values,
/// infinity and NaN fall outside). The real-time steps test their `dt`
/// with it (the compiler turns the float tests into several bit tests).
#[inline]
#[must_use]
pub fn positive_finite(value: f64) -> bool {
    value.to_bits().wrapping_sub(1) < f64::MAX.to_bits()
}

/// `Ok(value)` if `value` is positive and finite, otherwise `Err(make(value))`.
pub(crate) fn positive(value: f64, make: impl FnOnce(f64) -> Error) -> Result<f64> {
    if positive_finite(value) {
        Ok(value)
    } else {
        Err(make(value))
    }
}

/// `Ok(value)` if `value` is finite, otherwise [`Error::NonFinite`].
pub(crate) fn finite(value: f64, name: &'static str) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { name, value })
    }
}

/// Validates a time step (inlined into the callers' steps, where the
/// oscillator step is).
#[inline]
pub(crate) fn time_step(dt: f64) -> Result<f64> {
    positive(dt, |value| Error::InvalidTimeStep { value })
}

/// Validates a period.
pub(crate) fn period(period: f64) -> Result<f64> {
    positive(period, |value| Error::InvalidPeriod { value })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_finite_is_the_float_test() {
        let values = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            1.0,
            -1.0,
            1e300,
            2e-308,
        ];
        for x in values {
            assert_eq!(positive_finite(x), x.is_finite() && x > 0.0, "{x:e}");
        }
        assert!(positive_finite(f64::MAX) && !positive_finite(f64::INFINITY));
    }
}
