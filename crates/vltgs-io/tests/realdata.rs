//! Readers against real files from public repositories (see shared/realdata/README.md).

mod common;

use common::realdata;
use vltgs_io::kitti::{KittiCalib, ObjectCalib, read_velodyne_bin};
use vltgs_io::msg::{Odometry, PoseWithCovarianceStamped};
use vltgs_io::pcd::{Pcd, PcdData};
use vltgs_io::{Recording, RosMessage, encode, schema};

/// The field lines of every section of a `ros2msg` text, comments and blank lines removed,
/// defaults and constants' spacing normalised.
fn sections(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = vec![(String::new(), Vec::new())];
    for line in text.lines() {
        if let Some(name) = line.strip_prefix("MSG: ") {
            out.push((name.trim().to_string(), Vec::new()));
            continue;
        }
        if line.starts_with("====") {
            continue;
        }
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let l = l.replace(" = ", "=").replace(" =", "=").replace("= ", "=");
        let l = l.split_whitespace().collect::<Vec<_>>().join(" ");
        out.last_mut().unwrap().1.push(l);
    }
    out.sort();
    out
}

#[test]
fn every_odom_message_of_a_ros2_bag() {
    let Some(path) = realdata("evo/nav2_turtlebot.mcap") else { return };
    let rec = Recording::open(&path).unwrap();
    let channels = rec.channels().unwrap();
    let odom_ch = channels.iter().find(|c| c.topic == "/odom").expect("an /odom channel");
    assert_eq!(odom_ch.schema_name, "nav_msgs/msg/Odometry");
    assert_eq!(odom_ch.message_count, 2639);

    let mut stamps = Vec::new();
    let mut reencoded_identical = 0;
    let mut schema_checked = false;
    for m in rec.messages().unwrap() {
        let m = m.unwrap();
        if m.topic() != "/odom" {
            if m.topic() == "/amcl_pose" {
                let p: PoseWithCovarianceStamped = m.decode().unwrap();
                assert!(p.pose.pose.position.x.is_finite() && p.header.frame_id == "map");
            }
            continue;
        }
        let o: Odometry = m.decode().unwrap();
        let pos = o.pose.pose.position;
        assert!(pos.x.is_finite() && pos.y.is_finite() && pos.z.is_finite());
        assert!(o.pose2().is_ok() && o.twist2().is_ok());
        assert_eq!(o.header.frame_id, "odom");
        assert_eq!(o.child_frame_id, "base_link");
        stamps.push(o.header.stamp.as_nanos());
        // our encoder writes the same bytes the ROS 2 node did (it may pad the end)
        let ours = encode(&o).unwrap();
        if m.data().starts_with(&ours) && m.data().len() - ours.len() < 8 {
            reencoded_identical += 1;
        }
        if !schema_checked {
            // the file's own schema text and ours describe the same fields
            let theirs = String::from_utf8(rec_schema(&rec, "/odom")).unwrap();
            assert_eq!(sections(&theirs), sections(&schema::schema_text::<Odometry>()), "{theirs}");
            schema_checked = true;
        }
    }
    assert_eq!(stamps.len(), 2639);
    assert!(stamps.windows(2).all(|w| w[1] > w[0]), "stamps increase");
    assert_eq!(reencoded_identical, 2639);
    assert_eq!(Odometry::TYPE_NAME, odom_ch.schema_name);
}

/// The raw schema bytes of a topic, through the mcap crate directly.
fn rec_schema(rec: &Recording, topic: &str) -> Vec<u8> {
    let bytes = std::fs::read(realdata("evo/nav2_turtlebot.mcap").unwrap()).unwrap();
    let _ = rec;
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let ch = summary.channels.values().find(|c| c.topic == topic).unwrap();
    ch.schema.as_ref().unwrap().data.to_vec()
}

