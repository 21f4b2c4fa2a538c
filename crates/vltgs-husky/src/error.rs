//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while wiring and running the loop.
///
/// Each message is whole (it names the cause), so no variant also reports the cause as its
/// `source()`: under `anyhow` and the like the cause would print twice. The wrapped error is
/// still there to match on (`HuskyError::Vlm(e)`, `File { cause, .. }`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HuskyError {
    /// The profile TOML does not parse, has an unknown key or a value of the wrong type.
    #[error("robot profile{}: {message}", source_name(.path))]
    ProfileSyntax {
        /// The file, when read from one.
        path: Option<PathBuf>,
        /// What toml said (it names the key and the line).
        message: String,
    },
    /// A profile value is out of range.
    #[error("robot profile key `{key}` = {value}: expected {expected}")]
    ProfileValue {
        /// Dotted key, e.g. `dwa.v_max`.
        key: &'static str,
        /// The value found.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// A file could not be read or written.
    #[error("{}: {cause}", .path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// A recording is missing something the loop needs.
    #[error("recording {what}: {reason}")]
    Recording {
        /// Which recording or topic.
        what: String,
        /// What is missing or wrong.
        reason: String,
    },
    /// An argument (a route name, a benchmark setting) that cannot be used.
    #[error("{what} {value:?}: expected {expected}")]
    Argument {
        /// What the argument is.
        what: &'static str,
        /// Its value as given.
        value: String,
        /// What would do.
        expected: &'static str,
    },
    /// The goal cannot be placed in the robot frame.
    #[error("goal: {0}")]
    Goal(String),
    /// The trajectory generator failed.
    #[error("trajectory generator: {0}")]
    Cvae(vltgs_cvae::CvaeError),
    /// The walkable-ground model (the learned selector) failed.
    #[error("walkable-ground model: {0}")]
    Walkable(vltgs_walkable::WalkableError),
    /// Pooling or ordering candidates failed.
    #[error("candidates: {0}")]
    Candidates(vltgs_candidates::CandidateError),
    /// Drawing the overlay failed.
    #[error("overlay: {0}")]
    Overlay(vltgs_overlay::OverlayError),
    /// The selector failed (kept for logs: the loop falls back rather than stop).
    #[error("selector: {0}")]
    Vlm(vltgs_vlm::VlmError),
    /// The controller rejected its input.
    #[error("DWA: {0}")]
    Dwa(vltgs_dwa::DwaError),
    /// A recording could not be read or written.
    #[error("ROS 2 I/O: {0}")]
    Io(vltgs_io::IoError),
    /// The simulator refused a request.
    #[error("simulator: {0}")]
    Sim(vltgs_sim::SimError),
    /// Core geometry refused a value.
    #[error("geometry: {0}")]
    Core(vltgs_core::CoreError),
    /// A live ROS 2 participant, topic, subscription or publication failed (feature `ros2`).
    #[error("ROS 2 {topic}: {reason}")]
    Ros2 {
        /// The topic (or `participant` for the DDS participant itself).
        topic: String,
        /// What went wrong.
        reason: String,
    },
    /// A fault of the live loop lasted too long, or cannot clear: the run ended with the
    /// robot stopped.
    #[error("the loop stopped the robot: {cause} (for {seconds:.1} s)")]
    Fault {
        /// What was wrong (stale inputs with their ages, a dead thread).
        cause: String,
        /// How long it lasted, seconds.
        seconds: f64,
    },
}

/// `From` for the variants that wrap another crate's error (by hand rather than thiserror's
/// `#[from]`, which would also make the cause `source()`: see the enum's docs).
macro_rules! wraps {
    ($($variant:ident($error:ty)),* $(,)?) => {
        $(impl From<$error> for HuskyError {
            fn from(e: $error) -> Self {
                HuskyError::$variant(e)
            }
        })*
    };
}

wraps!(
    Cvae(vltgs_cvae::CvaeError),
    Walkable(vltgs_walkable::WalkableError),
    Candidates(vltgs_candidates::CandidateError),
    Overlay(vltgs_overlay::OverlayError),
    Vlm(vltgs_vlm::VlmError),
    Dwa(vltgs_dwa::DwaError),
    Io(vltgs_io::IoError),
    Sim(vltgs_sim::SimError),
    Core(vltgs_core::CoreError),
);

fn source_name(path: &Option<PathBuf>) -> String {
    path.as_ref().map(|p| format!(" {}", p.display())).unwrap_or_default()
}

impl HuskyError {
    pub(crate) fn file(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        HuskyError::File { path: path.into(), cause: source }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn a_wrapped_cause_prints_once() {
        let e: HuskyError = vltgs_dwa::DwaError::EmptyPath.into();
        assert_eq!(e.to_string(), "DWA: the path to track has no waypoint");
        assert!(e.source().is_none(), "the message holds the cause already");
        let f = HuskyError::file("/nowhere/x", std::io::Error::new(std::io::ErrorKind::NotFound, "gone"));
        assert_eq!(f.to_string(), "/nowhere/x: gone");
        assert!(f.source().is_none());
    }
}
