//! Simulated frames as ROS 2 recordings (feature `sim`), so every vltgs-sim scene opens in
//! Foxglove and replays through the same reader as a robot's bag.
//!
//! Sim-clock seconds `t` become stamps `SIM_CLOCK_OFFSET_NS + t·10⁹` (clamped at 0), so the
//! history before a frame at `t = 0` keeps positive stamps. The world frame (ENU) is published as
//! `odom`; scans are in `velodyne`, the image in `camera_color_optical_frame`, paths in
//! `base_link`. The TF tree that places them in one scene (Foxglove's 3D panel, RViz) is written
//! too: `/tf_static` (`base_link → velodyne`, `base_link → camera_color_optical_frame`, the
//! simulated mounts) once, with the first frame, and `/tf` (`odom → base_link`) with every
//! odometry message.

pub mod scene;

use std::io::{Seek, Write};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use vltgs_sim::{Camera, ODOMETRY_HZ, SimFrame, Vlp16};

use crate::convert::Compression;
use crate::msg::{CameraInfo, CompressedImage, Header, NavSatFix, Odometry, Path, PointCloud2};
use crate::tf::{BASE_FRAME, CAMERA_FRAME, LIDAR_FRAME, ODOM_FRAME, TF_STATIC_TOPIC, TF_TOPIC};
use crate::{RecordingWriter, Result, TopicMap, tf};

/// Added to sim-clock time, nanoseconds (10 s).
pub const SIM_CLOCK_OFFSET_NS: u64 = 10_000_000_000;
pub use crate::topics::CAMERA_INFO_TOPIC;
pub use crate::topics::GOAL_FIX_TOPIC;
/// Topic of the human-like reference path (ground truth), in `base_link`.
pub const REFERENCE_PATH_TOPIC: &str = "/reference_path";

/// Nanosecond stamp of a sim-clock time in seconds.
pub fn sim_stamp_ns(t: f64) -> u64 {
    let ns = SIM_CLOCK_OFFSET_NS as f64 + t * 1e9;
    if ns.is_finite() && ns > 0.0 { ns.round() as u64 } else { 0 }
}

/// `robot_from_lidar` of a simulated VLP-16 mount (yaw, then pitch and roll, as it scans).
pub fn robot_from_lidar(lidar: &Vlp16) -> Isometry3<f64> {
    let [x, y, z] = lidar.robot_from_lidar_xyz;
    let [pitch, roll] = lidar.robot_from_lidar_pitch_roll;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, lidar.robot_from_lidar_yaw),
    )
}

/// `robot_from_camera` of a simulated camera: its optical frame (x right, y down, z forward), the
/// camera model's `robot_from_camera`.
pub fn robot_from_camera(camera: &Camera) -> Isometry3<f64> {
    *camera.model.robot_from_camera()
}

/// Writes one frame: its scans, odometry history (poses and velocities at [`ODOMETRY_HZ`])
/// with the matching `/tf`, camera image (JPEG, quality 90) with its calibration, the robot's
/// and the goal's fixes and the reference path; and `/tf_static` (the frame's LiDAR and camera
/// mounts) when the writer has none yet. Returns the number of messages written.
pub fn write_frame<W: Write + Seek>(w: &mut RecordingWriter<W>, frame: &SimFrame, topics: &TopicMap) -> Result<usize> {
    let mut n = 0;
    let t_now = sim_stamp_ns(frame.stamp);
    let odo = &frame.odometry;
    let k = odo.velocities.len().min(odo.poses.len());
    let odom_stamp = |i: usize| sim_stamp_ns(frame.stamp - (k - 1 - i) as f64 / ODOMETRY_HZ);
    let has_image = frame.image.width() > 0 && frame.image.height() > 0;
    if !w.has_topic(TF_STATIC_TOPIC) {
        // before every other message, so a player that starts at the first message has the tree
        let first = (0..k).map(odom_stamp).chain(frame.scans.iter().map(|s| sim_stamp_ns(s.stamp))).min();
        let t = first.unwrap_or(t_now).min(t_now);
        let lidar = robot_from_lidar(&frame.lidar);
        let camera = robot_from_camera(&frame.camera);
        let msg = tf::mounts_message(t, (LIDAR_FRAME, &lidar), has_image.then_some((CAMERA_FRAME, &camera)));
        w.write(TF_STATIC_TOPIC, t, &msg)?;
        n += 1;
    }
    for i in 0..k {
        let t = odom_stamp(i);
        let msg = Odometry::from_planar(Header::new(t, ODOM_FRAME), BASE_FRAME, &odo.poses[i], &odo.velocities[i]);
        w.write(&topics.odometry, t, &msg)?;
        w.write(TF_TOPIC, t, &tf::odometry_message(t, &odo.poses[i]))?;
        n += 2;
    }
    for scan in &frame.scans {
        let t = sim_stamp_ns(scan.stamp);
        w.write(&topics.lidar, t, &PointCloud2::from_cloud(&scan.cloud, Header::new(t, LIDAR_FRAME)))?;
        n += 1;
    }
    if has_image {
        let header = Header::new(t_now, CAMERA_FRAME);
        let pin = *frame.camera.model.intrinsics();
        let d = frame.camera.model.distortion();
        let info = CameraInfo {
            header: header.clone(),
            height: pin.height,
            width: pin.width,
            distortion_model: "plumb_bob".into(),
            d: vec![d.k1, d.k2, d.p1, d.p2, d.k3],
            k: [pin.fx, 0.0, pin.cx, 0.0, pin.fy, pin.cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [pin.fx, 0.0, pin.cx, 0.0, 0.0, pin.fy, pin.cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            ..Default::default()
        };
        w.write(CAMERA_INFO_TOPIC, t_now, &info)?;
        let jpeg = CompressedImage::from_rgb(&frame.image, header, Compression::Jpeg { quality: 90 })?;
        w.write(&topics.camera, t_now, &jpeg)?;
        n += 2;
    }
    w.write(&topics.gps, t_now, &NavSatFix::from_geo_fix(&frame.robot_fix, Header::new(t_now, "gps")))?;
    w.write(GOAL_FIX_TOPIC, t_now, &NavSatFix::from_geo_fix(&frame.goal_fix, Header::new(t_now, "gps")))?;
    w.write(REFERENCE_PATH_TOPIC, t_now, &Path::from_path2(&frame.reference_path, Header::new(t_now, BASE_FRAME)))?;
    Ok(n + 3)
}
