//! Data sets as ROS 2 recordings: KITTI raw drives, KITTI object frames and PCD sequences into
//! MCAP, on the topics of a [`TopicMap`] (the Husky's by default), so that `vltgs plan --bag`
//! replays them like a robot's bag.
//!
//! What is written, in time order:
//! - the LiDAR topic: `sensor_msgs/PointCloud2` in `velodyne` (KITTI `.bin`: x, y, z,
//!   reflectance; PCD: its fields, through [`crate::pcd`]);
//! - the camera topic: `sensor_msgs/CompressedImage`, the PNG file's bytes unchanged, in
//!   `camera_color_optical_frame` (KITTI's rectified colour camera, `image_02` / `image_2`), and
//!   [`CAMERA_INFO_TOPIC`] with `K` = `P2`'s 3x3, no distortion (the images are rectified);
//! - `/tf_static` once: `base_link → velodyne` and `base_link → camera_color_optical_frame`;
//! - with OXTS (KITTI raw): `nav_msgs/Odometry` on the odometry topic (`odom → base_link`: the
//!   OXTS position in a local ENU plane at the first packet, [`LocalTangentPlane`], its heading
//!   as yaw, forward speed and yaw rate as twist), the same pose on `/tf`, and
//!   `sensor_msgs/NavSatFix` on the GPS topic.
//!
//! `base_link` is on the ground: under the OXTS unit for KITTI raw (the Velodyne
//! [`KITTI_VELODYNE_HEIGHT_M`] above the ground, the IMU placed by `calib_imu_to_velo.txt`),
//! under the Velodyne for KITTI object frames, and as `ImportOptions::robot_from_lidar` says
//! for PCD sequences (no `/tf_static` without it). KITTI object frames are single frames from
//! different drives, not a sequence: they are written as one at `rate_hz`, in file order, with
//! the first frame's camera mount on `/tf_static` (each frame's own intrinsics in its
//! CameraInfo); without odometry a replay needs `vltgs plan --assume-still`.

mod kitti;
mod oxts;

use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3};
use vltgs_core::{GeoFix, LocalTangentPlane};

pub use self::kitti::{kitti_object, kitti_raw};
pub use self::oxts::{Oxts, parse_kitti_timestamp, read_timestamps};
use crate::kitti::ObjectCalib;
use crate::msg::{CameraInfo, CompressedImage, Header, NavSatFix, Odometry, PointCloud2, TFMessage};
use crate::pcd::Pcd;
use crate::tf::{BASE_FRAME, CAMERA_FRAME, LIDAR_FRAME, ODOM_FRAME, TF_STATIC_TOPIC, TF_TOPIC};
use crate::topics::CAMERA_INFO_TOPIC;
use crate::{IoError, RecordingWriter, Result, TopicMap, tf};

/// Height of KITTI's Velodyne HDL-64E above the ground, metres (the KITTI sensor setup page).
pub const KITTI_VELODYNE_HEIGHT_M: f64 = 1.73;
/// The stamp of the first frame of a sequence without timestamps, ns since the epoch (1 s).
pub const SYNTHETIC_START_NS: u64 = 1_000_000_000;

/// How to import.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Topic names (LiDAR, camera, odometry, GPS).
    pub topics: TopicMap,
    /// Frame rate of sequences without timestamps (KITTI object, PCD), Hz.
    pub rate_hz: f64,
    /// `robot_from_lidar`: where the LiDAR sits on the robot. `None`: KITTI's own (see the module
    /// docs); for PCD sequences, no `/tf_static`.
    pub robot_from_lidar: Option<Isometry3<f64>>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self { topics: TopicMap::husky(), rate_hz: 10.0, robot_from_lidar: None }
    }
}

impl ImportOptions {
    /// A level LiDAR `height_m` metres above `base_link`.
    pub fn with_lidar_height(mut self, height_m: f64) -> Result<Self> {
        if !(height_m.is_finite() && (0.0..=10.0).contains(&height_m)) {
            return Err(IoError::invalid("import", format!("LiDAR height {height_m} m is outside 0..=10")));
        }
        self.robot_from_lidar = Some(Isometry3::translation(0.0, 0.0, height_m));
        Ok(self)
    }
}

/// What an import wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImportReport {
    /// What was read (`KITTI raw drive`, ...).
    pub source: String,
    /// Point clouds written.
    pub clouds: usize,
    /// Points in all clouds.
    pub points: usize,
    /// Images written (with their CameraInfo).
    pub images: usize,
    /// Odometry messages (each with its `/tf`).
    pub odometry: usize,
    /// GPS fixes.
    pub fixes: usize,
    /// Whether `/tf_static` was written.
    pub static_tf: bool,
    /// Seconds from the first to the last message.
    pub span_s: f64,
    /// What the reader should know (assumptions, missing parts).
    pub notes: Vec<String>,
}

