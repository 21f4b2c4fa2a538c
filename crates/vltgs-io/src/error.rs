use thiserror::Error;

/// Everything that can go wrong reading or writing a file or a ROS 2 message.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IoError {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    File {
        /// The file.
        path: String,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// A CDR payload could not be decoded as the named message type.
    #[error("CDR payload of {type_name} ({len} bytes): {reason}")]
    Cdr {
        /// ROS 2 type name, e.g. `nav_msgs/msg/Odometry`.
        type_name: &'static str,
        /// Payload length, bytes.
        len: usize,
        /// What was wrong.
        reason: String,
    },
    /// A rosbag2 SQLite (`.db3`) file could not be read.
    #[cfg(feature = "sqlite")]
    #[error("{path}: SQLite: {source}")]
    Sqlite {
        /// The file.
        path: String,
        /// What SQLite said.
        #[source]
        source: rusqlite::Error,
    },
    /// A file or directory is not a recording this crate reads, or a bag is inconsistent.
    #[error("{path}: {reason}")]
    Recording {
        /// The file or bag directory.
        path: String,
        /// What was wrong.
        reason: String,
    },
    /// A packet capture could not be read.
    #[cfg(feature = "pcap")]
    #[error("{path}: {reason}")]
    Pcap {
        /// The capture file.
        path: String,
        /// What was wrong.
        reason: String,
    },
    /// The MCAP container itself was malformed or could not be written.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A channel's message encoding or schema is not what was asked for.
    #[error("topic {topic}: expected {expected}, found {found}")]
    WrongType {
        /// The topic.
        topic: String,
        /// What the caller asked for.
        expected: String,
        /// What the file holds.
        found: String,
    },
    /// A decoded message is internally inconsistent (sizes, fields, encodings).
    #[error("{message}: {reason}")]
    InvalidMessage {
        /// Which message type or field.
        message: &'static str,
        /// What was wrong, with the numbers.
        reason: String,
    },
    /// A PCD file could not be parsed.
    #[error("PCD line {line}: {reason}")]
    Pcd {
        /// 1-based header line (0 for the data section).
        line: usize,
        /// What was wrong.
        reason: String,
    },
    /// A KITTI file could not be parsed.
    #[error("KITTI {what}: {reason}")]
    Kitti {
        /// Which file or key.
        what: String,
        /// What was wrong.
        reason: String,
    },
    /// An image could not be decoded or encoded.
    #[error("image ({format}): {reason}")]
    Image {
        /// The format or encoding involved (e.g. `jpeg`, `bgr8`).
        format: String,
        /// What was wrong.
        reason: String,
    },
    /// A transform could not be looked up in a [`crate::tf::TfBuffer`], or a TF message was bad.
    #[error("TF {target_frame} from {source_frame}: {failure}")]
    Tf {
        /// The frame asked for (`target` of `target_from_source`).
        target_frame: String,
        /// The frame the data is in.
        source_frame: String,
        /// What went wrong.
        failure: crate::tf::TfFailure,
    },
    /// A value handed to vltgs-core was rejected.
    #[error(transparent)]
    Core(#[from] vltgs_core::CoreError),
    /// The simulator refused a scene (`sim::scene::simulate_scene`).
    #[cfg(feature = "sim")]
    #[error(transparent)]
    Sim(#[from] vltgs_sim::SimError),
}

impl IoError {
    pub(crate) fn file(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::File { path: path.display().to_string(), source }
    }

    pub(crate) fn invalid(message: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidMessage { message, reason: reason.into() }
    }
}

/// Result with [`IoError`].
pub type Result<T, E = IoError> = std::result::Result<T, E>;
