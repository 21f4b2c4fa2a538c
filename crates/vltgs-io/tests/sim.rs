//! A simulated scene written as a ROS 2 recording and read back as a frame.
#![cfg(feature = "sim")]

use std::io::Cursor;

use nalgebra::Vector3;
use vltgs_io::tf::At;

use vltgs_io::msg::{CameraInfo, NavSatFix, Path};
use vltgs_io::sim::{CAMERA_INFO_TOPIC, GOAL_FIX_TOPIC, REFERENCE_PATH_TOPIC, write_frame};
use vltgs_io::{Recording, RecordingWriter, SyncConfig, TopicMap};
use vltgs_sim::{ScenarioKind, WorldConfig, generate};

#[test]
fn crosswalk_scene_round_trips_through_mcap() {
    let world = generate(ScenarioKind::Crosswalk, 7, &WorldConfig::default()).unwrap();
    let frame = world.initial_frame().unwrap();
    let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
    let topics = TopicMap::husky();
    let n = write_frame(&mut w, &frame, &topics).unwrap();
    // /tf_static once, 10 odometry + 10 /tf, 3 scans, image + camera info, 2 fixes, the path
    assert_eq!(n, 1 + 20 + 3 + 2 + 3);
    let bytes = w.finish().unwrap().into_inner();
    check_tf_independently(&bytes, &frame);
    let rec = Recording::from_bytes(bytes).unwrap();
    let tf = rec.tf_buffer().unwrap();
    let robot_from_velodyne = tf.lookup("base_link", "velodyne", At::Latest).unwrap();
    let [x, y, z] = frame.lidar.robot_from_lidar_xyz;
    assert!((robot_from_velodyne.translation.vector - Vector3::new(x, y, z)).norm() < 1e-12);
    // the camera's optical axis (z) looks forward and down by the mount's pitch
    let robot_from_camera = tf.lookup("base_link", "camera_color_optical_frame", At::Latest).unwrap();
    let axis = robot_from_camera.rotation * Vector3::z();
    assert!((axis - frame.camera.model.robot_from_camera().rotation * Vector3::z()).norm() < 1e-12, "{axis}");
    assert!(axis.z < -0.1 && axis.x > 0.9, "{axis}");
    // odom → base_link at the frame's stamp is the frame's pose
    let odom = tf.lookup("odom", "base_link", At::Time(vltgs_io::sim::sim_stamp_ns(frame.stamp))).unwrap();
    assert!((odom.translation.vector.x - frame.world_from_robot.x).abs() < 1e-9);

    let frames: Vec<_> = rec.frames(&topics, SyncConfig::default()).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(frames.len(), 1);
    let f = &frames[0];
    for (ours, theirs) in f.scans.iter().zip(&frame.scans) {
        assert_eq!(*ours.value, theirs.cloud);
    }
    assert_eq!(f.velocities.iter().map(|v| v.value).collect::<Vec<_>>(), frame.odometry.velocities);
    let pose = f.odom_from_robot.as_ref().unwrap().value;
    assert!(
        (pose.x - frame.world_from_robot.x).abs() < 1e-9 && (pose.theta - frame.world_from_robot.theta).abs() < 1e-9
    );
    let img = f.image.as_ref().unwrap().value.to_rgb().unwrap();
    assert_eq!(img.dimensions(), frame.image.dimensions());
    let fix = f.fix.as_ref().unwrap().value;
    assert_eq!(fix, frame.robot_fix);

    let info = &rec.read_topic::<CameraInfo>(CAMERA_INFO_TOPIC).unwrap()[0].1;
    assert_eq!(info.intrinsics().0, frame.camera.model.intrinsics().fx);
    let goal = rec.read_topic::<NavSatFix>(GOAL_FIX_TOPIC).unwrap()[0].1.to_geo_fix().unwrap().unwrap();
    assert_eq!(goal, frame.goal_fix);
    let path = rec.read_topic::<Path>(REFERENCE_PATH_TOPIC).unwrap()[0].1.to_path2().unwrap();
    assert_eq!(path, frame.reference_path);
}

