//! Files and ROS 2 formats for vltgs: read a robot's `ros2 bag` recordings (MCAP, or rosbag2's
//! SQLite `.db3`; CDR payloads) into frames and their TF tree, decode raw Velodyne packets (from
//! recordings or pcap captures), write our own results as recordings that Foxglove, RViz and
//! `ros2 bag play` open, read PCD and KITTI point clouds, and convert KITTI and PCD data sets
//! into recordings.
//!
//! ```
//! use std::io::Cursor;
//! use vltgs_core::{LidarPoint, PointCloud, Pose2, Twist2};
//! use vltgs_io::msg::{Header, Odometry, PointCloud2};
//! use vltgs_io::{Recording, RecordingWriter, SyncConfig, TopicMap};
//!
//! // Write a tiny recording: 3 LiDAR scans at 10 Hz and odometry at 50 Hz.
//! let mut w = RecordingWriter::new(Cursor::new(Vec::new()))?;
//! for i in 0..15u64 {
//!     let t = 1_000_000_000 + i * 20_000_000; // ns
//!     let odom = Odometry::from_planar(Header::new(t, "odom"), "base_link",
//!                                      &Pose2::new(0.02 * i as f64, 0.0, 0.0), &Twist2::new(1.0, 0.0));
//!     w.write("/odometry/filtered", t, &odom)?;
//!     if i % 5 == 0 {
//!         let cloud = PointCloud::new(vec![LidarPoint::xyz(5.0, 0.0, 0.2)]);
//!         w.write("/velodyne_points", t, &PointCloud2::from_cloud(&cloud, Header::new(t, "velodyne")))?;
//!     }
//! }
//! let bytes = w.finish()?.into_inner();
//!
//! // Read it back as frames: 3 scans and the last 10 odometry velocities each.
//! let rec = Recording::from_bytes(bytes)?;
//! let frames: Vec<_> = rec.frames(&TopicMap::husky(), SyncConfig::default())?.collect::<Result<_, _>>()?;
//! assert_eq!(frames.len(), 1);
//! assert_eq!(frames[0].scans.len(), 3);
//! assert_eq!(frames[0].velocities.len(), 10);
//! assert_eq!(frames[0].velocities[9].value, Twist2::new(1.0, 0.0));
//! # Ok::<(), vltgs_io::IoError>(())
//! ```
//!
//! - [`msg`]: ROS 2 message types laid out exactly as their `.msg` files, encoded and decoded
//!   by [`cdr::encode`] / [`cdr::decode`] (little-endian CDR with the 4-byte encapsulation
//!   header), with conversions to and from vltgs-core types as inherent methods
//!   (`PointCloud2::to_cloud`, `Odometry::pose2`, `NavSatFix::to_geo_fix`, ...).
//! - [`Recording`]: reads an MCAP file, a rosbag2 `.db3` file (SQLite, through rusqlite's
//!   bundled SQLite, read-only, messages streamed in timestamp order), or a rosbag2 bag
//!   directory whose `metadata.yaml` names `sqlite3` or `mcap` storage and its (split) files;
//!   the same messages, channels and frames whatever the storage. [`RecordingWriter`] writes
//!   MCAP files with `ros2msg` schemas ([`schema`]).
//! - [`velodyne`]: VLP-16 and VLP-32C data packets (strongest, last or dual return) into
//!   clouds with ring and per-point time, with the manuals' laser tables and firing timing;
//!   from `velodyne_msgs/msg/VelodyneScan` messages ([`msg::VelodyneScan::to_cloud`]; a
//!   recording whose LiDAR topic carries them gives frames like a PointCloud2 one) and from
//!   libpcap/pcapng captures ([`velodyne::read_pcap`], [`velodyne::split_revolutions`]).
//! - [`Recording::with_still_odometry`]: for a recording without odometry (a LiDAR-only bag),
//!   an explicit "standing still" odometry on its own topic ([`STILL_ODOMETRY_TOPIC`]), so the
//!   generator's velocity history is an assumption that shows, not an invention.
//! - [`TopicMap`] and [`Synchroniser`] (sans-io) / [`Recording::frames`]: recordings as
//!   [`Frame`]s of 3 scans, the nearest image, the last 10 velocities and the latest fix.
//! - [`tf`]: TF. [`msg::TFMessage`] / [`msg::TransformStamped`] / [`msg::Transform`], a
//!   sans-io [`tf::TfBuffer`] (static edges from `/tf_static`, dynamic ones from `/tf` looked up
//!   at a time by linear interpolation and slerp, chains through the tree, errors for unknown
//!   frames, times out of range, cycles and separate trees), [`Recording::tf_buffer`] and
//!   [`Recording::frame_id_of`] (a sensor topic's frame). What vltgs writes carries its TF:
//!   `/tf_static` (`base_link → velodyne`, `base_link → camera_color_optical_frame`) and
//!   `/tf` (`odom → base_link`) with the odometry, so Foxglove's 3D panel shows one scene.
//! - [`import`]: KITTI raw drives (clouds, images, CameraInfo, `/tf_static` from the
//!   calibration files, odometry, `/tf` and fixes from OXTS), KITTI object frames and PCD
//!   sequences as MCAP recordings on the Husky's topics (`vltgs convert`).
//! - [`pcd`] and [`kitti`]: point-cloud files.
//! - `sim` (feature `sim`): vltgs-sim frames as recordings, with their TF.
//!
//! Frames are REP-103; stamps are nanoseconds since the epoch; distances metres.

mod bag;
pub mod cdr;
mod convert;
mod db3;
mod error;
mod frames;
pub mod import;
pub mod kitti;
mod message;
pub mod msg;
pub mod pcd;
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
pub use sync::{CameraImage, Frame, OdomSample, SensorEvent, Stamped, SyncConfig, Synchroniser};
pub use topics::{CAMERA_INFO_TOPIC, ResolvedTopics, TopicMap};
