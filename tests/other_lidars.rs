//! Other LiDARs than a VLP-16 through the planning path (profile → generator projection →
//! perception), on real data from `../shared/realdata`: KITTI's HDL-64E frames and a VLP-32C
//! packet capture (whose ring numbers 16..31 are no row of the network's image).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use vltgs_core::{Point2, PointCloud, Pose2, Twist2};
use vltgs_cvae::{Generator, RangeImage};
use vltgs_husky::{LidarModel, LidarProfile, Perception, Profile, SensorFrame};
use vltgs_io::kitti::read_velodyne_bin;
use vltgs_io::velodyne::{Decoder, Model, read_pcap, split_revolutions};

fn realdata(rel: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata").join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("skipping: ../shared/realdata/{rel} is absent");
        None
    }
}

fn kitti_profile() -> Profile {
    Profile::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/vltgs-husky/profiles/kitti_hdl64e.toml")).unwrap()
}

/// One frame of `scans` copies of `cloud` (a single frame fills the generator's scan history,
/// as at start-up), the robot standing still at the origin.
fn still_frame(cloud: PointCloud, scans: usize, velocities: usize) -> SensorFrame {
    let cloud = Arc::new(cloud);
    SensorFrame {
        stamp_s: 0.0,
        scans: vec![cloud; scans],
        velocities: vec![Twist2::new(0.0, 0.0); velocities],
        odom_from_robot: Pose2::IDENTITY,
        image: None,
        image_stamp_s: None,
        fix: None,
    }
}

/// Rows of channel 0 with at least one return, and the returns per row.
fn rows_filled(image: &RangeImage) -> (usize, Vec<usize>) {
    let per_row: Vec<usize> = (0..image.rows()).map(|r| image.filled_in_row(0, r)).collect();
    (per_row.iter().filter(|n| **n > 0).count(), per_row)
}

#[test]
fn kitti_hdl64e_frames_plan_through_the_perception() {
    let frames = ["kitti_object_vis/velodyne/000000.bin", "kitti_object_more/velodyne/000003.bin"];
    let profile = kitti_profile();
    assert_eq!(profile.lidar.model, LidarModel::Hdl64e);
    let generator = profile.apply_lidar(Generator::embedded().unwrap()).unwrap();
    let cfg = *generator.range_image_config();
    let (n_scans, n_vel) = (generator.config().scans, generator.config().velocity_samples);
    let mut perception = Perception::new(Arc::new(generator), &profile, Default::default()).unwrap();
    for rel in frames {
        let Some(path) = realdata(rel) else { return };
        let cloud = read_velodyne_bin(&path).unwrap();
        // Share of the points the range image keeps, of all and of those in its 200° and 100 m.
        let kept = cloud.points().iter().filter(|p| cfg.cell(p).unwrap().is_some()).count();
        let in_view = cloud
            .points()
            .iter()
            .filter(|p| {
                let az = f64::from(p.y).atan2(f64::from(p.x)).abs();
                az < cfg.horizontal_fov / 2.0 && p.range() > 0.0 && f64::from(p.range()) <= cfg.max_range
            })
            .count();
        let image = RangeImage::from_cloud(&cloud, &cfg).unwrap();
        let (filled, per_row) = rows_filled(&image);
        println!(
            "{rel}: {} points, {kept} kept ({:.1} % of all, {:.1} % of the {in_view} in the 200° view); \
             rows filled {filled}/16; cells filled per row (row 0 = -15°): {per_row:?}",
            cloud.len(),
            100.0 * kept as f64 / cloud.len() as f64,
            100.0 * kept as f64 / in_view as f64
        );
        // The HDL-64E's beams span about +2° ... -24.9°: the rows -15° ... +1° (0..=8) are
        // filled on most columns, +3° (row 9, whose window starts at +2°) on many, +5° (row 10)
        // only by a few returns whose elevation from the sensor origin reads above 4° (the
        // units' calibrated beams and laser offsets differ from the nominal table), none higher.
        assert!(filled >= 9, "{rel}: {per_row:?}");
        assert!(per_row[..9].iter().all(|n| *n > 1000), "{rel}: {per_row:?}");
        assert!(per_row[10] < 200 && per_row[11..].iter().all(|n| *n == 0), "{rel}: {per_row:?}");
        // The loop's path: 5 finite candidates of 16 waypoints from the generator, pooled.
        let frame = still_frame(cloud, n_scans, n_vel);
        let paths = perception.push(&frame).unwrap().to_vec();
        assert_eq!(paths.len(), 5, "{rel}");
        for p in &paths {
            assert_eq!(p.len(), 16);
            assert!(p.points().iter().all(|q| q.x.is_finite() && q.y.is_finite()), "{rel}: {p:?}");
        }
        let prepared = perception.prepare(&frame, Point2::new(15.0, 0.0)).unwrap();
        assert!(!prepared.candidates.is_empty(), "{rel}");
        perception.reset();
    }
}

#[test]
fn a_vlp32c_cloud_needs_its_model_in_the_profile() {
    let Some(path) = realdata("velodyne_pcap/velodyne_vlp32.pcap") else { return };
    let packets = read_pcap(&path).unwrap();
    let stream: Vec<(u64, &[u8])> = packets.iter().map(|p| (p.stamp_ns, p.data.as_slice())).collect();
    let scans = split_revolutions(&stream, &Decoder::with_model(Model::Vlp32c)).unwrap();
    let cloud = scans.into_iter().map(|s| s.cloud).max_by_key(PointCloud::len).unwrap();
    assert!(cloud.points().iter().any(|p| p.ring.is_some_and(|r| r >= 16)));
    let network = *Generator::embedded().unwrap().range_image_config();
    // As a VLP-16 (the Husky default), ring 16 and up are no row: a clear error, not garbage.
    let husky = Profile::husky().lidar.range_image_config(&network);
    assert!(RangeImage::from_cloud(&cloud, &husky).unwrap_err().to_string().contains("ring"));
    // Named as a VLP-32C, its rings are ignored and its elevations fill the rows they reach.
    let vlp32 = LidarProfile { model: LidarModel::Vlp32c, ..Default::default() };
    let image = RangeImage::from_cloud(&cloud, &vlp32.range_image_config(&network)).unwrap();
    let (filled, per_row) = rows_filled(&image);
    let reach = vlp32.rings_per_row(&network).unwrap();
    println!("VLP-32C capture ({} points): rows filled {filled}/16 {per_row:?}; rings per row {reach:?}", cloud.len());
    // Exactly the rows the VLP-32C's rings reach are filled: none is within 1° of -13°, +9° or
    // +13°, so those rows stay empty (rings -15.6° and -11.3° straddle -13°).
    for (row, rings) in reach.iter().enumerate() {
        assert_eq!(per_row[row] > 0, *rings > 0, "row {row}: {per_row:?} vs rings {reach:?}");
    }
    assert_eq!(filled, 13);
}