/// Reads the file with the `mcap` crate alone (no vltgs-io codec) and decodes `/tf_static`'s CDR
/// by hand: the channel, its schema and the mounts must be what a ROS 2 tool would see.
fn check_tf_independently(bytes: &[u8], frame: &vltgs_sim::SimFrame) {
    let mut statics = Vec::new();
    let mut tf_count = 0;
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/tf" {
            tf_count += 1;
        }
        if m.channel.topic != "/tf_static" {
            continue;
        }
        let schema = m.channel.schema.as_ref().expect("a schema");
        assert_eq!(schema.name, "tf2_msgs/msg/TFMessage");
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(m.channel.message_encoding, "cdr");
        statics.push(m.data.into_owned());
    }
    assert_eq!(statics.len(), 1, "/tf_static once");
    assert_eq!(tf_count, 10, "one /tf per odometry message");
    let d = &statics[0];
    assert_eq!(&d[..4], &[0, 1, 0, 0], "CDR little-endian encapsulation");
    let body = &d[4..];
    let mut at = 0usize;
    let align = |at: &mut usize, n: usize| *at = at.div_ceil(n) * n;
    let u32_at = |at: &mut usize| {
        align(at, 4);
        let v = u32::from_le_bytes(body[*at..*at + 4].try_into().unwrap());
        *at += 4;
        v
    };
    let f64_at = |at: &mut usize| {
        align(at, 8);
        let v = f64::from_le_bytes(body[*at..*at + 8].try_into().unwrap());
        *at += 8;
        v
    };
    let string_at = |at: &mut usize| {
        let len = u32_at(at) as usize; // with the terminating NUL
        let s = std::str::from_utf8(&body[*at..*at + len - 1]).unwrap().to_string();
        *at += len;
        s
    };
    let count = u32_at(&mut at);
    assert_eq!(count, 2);
    let mut mounts = Vec::new();
    for _ in 0..count {
        let _sec = u32_at(&mut at);
        let _nanosec = u32_at(&mut at);
        let parent = string_at(&mut at);
        let child = string_at(&mut at);
        let t: Vec<f64> = (0..3).map(|_| f64_at(&mut at)).collect();
        let q: Vec<f64> = (0..4).map(|_| f64_at(&mut at)).collect();
        assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-9, "unit quaternion {q:?}");
        mounts.push((parent, child, t));
    }
    assert_eq!(mounts[0].0, "base_link");
    assert_eq!(mounts[0].1, "velodyne");
    assert_eq!(mounts[0].2, frame.lidar.robot_from_lidar_xyz.to_vec());
    assert_eq!(mounts[1].0, "base_link");
    assert_eq!(mounts[1].1, "camera_color_optical_frame");
    assert_eq!(
        mounts[1].2,
        frame.camera.model.robot_from_camera().translation.vector.iter().copied().collect::<Vec<_>>()
    );
}

#[test]
fn a_written_scene_reads_back_with_its_ground_truth_and_cropped_scans() {
    use vltgs_io::sim::scene::{
        CROP_HALF_FOV_DEG, CROP_KEEP_RADIUS_M, SceneTruth, crop_scan, simulate_scene, write_scene,
    };
    let frame = simulate_scene(ScenarioKind::Corner, 3).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("corner.mcap");
    write_scene(&path, &frame).unwrap();
    let rec = Recording::open(&path).unwrap();
    let truth = SceneTruth::read(&rec, "corner.mcap").unwrap();
    assert_eq!(truth.name, "corner seed 3");
    assert_eq!(truth.semantic_map.cells(), frame.semantic_map.cells());
    assert_eq!(truth.semantic_map.frame_from_grid(), frame.semantic_map.frame_from_grid());
    assert_eq!(truth.reference_path.len(), frame.reference_path.len());
    for (a, b) in truth.reference_path.points().iter().zip(frame.reference_path.points()) {
        assert!((a - b).norm() < 1e-9);
    }
    // Cropped: the front 200° and everything near the sensor, nothing else.
    let scans = rec.read_topic::<vltgs_io::msg::PointCloud2>(&TopicMap::husky().lidar).unwrap();
    assert_eq!(scans.len(), 3);
    let last = scans[2].1.to_cloud().unwrap();
    let full = &frame.scans[2].cloud;
    assert_eq!(last.len(), crop_scan(full).len());
    assert!(last.len() < full.len());
    let half = CROP_HALF_FOV_DEG.to_radians() + 1e-6;
    assert!(last.points().iter().all(|p| p.y.atan2(p.x).abs() <= half || p.x.hypot(p.y) <= CROP_KEEP_RADIUS_M));
}

#[test]
fn a_scene_without_its_ground_truth_is_an_error_naming_it() {
    let world = generate(ScenarioKind::Curb, 1, &WorldConfig::default()).unwrap();
    let frame = world.initial_frame().unwrap();
    let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
    write_frame(&mut w, &frame, &TopicMap::husky()).unwrap();
    let rec = Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap();
    let e = vltgs_io::sim::scene::SceneTruth::read(&rec, "plain.mcap").unwrap_err().to_string();
    assert!(e.contains("plain.mcap") && e.contains("/ground_truth/semantic_map"), "{e}");
}
