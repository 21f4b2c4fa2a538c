//! Which topic carries which sensor, with the Husky defaults and a fallback by message type.

use crate::message::{ChannelInfo, same_type};
use crate::msg::{CompressedImage, Image, NavSatFix, Odometry, PointCloud2, Twist, TwistStamped, VelodyneScan};
use crate::{IoError, Result, RosMessage};

/// Topic of the goal's GNSS fix (what `vltgs sim` and the fixture scenes write, and where
/// `vltgs plan` looks for a goal when none is given).
pub const GOAL_FIX_TOPIC: &str = "/goal/fix";
/// Topic of the camera calibration (`sensor_msgs/CameraInfo`) in the recordings vltgs writes.
pub const CAMERA_INFO_TOPIC: &str = "/camera/color/camera_info";

/// Topic names of the sensors vltgs reads and the command it writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicMap {
    /// `sensor_msgs/PointCloud2` of the 3-D LiDAR, or its raw `velodyne_msgs/VelodyneScan`
    /// packets (decoded by [`crate::velodyne`]).
    pub lidar: String,
    /// `sensor_msgs/CompressedImage` or `sensor_msgs/Image` of the front camera.
    pub camera: String,
    /// `nav_msgs/Odometry` of the base (`odom_from_base_link` and body velocity).
    pub odometry: String,
    /// `sensor_msgs/NavSatFix` of the GPS.
    pub gps: String,
    /// `geometry_msgs/Twist` or `TwistStamped` velocity command.
    pub command: String,
}

impl Default for TopicMap {
    fn default() -> Self {
        Self::husky()
    }
}

impl TopicMap {
    /// A Husky with a Velodyne and a RealSense under ROS 1-style names: `/velodyne_points`,
    /// `/camera/color/image_raw/compressed`, `/odometry/filtered`, `/gps/fix`, `/cmd_vel`.
    pub fn husky() -> Self {
        Self {
            lidar: "/velodyne_points".into(),
            camera: "/camera/color/image_raw/compressed".into(),
            odometry: "/odometry/filtered".into(),
            gps: "/gps/fix".into(),
            command: "/cmd_vel".into(),
        }
    }

    /// Clearpath's ROS 2 stack (Humble/Jazzy), whose topics live under the robot's namespace
    /// (e.g. `a200_0000`), per its sensor and platform API pages: `sensors/lidar3d_0/points`,
    /// `sensors/camera_0/color/image`, `platform/odom/filtered`, `sensors/gps_0/fix`,
    /// `cmd_vel`. Check against `ros2 topic list` on the robot; [`Self::resolve`] also falls
    /// back to the only channel of the right type.
    pub fn clearpath_ros2(namespace: &str) -> Self {
        let ns = format!("/{}", namespace.trim_matches('/'));
        Self {
            lidar: format!("{ns}/sensors/lidar3d_0/points"),
            camera: format!("{ns}/sensors/camera_0/color/image"),
            odometry: format!("{ns}/platform/odom/filtered"),
            gps: format!("{ns}/sensors/gps_0/fix"),
            command: format!("{ns}/cmd_vel"),
        }
    }

    /// The same names under a namespace: `/velodyne_points` → `/a200_0000/velodyne_points`.
    pub fn with_namespace(&self, namespace: &str) -> Self {
        let ns = namespace.trim_matches('/');
        let put = |t: &str| if ns.is_empty() { t.to_string() } else { format!("/{ns}/{}", t.trim_start_matches('/')) };
        Self {
            lidar: put(&self.lidar),
            camera: put(&self.camera),
            odometry: put(&self.odometry),
            gps: put(&self.gps),
            command: put(&self.command),
        }
    }

