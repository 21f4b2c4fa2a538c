#![doc = include_str!("../README.md")]

mod bag;
pub mod cdr;
mod convert;
#[cfg(feature = "sqlite")]
mod db3;
mod error;
mod frames;
pub mod import;
pub mod kitti;
mod message;
pub mod msg;
pub mod pcd;
pub mod preflight;
mod recording;
pub mod schema;
#[cfg(feature = "sim")]
pub mod sim;
mod still;
mod stream;
mod sync;
pub mod tf;
mod topics;
pub mod velodyne;

pub use cdr::{RosMessage, decode, encode};
pub use convert::Compression;
pub use error::{IoError, Result};
pub use frames::{Frames, event_of};
pub use recording::{ChannelInfo, RawMessage, Recording, RecordingWriter};
pub use still::STILL_ODOMETRY_TOPIC;
pub use sync::{CameraImage, OdomSample, SensorEvent, Stamped, SyncConfig, SyncedFrame, Synchroniser};
pub use topics::{CAMERA_INFO_TOPIC, GOAL_FIX_TOPIC, ResolvedTopics, TopicMap};
