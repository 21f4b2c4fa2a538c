use thiserror::Error;

/// Errors raised when a core value would be invalid.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A coordinate or parameter was NaN or infinite.
    #[error("{what} is not finite (got {value})")]
    NonFinite {
        /// Which quantity was bad.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter was outside its allowed range.
    #[error("{what} must be {expected} (got {value})")]
    OutOfRange {
        /// Which quantity was bad.
        what: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A grid's cell buffer did not match its size.
    #[error("grid of {width}x{height} cells needs {expected} class values, got {got}")]
    GridSize {
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
        /// width * height.
        expected: usize,
        /// Length of the buffer given.
        got: usize,
    },
    /// A `CameraInfo` distortion model the camera model does not implement.
    #[error("distortion model {model:?} with {coefficients} coefficients is not supported (plumb_bob with 5, or none)")]
    UnsupportedDistortion {
        /// The `distortion_model` string.
        model: String,
        /// Number of coefficients in `D`.
        coefficients: usize,
    },
    /// A class table named the same class id twice.
    #[error("class id {0} appears twice in the class table")]
    DuplicateClass(u8),
}
