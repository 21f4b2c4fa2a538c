//! KITTI raw / object folders and PCD sequences into MCAP, read back as frames and TF: on small
//! generated folders, and on the real files of `../shared/realdata/` (skipped when absent).

mod common;

use std::io::Cursor;
use std::path::Path;

use common::realdata;
use nalgebra::Vector3;
use vltgs_core::{LidarPoint, PointCloud};
use vltgs_io::import::{self, ImportOptions, KITTI_VELODYNE_HEIGHT_M, Oxts};
use vltgs_io::kitti::{read_velodyne_bin, write_velodyne_bin};
use vltgs_io::msg::{CameraInfo, CompressedImage, NavSatFix};
use vltgs_io::tf::At;
use vltgs_io::{CAMERA_INFO_TOPIC, Recording, RecordingWriter, SyncConfig, TopicMap};

const VELO_TO_CAM: &str = "R: 0 -1 0 0 0 -1 1 0 0\nT: 0 -0.08 -0.27\n";
const CAM_TO_CAM: &str = "R_rect_00: 1 0 0 0 1 0 0 0 1\nP_rect_02: 700 0 600 0 0 700 180 0 0 0 1 0\n";

fn write(path: &Path, bytes: impl AsRef<[u8]>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

fn png(w: u32, h: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x % 256) as u8, (y % 256) as u8, 90]));
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png).unwrap();
    out
}

/// A drive of `n` scans, images and OXTS packets at 10 Hz, driving east at 5 m/s.
fn make_drive(drive: &Path, n: usize, with_calib: bool) {
    let stamp = |i: usize| format!("2011-09-26 13:02:{:02}.{:09}\n", 25 + i / 10, (i % 10) * 100_000_000);
    for (sensor, ext) in [("velodyne_points", "bin"), ("image_02", "png"), ("oxts", "txt")] {
        write(&drive.join(sensor).join("timestamps.txt"), (0..n).map(stamp).collect::<String>());
        for i in 0..n {
            let path = drive.join(sensor).join("data").join(format!("{i:010}.{ext}"));
            match ext {
                "bin" => {
                    let c =
                        PointCloud::new(vec![LidarPoint::xyz(10.0, 0.0, -1.7), LidarPoint::xyz(4.0, 2.0, i as f32)]);
                    write(&path, write_velodyne_bin(&c));
                }
                "png" => write(&path, png(64, 20)),
                _ => {
                    // 0.5 m east per frame: 1 degree of longitude is 111 km x cos(latitude)
                    let lon = 8.4 + 0.5 * i as f64 / (111_320.0 * 49.0f64.to_radians().cos());
                    let mut f = vec![0.0; 30];
                    (f[0], f[1], f[2], f[8]) = (49.0, lon, 110.0, 5.0);
                    write(&path, f.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" "));
                }
            }
        }
    }
    if with_calib {
        write(&drive.parent().unwrap().join("calib_velo_to_cam.txt"), VELO_TO_CAM);
        write(&drive.parent().unwrap().join("calib_cam_to_cam.txt"), CAM_TO_CAM);
    }
}

fn convert(
    f: impl FnOnce(&mut RecordingWriter<Cursor<Vec<u8>>>) -> vltgs_io::Result<import::ImportReport>,
) -> (import::ImportReport, Recording) {
    let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
    let report = f(&mut w).unwrap();
    (report, Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap())
}

