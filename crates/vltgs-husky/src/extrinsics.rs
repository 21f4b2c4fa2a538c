//! Where the LiDAR and the camera sit on the robot: from the recording's TF (`/tf_static`,
//! `/tf`) when it places the frames of the cloud and image headers under the robot's base
//! frame, from the profile otherwise, and which of the two was used. The camera's intrinsics
//! likewise come from the recording's `sensor_msgs/CameraInfo` when it has one.
//!
//! The generator works in the LiDAR frame; the mounts enter the controller (the DWA's
//! `robot_from_lidar`, planar, and the LiDAR's height: it treats the mount as level) and the
//! overlay (`camera_from_robot`, in full).

use nalgebra::Isometry3;
use vltgs_io::msg::{CameraInfo, TFMessage};
use vltgs_io::tf::{At, BASE_FRAME, CAMERA_FRAME, LIDAR_FRAME, TfBuffer};
use vltgs_io::{Recording, ResolvedTopics};
use vltgs_overlay::CameraModel;

use crate::{HuskyError, Profile};

/// The robot frames looked for in a recording's TF, in this order (REP-105's `base_link`; some
/// robots put `base_footprint` on the ground under it).
pub const BASE_FRAMES: [&str; 2] = [BASE_FRAME, "base_footprint"];

/// Where a mount came from.
#[derive(Debug, Clone, PartialEq)]
pub enum MountSource {
    /// The recording's TF, from `robot_frame` to the sensor's header frame.
    Recording {
        /// The robot frame of the lookup.
        robot_frame: String,
    },
    /// The profile, and why not the recording.
    Profile {
        /// Why the recording's TF was not used (no TF, no such frame, ...).
        reason: String,
    },
}

/// One sensor's mount.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    /// The sensor's frame id (the header frame of its messages).
    pub frame: String,
    /// `robot_from_sensor`, metres (for the camera: its optical frame, x right, y down, z forward).
    pub robot_from_sensor: Isometry3<f64>,
    /// Where it came from.
    pub source: MountSource,
}

impl Mount {
    fn describe(&self, what: &str) -> String {
        let t = self.robot_from_sensor.translation.vector;
        let (r, p, y) = self.robot_from_sensor.rotation.euler_angles();
        let from = match &self.source {
            MountSource::Recording { robot_frame } => format!("the recording's TF ({robot_frame} → {})", self.frame),
            MountSource::Profile { reason } => format!("the profile ({reason})"),
        };
        format!(
            "{what} from {from}: xyz {:.3} {:.3} {:.3} m, rpy {:.1} {:.1} {:.1}°",
            t.x,
            t.y,
            t.z,
            r.to_degrees(),
            p.to_degrees(),
            y.to_degrees()
        )
    }
}

/// The LiDAR's and the camera's mounts on the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Extrinsics {
    /// `robot_from_lidar`.
    pub lidar: Mount,
    /// `robot_from_camera` (optical frame).
    pub camera: Mount,
    /// The recording's camera calibration (its topic and first message), used instead of the
    /// profile's intrinsics; `None`: the profile's.
    pub camera_info: Option<(String, CameraInfo)>,
}

impl Extrinsics {
    /// The profile's mounts, in the frames vltgs writes (`velodyne`, `camera_color_optical_frame`).
    pub fn from_profile(profile: &Profile, reason: &str) -> Result<Self, HuskyError> {
        let l = &profile.lidar;
        let robot_from_lidar = Isometry3::new(
            nalgebra::Vector3::new(l.xyz[0], l.xyz[1], l.xyz[2]),
            nalgebra::Vector3::z() * l.yaw_deg.to_radians(),
        );
        let robot_from_camera = *profile.camera_model()?.robot_from_camera();
        let source = MountSource::Profile { reason: reason.to_string() };
        Ok(Extrinsics {
            lidar: Mount { frame: LIDAR_FRAME.into(), robot_from_sensor: robot_from_lidar, source: source.clone() },
            camera: Mount { frame: CAMERA_FRAME.into(), robot_from_sensor: robot_from_camera, source },
            camera_info: None,
        })
    }

