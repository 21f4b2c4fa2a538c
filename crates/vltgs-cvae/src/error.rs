use thiserror::Error;

/// Everything that can go wrong in `vltgs-cvae`. Bad input is always one of these, never a panic.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CvaeError {
    /// The generator was given the wrong number of LiDAR scans (the network stacks exactly
    /// [`crate::MtgConfig::scans`] consecutive scans as channels).
    #[error("the network takes {expected} consecutive LiDAR scans, got {got}")]
    ScanCount {
        /// Scans the configuration needs.
        expected: usize,
        /// Scans given.
        got: usize,
    },
    /// A range image had another size than the network expects.
    #[error("range image {what} is {got}, the network expects {expected}")]
    RangeImageShape {
        /// Which dimension (`"rows"`, `"columns"`, `"channels"`).
        what: &'static str,
        /// Size the configuration needs.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// The wrong number of velocity samples.
    #[error("the network takes the last {expected} velocity samples, got {got}")]
    VelocityCount {
        /// Samples the configuration needs.
        expected: usize,
        /// Samples given.
        got: usize,
    },
    /// A velocity sample was NaN or infinite.
    #[error("velocity sample {index} is not finite (v = {v} m/s, omega = {omega} rad/s)")]
    NonFiniteVelocity {
        /// Index of the sample.
        index: usize,
        /// Linear velocity, m/s.
        v: f64,
        /// Angular velocity, rad/s.
        omega: f64,
    },
    /// A batch call got inputs of different lengths, or none.
    #[error("batch has {frames} frames of scans but {velocities} velocity histories")]
    BatchMismatch {
        /// Frames of scans.
        frames: usize,
        /// Velocity histories.
        velocities: usize,
    },
    /// A configuration that cannot build a network.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// A range-image or projection parameter out of range.
    #[error("{what} must be {expected} (got {value})")]
    Parameter {
        /// Which parameter.
        what: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A weight file that is not one of ours, or of an unsupported format version.
    #[error("not a vltgs-cvae weight file: {0}")]
    WeightFormat(String),
    /// A weight file whose stored configuration differs from the one asked for.
    #[error("weight file was made for another configuration: {0}")]
    ConfigMismatch(String),
    /// The tensors of a weight file do not fit the network (missing, extra or wrongly shaped).
    #[error("weights do not fit the network: {0}")]
    Weights(String),
    /// Reading a weight file failed.
    #[error("cannot read weight file {path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The network produced a non-finite waypoint (corrupt weights).
    #[error("the network produced a non-finite waypoint (path {path}, step {step}): check the weights")]
    NonFiniteOutput {
        /// Path index.
        path: usize,
        /// Waypoint index.
        step: usize,
    },
    /// A training-dataset record or shard that cannot be decoded, or a sample the trainer cannot
    /// use.
    #[error("training data: {0}")]
    Dataset(String),
    /// A training file (checkpoint directory, loss history) that cannot be read, written or
    /// parsed.
    #[error("{}: {reason}", .path.display())]
    TrainingFile {
        /// The file or directory.
        path: std::path::PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// Training diverged or its optimizer state could not be saved or restored.
    #[error("training: {0}")]
    Training(String),
    /// A range image could not be built (empty scan, a ring beyond the rows, bad values).
    #[error(transparent)]
    Core(#[from] vltgs_core::CoreError),
}