#[test]
fn generated_kitti_raw_drive_replays_as_frames() {
    let dir = tempfile::tempdir().unwrap();
    let drive = dir.path().join("2011_09_26/2011_09_26_drive_0001_sync");
    make_drive(&drive, 14, true);
    let (r, rec) = convert(|w| import::kitti_raw(&drive, w, &ImportOptions::default()));
    assert_eq!((r.clouds, r.images, r.odometry, r.fixes, r.points), (14, 14, 14, 14, 28), "{r}");
    assert!(r.static_tf && (r.span_s - 1.3).abs() < 1e-9, "{r}");
    assert!(r.notes.iter().any(|n| n.contains("calib_imu_to_velo")), "{r}");

    let frames: Vec<_> =
        rec.frames(&TopicMap::husky(), SyncConfig::default()).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(frames.len(), 12);
    let last = frames.last().unwrap();
    assert_eq!(last.velocities.len(), 10);
    assert!((last.velocities[9].value.v - 5.0).abs() < 1e-12);
    let pose = last.odom_from_robot.as_ref().unwrap().value;
    assert!((pose.x - 6.5).abs() < 0.05 && pose.y.abs() < 0.01, "{pose:?}");
    assert_eq!(last.image.as_ref().unwrap().value.to_rgb().unwrap().dimensions(), (64, 20));
    let info = &rec.read_topic::<CameraInfo>(CAMERA_INFO_TOPIC).unwrap()[0].1;
    assert_eq!((info.width, info.height, info.intrinsics()), (64, 20, (700.0, 700.0, 600.0, 180.0)));
    assert_eq!(rec.read_topic::<NavSatFix>("/gps/fix").unwrap().len(), 14);

    let tf = rec.tf_buffer().unwrap();
    let velo = tf.lookup("base_link", "velodyne", At::Latest).unwrap();
    assert!((velo.translation.vector - Vector3::new(0.0, 0.0, KITTI_VELODYNE_HEIGHT_M)).norm() < 1e-12);
    // camera 0.27 m ahead of the Velodyne and 0.08 m below it, looking forward
    let cam = tf.lookup("base_link", "camera_color_optical_frame", At::Latest).unwrap();
    assert!((cam.translation.vector - Vector3::new(0.27, 0.0, KITTI_VELODYNE_HEIGHT_M - 0.08)).norm() < 1e-9, "{cam}");
    assert!((cam.rotation * Vector3::z() - Vector3::x()).norm() < 1e-9);
    let odom = tf.lookup("odom", "base_link", At::Time(last.stamp_ns)).unwrap();
    assert!((odom.translation.vector.x - pose.x).abs() < 1e-9);

    // images without their calibration are an error naming the file
    let bare = dir.path().join("bare/drive");
    make_drive(&bare, 3, false);
    let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
    let e = import::kitti_raw(&bare, &mut w, &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("calib_cam_to_cam.txt"), "{e}");
}

/// The real 2011_09_26 calibration and OXTS packet (the drive's clouds and images are not in
/// `realdata`: generated ones stand in for them).
#[test]
fn real_kitti_raw_calibration_and_oxts() {
    let Some(real) = realdata("kitti_raw_2011_09_26_calib_oxts") else { return };
    let o = Oxts::read(&real.join("drive_0001_sync/oxts/data/0000000000.txt")).unwrap();
    assert_eq!((o.lat, o.lon, o.yaw), (49.015003823272, 8.4342971002335, -2.6087069803847));
    let dir = tempfile::tempdir().unwrap();
    let drive = dir.path().join("2011_09_26/2011_09_26_drive_0001_sync");
    make_drive(&drive, 3, false);
    for f in ["calib_imu_to_velo.txt", "calib_cam_to_cam.txt", "calib_velo_to_cam.txt"] {
        std::fs::copy(real.join(f), dir.path().join("2011_09_26").join(f)).unwrap();
    }
    for sensor in ["velodyne_points", "image_02", "oxts"] {
        std::fs::copy(
            real.join("drive_0001_sync").join(sensor).join("timestamps.txt"),
            drive.join(sensor).join("timestamps.txt"),
        )
        .unwrap();
    }
    std::fs::remove_dir_all(drive.join("oxts/data")).unwrap();
    write(
        &drive.join("oxts/data/0000000000.txt"),
        std::fs::read(real.join("drive_0001_sync/oxts/data/0000000000.txt")).unwrap(),
    );
    let (r, rec) = convert(|w| import::kitti_raw(&drive, w, &ImportOptions::default()));
    assert_eq!((r.clouds, r.images, r.odometry), (3, 3, 1), "{r}");
    // the real stamps: the first scan at 13:02:25.951199337 UTC
    let clouds = rec.read_topic::<vltgs_io::msg::PointCloud2>("/velodyne_points").unwrap();
    assert_eq!(clouds[0].0, 1_317_042_145_951_199_337);
    let tf = rec.tf_buffer().unwrap();
    let velo = tf.lookup("base_link", "velodyne", At::Latest).unwrap();
    let cam = tf.lookup("base_link", "camera_color_optical_frame", At::Latest).unwrap();
    // KITTI's setup: Velodyne 1.73 m up, the colour cameras 1.65 m, 0.27 m ahead of the Velodyne;
    // the OXTS unit 0.81 m behind and 0.31 m left of it (calib_imu_to_velo)
    println!("robot_from_velodyne {velo}\nbase_from_camera {cam}");
    assert!((velo.translation.vector.z - 1.73).abs() < 1e-9);
    assert!((velo.translation.vector.x - 0.81).abs() < 0.01 && (velo.translation.vector.y + 0.31).abs() < 0.01);
    assert!((cam.translation.vector.z - 1.65).abs() < 0.01, "{cam}");
    assert!((cam.translation.vector.x - velo.translation.vector.x - 0.27).abs() < 0.01, "{cam}");
    assert!((cam.rotation * Vector3::z() - Vector3::x()).norm() < 0.05, "camera looks forward");
}