    /// The mounts of a recording's LiDAR and camera: each from the recording's TF when it
    /// links one of [`BASE_FRAMES`] to the frame id of the sensor's first message (latest
    /// samples of dynamic edges), else the profile's, with the reason.
    pub fn resolve(rec: &Recording, topics: &ResolvedTopics, profile: &Profile) -> Result<Self, HuskyError> {
        let tf = rec.tf_buffer()?;
        let mut out = Self::from_profile(profile, "the recording has no /tf_static or /tf")?;
        if let Some(camera) = &topics.camera {
            out.camera_info = camera_info_of(rec, camera)?;
        }
        if tf.is_empty() {
            return Ok(out);
        }
        let lidar_frame = rec.frame_id_of(&topics.lidar)?;
        Self::from_tf(&tf, &mut out.lidar, lidar_frame);
        match &topics.camera {
            Some(t) => Self::from_tf(&tf, &mut out.camera, rec.frame_id_of(t)?),
            None => out.camera.source = MountSource::Profile { reason: "the recording has no camera topic".into() },
        }
        Ok(out)
    }

    fn from_tf(tf: &TfBuffer, mount: &mut Mount, frame: Option<String>) {
        let Some(frame) = frame.filter(|f| !f.is_empty()) else {
            mount.source = MountSource::Profile { reason: "its first message carries no frame id".into() };
            return;
        };
        let Some(base) = BASE_FRAMES.iter().find(|b| tf.has_frame(b)) else {
            mount.source = MountSource::Profile {
                reason: format!(
                    "the recording's TF has none of {} ({})",
                    BASE_FRAMES.join(", "),
                    tf.frames().join(", ")
                ),
            };
            return;
        };
        match tf.lookup(base, &frame, At::Latest) {
            Ok(iso) => {
                *mount = Mount {
                    frame,
                    robot_from_sensor: iso,
                    source: MountSource::Recording { robot_frame: base.to_string() },
                }
            }
            Err(e) => mount.source = MountSource::Profile { reason: format!("the recording's TF: {e}") },
        }
    }

    /// Puts the LiDAR mount into `profile` (`lidar.xyz`, `lidar.yaw_deg`: the controller's
    /// planar mount and height; pitch and roll do not enter it).
    pub fn apply(&self, profile: &mut Profile) {
        let t = self.lidar.robot_from_sensor.translation.vector;
        profile.lidar.xyz = [t.x, t.y, t.z];
        profile.lidar.yaw_deg = self.lidar.robot_from_sensor.rotation.euler_angles().2.to_degrees();
    }

    /// The camera at this mount: the recording's calibration when it has one, else the
    /// profile's intrinsics and distortion.
    pub fn camera_model(&self, profile: &Profile) -> Result<CameraModel, HuskyError> {
        let camera_from_robot = self.camera.robot_from_sensor.inverse();
        if let Some((_, info)) = &self.camera_info {
            let info = vltgs_overlay::CameraInfo {
                width: info.width,
                height: info.height,
                distortion_model: info.distortion_model.clone(),
                d: info.d.clone(),
                k: info.k,
            };
            return Ok(CameraModel::from_camera_info(&info, camera_from_robot)?);
        }
        let c = profile.camera_model()?;
        Ok(CameraModel::new(*c.intrinsics(), *c.distortion(), camera_from_robot)?)
    }

    /// The `/tf_static` message of both mounts (`base_link → LiDAR frame`, `base_link → camera
    /// frame`), for the decision log.
    pub fn static_tf(&self, stamp_ns: u64) -> TFMessage {
        vltgs_io::tf::mounts_message(
            stamp_ns,
            (self.lidar.frame.as_str(), &self.lidar.robot_from_sensor),
            Some((self.camera.frame.as_str(), &self.camera.robot_from_sensor)),
        )
    }

    /// Three lines saying which mount and calibration came from where, for the user.
    pub fn summary(&self) -> String {
        let intrinsics = match &self.camera_info {
            Some((topic, i)) => {
                let (fx, fy, cx, cy) = i.intrinsics();
                format!(
                    "camera intrinsics from the recording's {topic}: {}x{} px, fx {fx:.1} fy {fy:.1} cx {cx:.1} cy {cy:.1}",
                    i.width, i.height
                )
            }
            None => "camera intrinsics from the profile (the recording has no CameraInfo)".into(),
        };
        format!("{}\n{}\n{intrinsics}", self.lidar.describe("LiDAR mount"), self.camera.describe("camera mount"))
    }
}

