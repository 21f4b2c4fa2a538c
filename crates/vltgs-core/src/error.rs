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
    /// A range image was asked of no scan at all.
    #[error("a range image needs at least one LiDAR scan, got none")]
    NoScans,
    /// A point cloud had no point at all (a dropped or failed driver message).
    #[error("LiDAR scan {index} is empty: no finite point to build a range image from")]
    EmptyScan {
        /// Index of the scan in the input slice.
        index: usize,
    },
    /// A point's ring number does not fit the range image's rows (a sensor with more beams than
    /// the image has rows).
    #[error(
        "point has ring {ring} but the range image has only {rows} rows (a LiDAR other than a VLP-16 goes by elevation: RowSource::Elevation)"
    )]
    RingOutOfRange {
        /// The point's ring.
        ring: u16,
        /// Rows of the image.
        rows: usize,
    },
    /// A range image's values did not match its size.
    #[error("range image {what} is {got}, expected {expected}")]
    RangeImageShape {
        /// Which dimension.
        what: &'static str,
        /// Size needed.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// A range image held a NaN, infinite or negative value.
    #[error("range image value at channel {channel}, row {row}, column {column} is invalid ({value} m)")]
    InvalidRange {
        /// Channel (scan) index.
        channel: usize,
        /// Row (ring) index.
        row: usize,
        /// Column index.
        column: usize,
        /// The value, metres.
        value: f32,
    },
}
