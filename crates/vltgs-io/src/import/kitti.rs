//! KITTI raw drives and object frames (see the module docs of [`super`]).

use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use nalgebra::Isometry3;

use super::{
    Event, ImportOptions, ImportReport, Item, Oxts, check_rate, files_with, kitti_base_from_velo, read_timestamps,
    robot_from_camera, synthetic_stamp, write_events,
};
use crate::kitti::{KittiCalib, ObjectCalib};
use crate::tf::{self, CAMERA_FRAME, LIDAR_FRAME};
use crate::{IoError, RecordingWriter, Result};

/// The calibration file `name` of a raw drive: in the date folder above the drive, or in the
/// drive folder itself.
fn raw_calib(drive: &Path, name: &str) -> Option<PathBuf> {
    let up = drive.parent().map(|p| p.join(name));
    up.filter(|p| p.is_file()).or_else(|| Some(drive.join(name)).filter(|p| p.is_file()))
}

/// The index in the name of a KITTI raw file (`0000000042.bin` → 42).
fn index_of(path: &Path) -> Result<usize> {
    path.file_stem().and_then(|s| s.to_str()).and_then(|s| s.parse().ok()).ok_or_else(|| IoError::Kitti {
        what: path.display().to_string(),
        reason: "the name is not a frame number".into(),
    })
}

/// The stamps of a sensor folder's files: from its `timestamps.txt` by the number in each
/// name, or at `rate_hz` without one.
fn stamps(folder: &Path, files: &[PathBuf], rate_hz: f64, report: &mut ImportReport) -> Result<Vec<u64>> {
    let ts = folder.join("timestamps.txt");
    if !ts.is_file() {
        report.notes.push(format!("{}: no timestamps.txt, {rate_hz} Hz assumed", folder.display()));
        return files.iter().map(|f| Ok(synthetic_stamp(index_of(f)?, rate_hz))).collect();
    }
    let all = read_timestamps(&ts)?;
    files
        .iter()
        .map(|f| {
            let i = index_of(f)?;
            all.get(i).copied().ok_or_else(|| IoError::Kitti {
                what: f.display().to_string(),
                reason: format!("frame {i}, but {} has {} lines", ts.display(), all.len()),
            })
        })
        .collect()
}

/// A KITTI raw drive folder (`2011_09_26/2011_09_26_drive_0001_sync/`): `velodyne_points/data/*.bin`
/// (required), `image_02/data/*.png` (with the date folder's `calib_cam_to_cam.txt` and
/// `calib_velo_to_cam.txt`), `oxts/data/*.txt`, each folder's `timestamps.txt`; the OXTS mount
/// from `calib_imu_to_velo.txt`.
pub fn kitti_raw<W: Write + Seek>(
    drive: &Path,
    w: &mut RecordingWriter<W>,
    opts: &ImportOptions,
) -> Result<ImportReport> {
    check_rate(opts.rate_hz)?;
    let mut report = ImportReport { source: format!("KITTI raw drive {}", drive.display()), ..Default::default() };
    let velo_dir = drive.join("velodyne_points");
    let clouds = files_with(&velo_dir.join("data"), "bin")?;
    let cloud_stamps = stamps(&velo_dir, &clouds, opts.rate_hz, &mut report)?;
    let mut events: Vec<Event> =
        clouds.into_iter().zip(cloud_stamps).map(|(p, t)| Event { stamp_ns: t, item: Item::Cloud(p) }).collect();

    // base_link: on the ground under the OXTS unit when its mount is known, else under the
    // Velodyne, which is KITTI_VELODYNE_HEIGHT_M up
    let robot_from_velo = match (opts.robot_from_lidar, raw_calib(drive, "calib_imu_to_velo.txt")) {
        (Some(m), _) => m,
        (None, Some(path)) => {
            let velo_from_imu =
                tf::isometry_from_matrix(&KittiCalib::read(&path)?.rigid_from_r_t()?, "calib_imu_to_velo")?;
            let imu_from_velo = velo_from_imu.inverse();
            let imu_height = super::KITTI_VELODYNE_HEIGHT_M - imu_from_velo.translation.vector.z;
            Isometry3::translation(0.0, 0.0, imu_height) * imu_from_velo
        }
        (None, None) => {
            report.notes.push("no calib_imu_to_velo.txt: base_link is under the Velodyne".into());
            kitti_base_from_velo()
        }
    };

    let image_dir = drive.join("image_02");
    let mut robot_from_cam = None;
    if image_dir.join("data").is_dir() {
        let find = |name: &str| {
            raw_calib(drive, name).ok_or_else(|| IoError::Kitti {
                what: name.into(),
                reason: format!("not in {} nor its parent (needed for image_02)", drive.display()),
            })
        };
        let calib = ObjectCalib::from_raw(
            &KittiCalib::read(find("calib_cam_to_cam.txt")?)?,
            &KittiCalib::read(find("calib_velo_to_cam.txt")?)?,
        )?;
        robot_from_cam = Some(robot_from_camera(&robot_from_velo, &calib)?);
        let images = files_with(&image_dir.join("data"), "png")?;
        let image_stamps = stamps(&image_dir, &images, opts.rate_hz, &mut report)?;
        events.extend(
            images
                .into_iter()
                .zip(image_stamps)
                .map(|(path, t)| Event { stamp_ns: t, item: Item::Image { path, calib: Box::new(calib.clone()) } }),
        );
    } else {
        report.notes.push("no image_02/data: no camera".into());
    }

    let oxts_dir = drive.join("oxts");
    if oxts_dir.join("data").is_dir() {
        let packets = files_with(&oxts_dir.join("data"), "txt")?;
        let oxts_stamps = stamps(&oxts_dir, &packets, opts.rate_hz, &mut report)?;
        for (path, t) in packets.iter().zip(oxts_stamps) {
            events.push(Event { stamp_ns: t, item: Item::Oxts(Oxts::read(path)?) });
        }
    } else {
        report.notes.push("no oxts/data: no odometry (replay with `vltgs plan --assume-still`)".into());
    }
    let statics =
        tf::mounts_message(0, (LIDAR_FRAME, &robot_from_velo), robot_from_cam.as_ref().map(|m| (CAMERA_FRAME, m)));
    write_events(w, events, Some(statics), &opts.topics, &mut report)?;
    Ok(report)
}