/// The first message of the recording's `CameraInfo` channel for `camera`: the only one, or
/// the one whose topic shares the longest prefix with the camera's.
fn camera_info_of(rec: &Recording, camera: &str) -> Result<Option<(String, CameraInfo)>, HuskyError> {
    let channels = rec.channels()?;
    let common = |t: &str| t.chars().zip(camera.chars()).take_while(|(a, b)| a == b).count();
    let Some(topic) = channels
        .iter()
        .filter(|c| c.schema_name.replace("/msg/", "/") == "sensor_msgs/CameraInfo")
        .max_by_key(|c| common(&c.topic))
        .map(|c| c.topic.clone())
    else {
        return Ok(None);
    };
    for m in rec.messages()? {
        let m = m?;
        if m.topic() == topic {
            return Ok(Some((topic, m.decode::<CameraInfo>()?)));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    use vltgs_core::{LidarPoint, PointCloud};
    use vltgs_io::msg::{Header, PointCloud2, TransformStamped};
    use vltgs_io::tf::TF_STATIC_TOPIC;
    use vltgs_io::{RecordingWriter, TopicMap};

    use super::*;

    fn recording(with_tf: bool) -> Recording {
        let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        if with_tf {
            let mount = Isometry3::from_parts(
                Translation3::new(0.1, 0.0, 0.5),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3),
            );
            let msg = TFMessage {
                transforms: vec![
                    TransformStamped::new(1, "base_link", "lidar_mount", &mount),
                    TransformStamped::new(1, "lidar_mount", "velodyne_top", &Isometry3::translation(0.0, 0.0, 0.25)),
                ],
            };
            w.write(TF_STATIC_TOPIC, 1, &msg).unwrap();
        }
        let cloud = PointCloud::new(vec![LidarPoint::xyz(5.0, 0.0, 0.2)]);
        w.write("/velodyne_points", 2, &PointCloud2::from_cloud(&cloud, Header::new(2, "velodyne_top"))).unwrap();
        Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap()
    }

    #[test]
    fn lidar_from_the_recording_camera_from_the_profile() {
        let rec = recording(true);
        let topics = TopicMap::husky().resolve(&rec.channels().unwrap()).unwrap();
        let profile = Profile::husky();
        let e = Extrinsics::resolve(&rec, &topics, &profile).unwrap();
        assert_eq!(e.lidar.frame, "velodyne_top");
        assert_eq!(e.lidar.source, MountSource::Recording { robot_frame: "base_link".into() });
        assert!((e.lidar.robot_from_sensor.translation.vector - Vector3::new(0.1, 0.0, 0.75)).norm() < 1e-12);
        assert!(matches!(e.camera.source, MountSource::Profile { .. }));
        let mut p = profile.clone();
        e.apply(&mut p);
        assert!((p.lidar.xyz[2] - 0.75).abs() < 1e-12 && (p.lidar.yaw_deg - 0.3f64.to_degrees()).abs() < 1e-9);
        // the profile's own camera model, unchanged
        let cam = e.camera_model(&profile).unwrap();
        let diff = cam.camera_from_robot().to_homogeneous()
            - profile.camera_model().unwrap().camera_from_robot().to_homogeneous();
        assert!(diff.norm() < 1e-12);
        let s = e.summary();
        assert!(s.contains("LiDAR mount from the recording's TF (base_link → velodyne_top)"), "{s}");
        assert!(s.contains("camera mount from the profile"), "{s}");

        let plain = recording(false);
        let e = Extrinsics::resolve(&plain, &topics, &profile).unwrap();
        assert!(e.summary().contains("the recording has no /tf_static"), "{}", e.summary());
        assert_eq!(e.lidar.robot_from_sensor.translation.vector, Vector3::new(0.0, 0.0, 0.70));
    }
}