#[test]
fn real_kitti_object_frames() {
    let Some(vis) = realdata("kitti_object_vis") else { return };
    let (r, rec) = convert(|w| import::kitti_object(&vis, w, &ImportOptions::default()));
    println!("{r}");
    assert_eq!((r.clouds, r.images, r.odometry), (3, 3, 0));
    let expected: usize =
        (0..3).map(|i| read_velodyne_bin(vis.join(format!("velodyne/00000{i}.bin"))).unwrap().len()).sum();
    assert_eq!(r.points, expected);
    assert!(r.notes.iter().any(|n| n.contains("frame 000001 differs")), "{r}");
    let images = rec.read_topic::<CompressedImage>("/camera/color/image_raw/compressed").unwrap();
    assert_eq!(images[0].1.data, std::fs::read(vis.join("image_2/000000.png")).unwrap(), "PNG bytes unchanged");
    assert_eq!(images[1].0 - images[0].0, 100_000_000);
    let cam = rec.tf_buffer().unwrap().lookup("base_link", "camera_color_optical_frame", At::Latest).unwrap();
    assert!((cam.translation.vector.z - 1.65).abs() < 0.02, "{cam}");
    let rec = rec.with_still_odometry(50.0).unwrap();
    let map = TopicMap { odometry: vltgs_io::STILL_ODOMETRY_TOPIC.into(), ..TopicMap::husky() };
    let frames: Vec<_> = rec.frames(&map, SyncConfig::default()).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(frames.len(), 1);
    assert!(frames[0].image.is_some());

    let Some(more) = realdata("kitti_object_more") else { return };
    let (r, _) = convert(|w| import::kitti_object(&more, w, &ImportOptions { rate_hz: 2.0, ..Default::default() }));
    assert_eq!((r.clouds, r.images), (3, 3));
    assert!((r.span_s - 1.0).abs() < 1e-9);
    assert!(!r.notes.iter().any(|n| n.contains("differs")), "the three share one calibration: {r}");
}

#[test]
fn real_pcd_sequence() {
    let Some(dir) = realdata("fast_gicp") else { return };
    let (r, rec) = convert(|w| import::pcd_dir(&dir, w, &ImportOptions::default()));
    println!("{r}");
    assert_eq!(r.clouds, 2);
    assert!(!r.static_tf);
    assert!(r.points > 100_000, "{r}");
    assert!(rec.tf_buffer().unwrap().is_empty());
}
