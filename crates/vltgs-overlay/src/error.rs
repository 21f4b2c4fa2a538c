use thiserror::Error;

/// Everything that can go wrong in this crate. Bad input is reported here, never by a panic.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OverlayError {
    /// A camera or style parameter was NaN, infinite or outside its allowed range.
    #[error("{what} must be {expected} (got {value})")]
    BadParameter {
        /// Which parameter was bad.
        what: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The camera model (`vltgs_core::camera`) refused a parameter (intrinsics, distortion,
    /// mount, image size).
    #[error("camera: {0}")]
    Camera(#[from] vltgs_core::CoreError),
    /// A projection matrix or rigid transform given to [`crate::OverlayCamera::from_projection`]
    /// is not what a rectified camera has.
    #[error("{what} {problem}")]
    Projection {
        /// Which matrix (`image_from_rect`, `rect_from_robot`, `projection` for both).
        what: &'static str,
        /// What was wrong, in words.
        problem: String,
    },
    /// An image had a size this crate cannot work with.
    #[error("{what}: image size {width}x{height} px is not allowed ({expected})")]
    ImageSize {
        /// Which image.
        what: &'static str,
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// What is allowed, in words.
        expected: &'static str,
    },
    /// The frame given to the renderer does not have the size the camera was calibrated for.
    #[error("frame is {got_width}x{got_height} px but the camera model is {width}x{height} px")]
    FrameSizeMismatch {
        /// Camera model width, pixels.
        width: u32,
        /// Camera model height, pixels.
        height: u32,
        /// Frame width, pixels.
        got_width: u32,
        /// Frame height, pixels.
        got_height: u32,
    },
    /// A candidate index named as selected is not among the candidates.
    #[error("selected candidate {selected} is out of range ({count} candidates)")]
    SelectedOutOfRange {
        /// The index given.
        selected: usize,
        /// Number of candidates.
        count: usize,
    },
    /// The image encoder failed.
    #[error("{format} encoding failed: {message}")]
    Encode {
        /// `"JPEG"` or `"PNG"`.
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
}

/// Checks that `value` is finite and positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, OverlayError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(OverlayError::BadParameter { what, expected: "finite and > 0", value })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, OverlayError> {
    if value.is_finite() { Ok(value) } else { Err(OverlayError::BadParameter { what, expected: "finite", value }) }
}
