use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong in `vltgs-walkable`. Bad input is one of these, never a panic.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WalkableError {
    /// A number outside its range.
    #[error("{what} must be {expected}, got {value}")]
    Parameter {
        /// What the number is.
        what: &'static str,
        /// The range it must lie in.
        expected: &'static str,
        /// The number given.
        value: f64,
    },
    /// An image the model cannot read (empty, or of the wrong size for a label image).
    #[error("image {what}: {reason}")]
    Image {
        /// Which image.
        what: String,
        /// Why.
        reason: String,
    },
    /// A weight file that is not this crate's, of another format version, or damaged.
    #[error("weight file: {0}")]
    WeightFormat(String),
    /// burn could not save or load the tensors.
    #[error("weights: {0}")]
    Weights(String),
    /// A configuration that does not parse or does not fit.
    #[error("configuration: {0}")]
    Config(String),
    /// Reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Training failed (diverged, or a checkpoint that does not fit).
    #[error("training: {0}")]
    Training(String),
}

pub(crate) fn in_range(
    what: &'static str,
    expected: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<(), WalkableError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(WalkableError::Parameter { what, expected, value })
    }
}
