//! The report crate's error type.

/// Everything that can go wrong drawing figures or building the report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Learning, reproducing or evaluating failed.
    #[error(transparent)]
    Dmp(#[from] cyclic_dmp::Error),
    /// Reading a demonstration failed.
    #[error(transparent)]
    Signal(#[from] cyclic_dmp::signal::Error),
    /// The plotting backend failed.
    #[error("drawing figure `{figure}`: {message}")]
    Draw {
        /// The figure being drawn.
        figure: String,
        /// What the backend said.
        message: String,
    },
    /// A coordinate name that the demonstrations do not have.
    #[error("no coordinate `{name}` (available: {available})")]
    UnknownCoordinate {
        /// The requested name.
        name: String,
        /// The coordinates, comma separated.
        available: String,
    },
    /// A figure needs more coordinates than the demonstrations have.
    #[error("figure `{figure}` needs {required} coordinates, the demonstrations have {found}")]
    TooFewCoordinates {
        /// The figure.
        figure: String,
        /// Coordinates needed.
        required: usize,
        /// Coordinates present.
        found: usize,
    },
    /// No demonstrations were given.
    #[error("no demonstrations given")]
    NoDemonstrations,
    /// A figure kind name that does not exist.
    #[error("no figure kind `{name}` (available: {available})")]
    UnknownFigure {
        /// The requested name.
        name: String,
        /// The kinds, comma separated.
        available: String,
    },
    /// A PNG scale that is not a finite positive number.
    #[error("PNG scale must be finite and positive, got {scale}")]
    BadScale {
        /// The requested scale.
        scale: f32,
    },
    /// The PNG would be empty or larger than the limit.
    #[error("PNG of {width} x {height} pixels is out of range (1 to {max} per side)")]
    PngTooLarge {
        /// Requested width, pixels.
        width: f64,
        /// Requested height, pixels.
        height: f64,
        /// Largest side allowed, pixels.
        max: u32,
    },
    /// The rasteriser could not read the SVG or encode the PNG.
    #[error("rasterising SVG to PNG: {message}")]
    Rasterize {
        /// What the rasteriser said.
        message: String,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