    /// Finds each role's channel in a recording: the exact topic, else a topic ending with it
    /// (a namespaced recording), else the only channel of the role's message type. The LiDAR
    /// is required: a PointCloud2 channel, else a VelodyneScan one (a recording of raw packets,
    /// e.g. `/velodyne_packets`); the other roles are `None` when nothing matches.
    pub fn resolve(&self, channels: &[ChannelInfo]) -> Result<ResolvedTopics> {
        let lidar = pick(channels, &self.lidar, &[PointCloud2::TYPE_NAME])
            .or_else(|| pick(channels, &self.lidar, &[VelodyneScan::TYPE_NAME]))
            .ok_or_else(|| IoError::WrongType {
                topic: self.lidar.clone(),
                expected: "a sensor_msgs/msg/PointCloud2 or velodyne_msgs/msg/VelodyneScan channel".into(),
                found: channels
                    .iter()
                    .map(|c| format!("{} ({})", c.topic, c.schema_name))
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        Ok(ResolvedTopics {
            lidar,
            camera: pick(channels, &self.camera, &[CompressedImage::TYPE_NAME, Image::TYPE_NAME]),
            odometry: pick(channels, &self.odometry, &[Odometry::TYPE_NAME]),
            gps: pick(channels, &self.gps, &[NavSatFix::TYPE_NAME]),
            command: pick(channels, &self.command, &[TwistStamped::TYPE_NAME, Twist::TYPE_NAME]),
        })
    }
}

fn pick(channels: &[ChannelInfo], wanted: &str, types: &[&str]) -> Option<String> {
    let typed = |c: &&ChannelInfo| types.iter().any(|t| same_type(&c.schema_name, t));
    let suffix = format!("/{}", wanted.trim_start_matches('/'));
    if let Some(c) = channels.iter().filter(typed).find(|c| c.topic == wanted) {
        return Some(c.topic.clone());
    }
    if let Some(c) = channels.iter().filter(typed).find(|c| c.topic.ends_with(&suffix)) {
        return Some(c.topic.clone());
    }
    let mut of_type = channels.iter().filter(typed);
    match (of_type.next(), of_type.next()) {
        (Some(only), None) => Some(only.topic.clone()),
        _ => None,
    }
}

/// The topics found in one recording for each role.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResolvedTopics {
    /// The LiDAR topic.
    pub lidar: String,
    /// The camera topic (raw or compressed), if any.
    pub camera: Option<String>,
    /// The odometry topic, if any.
    pub odometry: Option<String>,
    /// The GPS topic, if any.
    pub gps: Option<String>,
    /// The command topic (Twist or TwistStamped), if any.
    pub command: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(topic: &str, ty: &str) -> ChannelInfo {
        ChannelInfo { topic: topic.into(), schema_name: ty.into(), message_encoding: "cdr".into(), message_count: 1 }
    }

    #[test]
    fn exact_namespaced_and_by_type() {
        let channels = vec![
            ch("/a200_0000/velodyne_points", "sensor_msgs/msg/PointCloud2"),
            ch("/front/image/compressed", "sensor_msgs/msg/CompressedImage"),
            ch("/odometry/filtered", "nav_msgs/msg/Odometry"),
            ch("/odom", "nav_msgs/msg/Odometry"),
            ch("/cmd_vel", "geometry_msgs/msg/TwistStamped"),
        ];
        let r = TopicMap::husky().resolve(&channels).unwrap();
        assert_eq!(r.lidar, "/a200_0000/velodyne_points");
        assert_eq!(r.camera.as_deref(), Some("/front/image/compressed")); // the only image channel
        assert_eq!(r.odometry.as_deref(), Some("/odometry/filtered")); // exact beats the other one
        assert_eq!(r.gps, None);
        assert_eq!(r.command.as_deref(), Some("/cmd_vel"));
        // a topic of the wrong type is not taken
        let wrong = vec![ch("/velodyne_points", "sensor_msgs/msg/LaserScan")];
        assert!(TopicMap::husky().resolve(&wrong).is_err());
        // raw packets serve when there is no cloud, and a cloud wins over them
        let packets = vec![ch("/sensing/lidar/front/velodyne_packets", "velodyne_msgs/msg/VelodyneScan")];
        assert_eq!(TopicMap::husky().resolve(&packets).unwrap().lidar, "/sensing/lidar/front/velodyne_packets");
        let both = [packets, vec![ch("/points_raw", "sensor_msgs/msg/PointCloud2")]].concat();
        assert_eq!(TopicMap::husky().resolve(&both).unwrap().lidar, "/points_raw");
    }

    #[test]
    fn namespaces() {
        let m = TopicMap::husky().with_namespace("/a200_0000/");
        assert_eq!(m.lidar, "/a200_0000/velodyne_points");
        assert_eq!(TopicMap::husky().with_namespace(""), TopicMap::husky());
        assert_eq!(TopicMap::clearpath_ros2("a200_0000").odometry, "/a200_0000/platform/odom/filtered");
    }
}