#[test]
fn vlp16_pcd_with_rings() {
    let Some(path) = realdata("tier4_nebula/vlp16/1673400472138016708.pcd") else { return };
    let pcd = Pcd::read(&path).unwrap();
    assert_eq!(pcd.data, PcdData::Binary);
    assert_eq!(pcd.len(), 14_831);
    let cloud = pcd.to_point_cloud().unwrap();
    assert!(cloud.has_rings());
    assert_eq!(cloud.len() + cloud.dropped_non_finite(), 14_831);
    // channel c is the laser at -15 + 2c degrees (nebula sorts them by elevation): every
    // point's elevation from x, y, z is within half a degree of its ring's
    let mut rings_seen = [0usize; 16];
    for p in cloud.points() {
        let ring = p.ring.unwrap() as usize;
        assert!(ring < 16, "ring {ring}");
        rings_seen[ring] += 1;
        let el = f64::from(p.z).atan2(f64::from(p.x).hypot(f64::from(p.y))).to_degrees();
        let expected = -15.0 + 2.0 * ring as f64;
        assert!((el - expected).abs() < 0.5, "ring {ring}: elevation {el}");
    }
    // the lowest beam has no returns in this scan; the other 15 do
    assert!(rings_seen[1..].iter().all(|&n| n > 0), "{rings_seen:?}");
    // the file's own elevation field (radians) agrees with the geometry
    let el = pcd.field("elevation").unwrap();
    let z = pcd.field("z").unwrap();
    let d = pcd.field("distance").unwrap();
    for i in (0..pcd.len()).step_by(97) {
        if d[i] > 1.0 {
            let geom = (z[i] / d[i]).clamp(-1.0, 1.0).asin();
            assert!((geom - el[i]).abs() < 0.5f64.to_radians(), "point {i}: {geom} vs {}", el[i]);
        }
    }
    // time_stamp is integer nanoseconds after the scan stamp: within one 10 Hz revolution
    let tmax = cloud.points().iter().map(|p| p.time).fold(0.0f32, f32::max);
    assert!(tmax > 0.0 && tmax < 0.11, "{tmax}");
}

#[test]
fn vlp32_and_fast_gicp_pcds() {
    if let Some(p) = realdata("tier4_nebula/vlp32/1713492677464078412.pcd") {
        let c = Pcd::read(p).unwrap().to_point_cloud().unwrap();
        assert_eq!(c.len() + c.dropped_non_finite(), 26_216);
    }
    for (file, n) in [("fast_gicp/251370668.pcd", 69_088), ("fast_gicp/251371071.pcd", 69_792)] {
        let Some(p) = realdata(file) else { return };
        let pcd = Pcd::read(&p).unwrap();
        assert_eq!(pcd.len(), n);
        let c = pcd.to_point_cloud().unwrap();
        assert_eq!(c.len() + c.dropped_non_finite(), n);
        // outdoor Velodyne: points within 150 m, some intensity
        assert!(c.points().iter().all(|p| p.range() < 150.0));
        assert!(c.points().iter().any(|p| p.intensity > 0.0));
        // with padding appended, the same cloud
        let mut bytes = std::fs::read(&p).unwrap();
        bytes.extend_from_slice(&[0u8; 37]);
        assert_eq!(Pcd::parse(&bytes).unwrap().to_point_cloud().unwrap(), c);
    }
}

#[test]
fn kitti_scans_project_into_the_image() {
    for frame in ["000000", "000001", "000002"] {
        let Some(bin) = realdata(&format!("kitti_object_vis/velodyne/{frame}.bin")) else { return };
        let cloud = read_velodyne_bin(&bin).unwrap();
        let bytes = std::fs::metadata(&bin).unwrap().len() as usize;
        assert_eq!(cloud.len() + cloud.dropped_non_finite(), bytes / 16);
        assert!((115_000..=127_000).contains(&cloud.len()), "{}", cloud.len());
        assert!(cloud.points().iter().all(|p| (0.0..=1.0).contains(&p.intensity)));
        let calib = ObjectCalib::read(realdata(&format!("kitti_object_vis/calib/{frame}.txt")).unwrap()).unwrap();
        let (w, h) =
            image::image_dimensions(realdata(&format!("kitti_object_vis/image_2/{frame}.png")).unwrap()).unwrap();
        let m = calib.image_from_velo();
        let mut inside = 0;
        for p in cloud.points() {
            if let Some((u, v, _)) = calib.project(p) {
                // second route: the composed 3x4 matrix
                let x = nalgebra::Vector4::new(f64::from(p.x), f64::from(p.y), f64::from(p.z), 1.0);
                let hq = m * x;
                assert!((hq.x / hq.z - u).abs() < 1e-6 && (hq.y / hq.z - v).abs() < 1e-6);
                if u >= 0.0 && v >= 0.0 && u < f64::from(w) && v < f64::from(h) {
                    inside += 1;
                }
            }
        }
        assert!((18_000..=21_000).contains(&inside), "frame {frame}: {inside} points in the image");
    }
}

