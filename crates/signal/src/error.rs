//! The crate's one error type.

/// Everything that can go wrong reading or analysing a demonstration.
///
/// Input errors name the source (file name or label), the 1-based row (the
/// header is row 1) and the column, so a user can find the cell.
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
    /// The input has a header but no data rows.
    #[error("{source_name}: only a header, no data rows")]
    HeaderOnly {
        /// File name or other label of the input.
        source_name: String,
    },
    /// The first column of the header is not `t`.
    #[error("{source_name}: row 1: the first column must be `t` (time in s), found `{found}`")]
    MissingTime {
        /// File name or other label of the input.
        source_name: String,
        /// What the first header cell says.
        found: String,
    },
    /// The header names no coordinate after `t`.
    #[error("{source_name}: no coordinate columns after `t`")]
    NoCoordinates {
        /// File name or other label of the input.
        source_name: String,
    },
    /// Two header cells carry the same name.
    #[error("{source_name}: row 1, column {column}: duplicate column name `{name}`")]
    DuplicateColumn {
        /// File name or other label of the input.
        source_name: String,
        /// The repeated name.
        name: String,
        /// 1-based column of the second occurrence.
        column: usize,
    },
    /// A requested coordinate is not in the header.
    #[error("{source_name}: no column `{name}` (available: {available})")]
    UnknownColumn {
        /// File name or other label of the input.
        source_name: String,
        /// The requested name.
        name: String,
        /// The header's coordinate names, comma separated.
        available: String,
    },
    /// A row has a different number of cells than the header.
    #[error("{source_name}: row {row}: {found} cells, the header has {expected}")]
    RaggedRow {
        /// File name or other label of the input.
        source_name: String,
        /// 1-based row.
        row: usize,
        /// Cells in the header.
        expected: usize,
        /// Cells in this row.
        found: usize,
    },
    /// A cell is not a number.
    #[error("{source_name}: row {row}, column `{column}`: `{cell}` is not a number")]
    NonNumeric {
        /// File name or other label of the input.
        source_name: String,
        /// 1-based row.
        row: usize,
        /// Column name.
        column: String,
        /// The cell's text (truncated to 40 characters).
        cell: String,
    },
    /// A cell is NaN or infinite.
    #[error("{source_name}: row {row}, column `{column}`: value {value} is not finite")]
    NonFinite {
        /// File name or other label of the input.
        source_name: String,
        /// 1-based row (for slice input: 0-based sample index).
        row: usize,
        /// Column name.
        column: String,
        /// The value.
        value: f64,
    },
    /// Time goes backwards.
    #[error("{source_name}: row {row}: time {current} s is before the previous {previous} s")]
    TimeNotIncreasing {
        /// File name or other label of the input.
        source_name: String,
        /// 1-based row (for slice input: 0-based sample index).
        row: usize,
        /// Previous time stamp.
        previous: f64,
        /// This time stamp.
        current: f64,
    },
    /// Two samples carry the same time stamp.
    #[error("{source_name}: row {row}: duplicate time stamp {t} s")]
    DuplicateTime {
        /// File name or other label of the input.
        source_name: String,
        /// 1-based row (for slice input: 0-based sample index).
        row: usize,
        /// The repeated time stamp.
        t: f64,
    },
    /// Fewer samples than a trajectory needs.
    #[error("{source_name}: {found} samples, need at least {required}")]
    TooFewRows {
        /// File name or other label of the input.
        source_name: String,
        /// Samples given.
        found: usize,
        /// Samples needed.
        required: usize,
    },
    /// Slice input whose lengths disagree.
    #[error("{source_name}: column `{column}` has {found} samples, time has {expected}")]
    LengthMismatch {
        /// Label of the input.
        source_name: String,
        /// Column name.
        column: String,
        /// Samples in the time vector.
        expected: usize,
        /// Samples in the column.
        found: usize,
    },
    /// Demonstrations of one set do not carry the same coordinates.
    #[error(
        "demo {demo} ({source_name}): coordinates [{found}] differ from the first demo's [{expected}]"
    )]
    MismatchedCoordinates {
        /// 0-based index of the offending demonstration.
        demo: usize,
        /// Its source label.
        source_name: String,
        /// The first demonstration's coordinate names.
        expected: String,
        /// This demonstration's coordinate names.
        found: String,
    },
    /// The file is larger than the configured limit.
    #[error("{source_name}: {bytes} bytes is over the limit of {limit} bytes for a demonstration")]
    TooLarge {
        /// File name.
        source_name: String,
        /// File size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The file could not be read.
    #[error("{source_name}: {message}")]
    Io {
        /// File name.
        source_name: String,
        /// What the operating system said.
        message: String,
    },
    /// No demonstrations were given.
    #[error("no demonstrations given")]
    NoDemos,
    // --- analysis ---
    /// Time stamps and values differ in length.
    #[error("length mismatch: {t_len} time stamps but {x_len} values")]
    SliceLengthMismatch {
        /// Number of time stamps.
        t_len: usize,
        /// Number of values.
        x_len: usize,
    },
    /// A time stamp or value is NaN or infinite.
    #[error("non-finite {what} at sample {index}")]
    NonFiniteSample {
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
