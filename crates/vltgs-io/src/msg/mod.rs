//! ROS 2 message types, laid out field for field as their `.msg` files (Humble and later), so
//! that serde + CDR produce exactly the bytes a ROS 2 node would.
//!
//! Names follow the ROS types (`Odometry` is `nav_msgs/msg/Odometry`). Conversions to the
//! vltgs-core vocabulary are inherent methods (`PointCloud2::to_cloud`, `Odometry::pose2`, ...).

mod geometry;
mod nav;
mod sensor;
mod std_and_map;
mod tf;
mod velodyne;
mod viz;

pub use geometry::{
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion, Twist, TwistStamped,
    TwistWithCovariance, Vector3,
};
pub use nav::{Odometry, Path};
pub use sensor::{
    CameraInfo, CompressedImage, Image, NavSatFix, NavSatStatus, PointCloud2, PointField, RegionOfInterest,
};
pub use std_and_map::{Float64Msg, Int32Msg, MapMetaData, OccupancyGrid, StringMsg};
pub use tf::{TFMessage, Transform, TransformStamped};
pub(crate) use velodyne::PACKET_BYTES as VELODYNE_PACKET_BYTES;
pub use velodyne::{VelodynePacket, VelodyneScan};
pub use viz::{ColorRGBA, Marker, MarkerArray, MeshFile, UVCoordinate};

use serde::{Deserialize, Serialize};

/// Declares a type as a [`crate::RosMessage`] with its ROS name and `.msg` text.
macro_rules! ros_message {
    ($ty:ty, $name:literal, $def:expr) => {
        impl $crate::RosMessage for $ty {
            const TYPE_NAME: &'static str = $name;
            const DEFINITION: &'static str = $def;
        }
    };
}
pub(crate) use ros_message;

/// `builtin_interfaces/msg/Time`: a point in time since the Unix epoch (or since the start of a
/// simulation when `use_sim_time` is set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second, 0..1e9.
    pub nanosec: u32,
}
ros_message!(Time, "builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n");

impl Time {
    /// The time from nanoseconds since the epoch (saturating at the `i32` seconds range).
    pub fn from_nanos(ns: u64) -> Self {
        let sec = (ns / 1_000_000_000).min(i32::MAX as u64) as i32;
        Self { sec, nanosec: (ns % 1_000_000_000) as u32 }
    }

    /// Nanoseconds since the epoch; times before the epoch give 0.
    pub fn as_nanos(&self) -> u64 {
        if self.sec < 0 {
            return 0;
        }
        self.sec as u64 * 1_000_000_000 + u64::from(self.nanosec)
    }

    /// Seconds since the epoch.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `builtin_interfaces/msg/Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, 0..1e9.
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces/msg/Duration", "int32 sec\nuint32 nanosec\n");

/// `std_msgs/msg/Header`: when and in which frame a message was measured.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Header {
    /// Measurement time.
    pub stamp: Time,
    /// The coordinate frame the data is expressed in (e.g. `velodyne`, `odom`).
    pub frame_id: String,
}
ros_message!(Header, "std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n");

impl Header {
    /// A header from a stamp in nanoseconds and a frame.
    pub fn new(stamp_ns: u64, frame_id: impl Into<String>) -> Self {
        Self { stamp: Time::from_nanos(stamp_ns), frame_id: frame_id.into() }
    }
}