#[test]
fn kitti_raw_calibration() {
    let Some(p) = realdata("kitti_raw_2011_09_26_calib_oxts/calib_velo_to_cam.txt") else { return };
    let camera_from_velo = KittiCalib::read(p).unwrap().rigid_from_r_t().unwrap();
    let r = camera_from_velo.fixed_view::<3, 3>(0, 0).into_owned();
    assert!((r.determinant() - 1.0).abs() < 1e-5);
    assert!((r * r.transpose() - nalgebra::Matrix3::identity()).norm() < 1e-5);
    // LiDAR forward (x) is camera forward (z)
    assert!(r[(2, 0)] > 0.99);
    let cam = KittiCalib::read(realdata("kitti_raw_2011_09_26_calib_oxts/calib_cam_to_cam.txt").unwrap()).unwrap();
    let p2 = cam.matrix3x4("P_rect_02").unwrap();
    assert!(p2[(0, 0)] > 700.0 && p2[(2, 2)] == 1.0);
    assert_eq!(cam.get("S_rect_02").map(|s| s.len()), Some(2));
}

/// The TF of a `ros2 bag record` MCAP (a TurtleBot 4 in Nav2): `/tf_static` chains the camera
/// through four frames, `/tf` has `map → odom → base_link`. The expected numbers are what
/// `scripts/check_tf.py` (the Python `mcap` + `rosbags` packages) prints for this file.
#[test]
fn tf_of_a_ros2_bag() {
    use nalgebra::Vector3;
    use vltgs_io::tf::{At, TfFailure};

    let Some(path) = realdata("evo/nav2_turtlebot.mcap") else { return };
    let rec = Recording::open(&path).unwrap();
    let tf = rec.tf_buffer().unwrap();
    // base_link → shell_link (z 0.094) → oakd_camera_bracket (-0.118, 0, 0.053) → oakd_link
    // (0.058, 0, 0.097) → oakd_rgb_camera_frame → oakd_rgb_camera_optical_frame
    let cam = tf.lookup("base_link", "oakd_rgb_camera_optical_frame", At::Latest).unwrap();
    assert!((cam.translation.vector - Vector3::new(-0.060, 0.0, 0.244)).norm() < 1e-3, "{cam}");
    // the optical frame looks forward: its z is base_link's x
    assert!((cam.rotation * Vector3::z() - Vector3::x()).norm() < 1e-6, "{cam}");
    let lidar = tf.lookup("base_link", "rplidar_link", At::Latest).unwrap();
    assert!((lidar.translation.vector - Vector3::new(-0.040, 0.0, 0.193)).norm() < 1e-3, "{lidar}");
    assert!((lidar.rotation.euler_angles().2.to_degrees() - 90.0).abs() < 0.1);
    assert_eq!(tf.parent_of("base_link"), Some(("odom", false)));
    assert_eq!(tf.parent_of("odom"), Some(("map", false)));
    // odom → base_link at each /odom stamp equals the odometry message (both from the robot)
    let odom = rec.read_topic::<Odometry>("/odom").unwrap();
    let mut matched = 0;
    for (_, o) in odom.iter().skip(10).step_by(100) {
        let t = o.header.stamp.as_nanos();
        let Ok(m) = tf.lookup("odom", "base_link", At::Time(t)) else { continue };
        let p = o.pose.pose.position;
        assert!((m.translation.vector - Vector3::new(p.x, p.y, p.z)).norm() < 0.05, "{m} vs {p:?}");
        matched += 1;
    }
    assert!(matched >= 20, "{matched} odometry stamps inside /tf");
    // the camera in the map frame, chained through the dynamic edges at one time
    let t = odom[500].1.header.stamp.as_nanos();
    assert!(tf.lookup("map", "oakd_rgb_camera_optical_frame", At::Time(t)).is_ok());
    let e = tf.lookup("map", "base_link", At::Time(1)).unwrap_err();
    assert!(matches!(e, vltgs_io::IoError::Tf { failure: TfFailure::OutOfRange { .. }, .. }), "{e}");
}