impl std::fmt::Display for ImportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} clouds ({} points), {} images, {} odometry, {} fixes over {:.1} s, /tf_static {}",
            self.source,
            self.clouds,
            self.points,
            self.images,
            self.odometry,
            self.fixes,
            self.span_s,
            if self.static_tf { "written" } else { "not written" }
        )?;
        for n in &self.notes {
            write!(f, "\n  note: {n}")?;
        }
        Ok(())
    }
}

/// One thing to write at a time.
enum Item {
    Cloud(PathBuf),
    Image { path: PathBuf, calib: Box<ObjectCalib> },
    Oxts(Oxts),
}

struct Event {
    stamp_ns: u64,
    item: Item,
}

fn check_rate(rate_hz: f64) -> Result<()> {
    if !(rate_hz.is_finite() && (0.1..=100.0).contains(&rate_hz)) {
        return Err(IoError::invalid("import", format!("rate {rate_hz} Hz is outside 0.1..=100")));
    }
    Ok(())
}

fn synthetic_stamp(i: usize, rate_hz: f64) -> u64 {
    SYNTHETIC_START_NS + (i as f64 * 1e9 / rate_hz).round() as u64
}

/// The files of `dir` ending in `.ext`, sorted by name; an error when there is none.
fn files_with(dir: &Path, ext: &str) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| IoError::file(dir, e))?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case(ext)))
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(IoError::Recording { path: dir.display().to_string(), reason: format!("no .{ext} file") });
    }
    Ok(out)
}

/// `robot_from_camera2` of a KITTI calibration with the Velodyne at `robot_from_velo`.
fn robot_from_camera(robot_from_velo: &Isometry3<f64>, calib: &ObjectCalib) -> Result<Isometry3<f64>> {
    let camera_from_velo = tf::isometry_from_matrix(&calib.camera2_from_velo()?, "KITTI camera 2 from velodyne")?;
    Ok(robot_from_velo * camera_from_velo.inverse())
}

/// The Velodyne `KITTI_VELODYNE_HEIGHT_M` above `base_link`, level.
fn kitti_base_from_velo() -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(0.0, 0.0, KITTI_VELODYNE_HEIGHT_M), nalgebra::UnitQuaternion::identity())
}

/// The CameraInfo of a rectified KITTI colour image of `width` x `height` pixels.
fn camera_info(header: Header, calib: &ObjectCalib, width: u32, height: u32) -> CameraInfo {
    let k = calib.camera2_k();
    let (fx, fy, cx, cy) = (k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)]);
    CameraInfo {
        header,
        height,
        width,
        distortion_model: "plumb_bob".into(),
        d: vec![0.0; 5],
        k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        ..Default::default()
    }
}

/// Writes `events` in time order after `/tf_static` (when given), counting into `report`.
fn write_events<W: Write + Seek>(
    w: &mut RecordingWriter<W>,
    mut events: Vec<Event>,
    statics: Option<TFMessage>,
    topics: &TopicMap,
    report: &mut ImportReport,
) -> Result<()> {
    events.sort_by_key(|e| e.stamp_ns);
    let (Some(first), Some(last)) = (events.first().map(|e| e.stamp_ns), events.last().map(|e| e.stamp_ns)) else {
        return Err(IoError::invalid("import", "nothing to write"));
    };
    report.span_s = (last - first) as f64 * 1e-9;
    if let Some(mut msg) = statics {
        // stamped as published: with the first message
        msg.transforms.iter_mut().for_each(|t| t.header.stamp = crate::msg::Time::from_nanos(first));
        w.write(TF_STATIC_TOPIC, first, &msg)?;
        report.static_tf = true;
    }
    let mut plane: Option<LocalTangentPlane> = None;
    for e in events {
        let t = e.stamp_ns;
        match e.item {
            Item::Cloud(path) => {
                let is_pcd = path.extension().is_some_and(|x| x.eq_ignore_ascii_case("pcd"));
                let load =
                    || if is_pcd { Pcd::read(&path)?.to_point_cloud() } else { crate::kitti::read_velodyne_bin(&path) };
                // name the file in parse errors (file errors name it already)
                let cloud = load().map_err(|e| match e {
                    IoError::File { .. } => e,
                    other => IoError::Recording { path: path.display().to_string(), reason: other.to_string() },
                })?;
                report.points += cloud.len();
                w.write(&topics.lidar, t, &PointCloud2::from_cloud(&cloud, Header::new(t, LIDAR_FRAME)))?;
                report.clouds += 1;
            }
            Item::Image { path, calib } => {
                let data = std::fs::read(&path).map_err(|e| IoError::file(&path, e))?;
                let img_err =
                    |e: image::ImageError| IoError::Image { format: path.display().to_string(), reason: e.to_string() };
                let (width, height) = image::ImageReader::new(std::io::Cursor::new(&data))
                    .with_guessed_format()
                    .map_err(|e| IoError::file(&path, e))?
                    .into_dimensions()
                    .map_err(img_err)?;
                let header = Header::new(t, CAMERA_FRAME);
                w.write(CAMERA_INFO_TOPIC, t, &camera_info(header.clone(), &calib, width, height))?;
                w.write(&topics.camera, t, &CompressedImage { header, format: "png".into(), data })?;
                report.images += 1;
            }
            Item::Oxts(o) => {
                let fix: GeoFix = o.fix()?;
                let plane = plane.get_or_insert_with(|| LocalTangentPlane::new(fix));
                let pose = o.pose_in(plane)?;
                let odom = Odometry::from_planar(Header::new(t, ODOM_FRAME), BASE_FRAME, &pose, &o.twist());
                w.write(&topics.odometry, t, &odom)?;
                w.write(TF_TOPIC, t, &tf::odometry_message(t, &pose))?;
                w.write(&topics.gps, t, &NavSatFix::from_geo_fix(&fix, Header::new(t, "gps")))?;
                report.odometry += 1;
                report.fixes += 1;
            }
        }
    }
    Ok(())
}

