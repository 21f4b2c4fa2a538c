//! The crate's one error type.

use vltgs_sim::ScenarioKind;

/// What can go wrong in a benchmark run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A protocol or method setting is out of range.
    #[error("invalid {what}: expected {expected}, got {value}")]
    InvalidParameter {
        /// The setting.
        what: &'static str,
        /// What it must be.
        expected: &'static str,
        /// What it was.
        value: f64,
    },
    /// A scene seed that belongs to the training split (seeds ≥ [`crate::TRAINING_SEED_START`]).
    #[error("scene seed {seed} is in the training split (seeds >= {start}); benchmark seeds must be below it")]
    TrainingSeed {
        /// The offending seed.
        seed: u64,
        /// The first training seed.
        start: u64,
    },
    /// The VLM selector was asked for but none is configured.
    #[error("selector 'vlm' needs a VLM (give a base URL); none is configured")]
    NoVlm,
    /// A path that cannot be scored (empty, or of zero length after adding the robot's origin).
    #[error("cannot score the {what}: {reason}")]
    Unscorable {
        /// Which path.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// A method produced no candidate for a frame.
    #[error("{method} produced no candidate for {scenario:?} seed {seed} frame {frame}")]
    NoCandidates {
        /// The method.
        method: String,
        /// The scenario.
        scenario: ScenarioKind,
        /// The scene seed.
        seed: u64,
        /// The frame index.
        frame: usize,
    },
    /// A vlm-eval set or answer file is not what `vltgs vlm-eval make` writes.
    #[error("{what}: {reason}")]
    SetFile {
        /// The file (`set.json`, `frames.jsonl`).
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A file or directory the demo writes could not be written.
    #[error("{}: {reason}", .path.display())]
    Output {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The cause.
        reason: String,
    },
    /// A recording could not be read.
    #[error("{0}")]
    Io(#[from] vltgs_io::IoError),
    /// The simulator failed.
    #[error("simulator: {0}")]
    Sim(#[from] vltgs_sim::SimError),
    /// The CVAE failed.
    #[error("CVAE: {0}")]
    Cvae(#[from] vltgs_cvae::CvaeError),
    /// Pooling or dedup failed.
    #[error("candidates: {0}")]
    Candidates(#[from] vltgs_candidates::CandidateError),
    /// Drawing or encoding the image failed.
    #[error("overlay: {0}")]
    Overlay(#[from] vltgs_overlay::OverlayError),
    /// A selector failed.
    #[error("selector: {0}")]
    Vlm(#[from] vltgs_vlm::VlmError),
    /// A metric failed.
    #[error("metrics: {0}")]
    Metrics(#[from] vltgs_metrics::MetricsError),
    /// The obstacle field refused its settings.
    #[error("obstacles: {0}")]
    Dwa(#[from] vltgs_dwa::DwaError),
    /// A core type refused its input.
    #[error("core: {0}")]
    Core(#[from] vltgs_core::CoreError),
    /// The robot loop (profile, perception, controller, simulated robot) failed in a
    /// closed-loop drive.
    #[error("{0}")]
    Husky(#[from] vltgs_husky::HuskyError),
    /// The walkable-ground model failed.
    #[error("walkable-ground model: {0}")]
    Walkable(#[from] vltgs_walkable::WalkableError),
    /// A closed-loop argument (a route name, a setting) is not what would do.
    #[error("{what} {value:?}: expected {expected}")]
    Argument {
        /// What the argument is.
        what: &'static str,
        /// Its value as given.
        value: String,
        /// What would do.
        expected: &'static str,
    },
}