/// A KITTI object folder (`training/` or `testing/`): `velodyne/*.bin`, and for each frame
/// `image_2/NNNNNN.png` with `calib/NNNNNN.txt` when present. The frames are unrelated single
/// frames: they are written as a sequence at `opts.rate_hz`, in file order.
pub fn kitti_object<W: Write + Seek>(
    dir: &Path,
    w: &mut RecordingWriter<W>,
    opts: &ImportOptions,
) -> Result<ImportReport> {
    check_rate(opts.rate_hz)?;
    let mut report = ImportReport { source: format!("KITTI object frames {}", dir.display()), ..Default::default() };
    let clouds = files_with(&dir.join("velodyne"), "bin")?;
    report.notes.push(format!(
        "{} single frames (not a sequence) written in file order at {} Hz; no odometry: replay with \
         `vltgs plan --assume-still`",
        clouds.len(),
        opts.rate_hz
    ));
    let robot_from_velo = opts.robot_from_lidar.unwrap_or_else(kitti_base_from_velo);
    let mut events = Vec::new();
    let mut first_camera: Option<Isometry3<f64>> = None;
    let mut worst = (0.0f64, 0.0f64, String::new());
    for (i, cloud) in clouds.into_iter().enumerate() {
        let t = synthetic_stamp(i, opts.rate_hz);
        let stem = cloud.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
        let image = dir.join("image_2").join(format!("{stem}.png"));
        events.push(Event { stamp_ns: t, item: Item::Cloud(cloud) });
        if !image.is_file() {
            continue;
        }
        let calib = ObjectCalib::read(dir.join("calib").join(format!("{stem}.txt")))?;
        let cam = robot_from_camera(&robot_from_velo, &calib)?;
        match &first_camera {
            None => first_camera = Some(cam),
            Some(first) => {
                let d = first.inverse() * cam;
                let (dt, da) = (d.translation.vector.norm(), d.rotation.angle().to_degrees());
                if dt > worst.0 || da > worst.1 {
                    worst = (worst.0.max(dt), worst.1.max(da), stem.clone());
                }
            }
        }
        events.push(Event { stamp_ns: t, item: Item::Image { path: image, calib: Box::new(calib) } });
    }
    if first_camera.is_none() {
        report.notes.push("no image_2/*.png beside the clouds: no camera".into());
    }
    if worst.0 > 0.01 || worst.1 > 0.5 {
        report.notes.push(format!(
            "/tf_static holds the first frame's camera mount; frame {} differs by {:.3} m, {:.2}° (its \
             CameraInfo has its own intrinsics)",
            worst.2, worst.0, worst.1
        ));
    }
    let statics =
        tf::mounts_message(0, (LIDAR_FRAME, &robot_from_velo), first_camera.as_ref().map(|m| (CAMERA_FRAME, m)));
    write_events(w, events, Some(statics), &opts.topics, &mut report)?;
    Ok(report)
}