/// A folder of `.pcd` files (sorted by name) as a LiDAR sequence at `opts.rate_hz`.
pub fn pcd_dir<W: Write + Seek>(dir: &Path, w: &mut RecordingWriter<W>, opts: &ImportOptions) -> Result<ImportReport> {
    check_rate(opts.rate_hz)?;
    let files = files_with(dir, "pcd")?;
    let mut report = ImportReport { source: format!("PCD sequence {}", dir.display()), ..Default::default() };
    report.notes.push(format!("{} files in name order at {} Hz (PCD files carry no time)", files.len(), opts.rate_hz));
    let statics = opts.robot_from_lidar.map(|m| tf::mounts_message(SYNTHETIC_START_NS, (LIDAR_FRAME, &m), None));
    if statics.is_none() {
        report.notes.push("no LiDAR mount given: no /tf_static (a replay takes the profile's)".into());
    }
    report.notes.push("no odometry: replay with `vltgs plan --assume-still`".into());
    let events = files
        .into_iter()
        .enumerate()
        .map(|(i, path)| Event { stamp_ns: synthetic_stamp(i, opts.rate_hz), item: Item::Cloud(path) })
        .collect();
    write_events(w, events, statics, &opts.topics, &mut report)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use vltgs_core::{LidarPoint, PointCloud};

    use super::*;
    use crate::pcd::{PcdWriteFormat, write_pcd};
    use crate::tf::At;
    use crate::{Recording, SyncConfig};

    #[test]
    fn pcd_sequence_replays_as_frames() {
        let dir = tempfile::tempdir().unwrap();
        for i in 0..4 {
            let cloud =
                PointCloud::new(vec![LidarPoint::xyz(5.0 + i as f32, 0.0, -0.5), LidarPoint::xyz(0.0, 3.0, 0.0)]);
            std::fs::write(dir.path().join(format!("{i:03}.pcd")), write_pcd(&cloud, PcdWriteFormat::Binary)).unwrap();
        }
        std::fs::write(dir.path().join("notes.txt"), "not a cloud").unwrap();
        let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        let opts = ImportOptions {
            robot_from_lidar: Some(Isometry3::translation(0.0, 0.0, 1.0)),
            rate_hz: 5.0,
            ..Default::default()
        };
        let r = pcd_dir(dir.path(), &mut w, &opts).unwrap();
        assert_eq!((r.clouds, r.points, r.images, r.odometry), (4, 8, 0, 0));
        assert!((r.span_s - 0.6).abs() < 1e-9 && r.static_tf);
        let rec = Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap();
        let tf = rec.tf_buffer().unwrap();
        assert_eq!(tf.lookup("base_link", "velodyne", At::Latest).unwrap().translation.vector.z, 1.0);
        let rec = rec.with_still_odometry(50.0).unwrap();
        let map = TopicMap { odometry: crate::STILL_ODOMETRY_TOPIC.into(), ..TopicMap::husky() };
        let frames: Vec<_> = rec.frames(&map, SyncConfig::default()).unwrap().collect::<Result<_>>().unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[1].scans[2].value.points()[0].x, 8.0);
        assert!(
            pcd_dir(
                dir.path(),
                &mut RecordingWriter::new(Cursor::new(Vec::new())).unwrap(),
                &ImportOptions { rate_hz: 0.0, ..Default::default() }
            )
            .is_err()
        );
        let empty = tempfile::tempdir().unwrap();
        let e = pcd_dir(empty.path(), &mut RecordingWriter::new(Cursor::new(Vec::new())).unwrap(), &opts).unwrap_err();
        assert!(e.to_string().contains("no .pcd file"), "{e}");
    }
}
