//! `vltgs plan` on a fixture scene writes a decision log that vltgs-io reads back, and
//! `vltgs drive` reports a closed-loop run.

use std::process::{Command, Output};

use vltgs_io::Recording;
use vltgs_io::msg::{CompressedImage, MarkerArray, Twist};
use vltgs_io::tf::At;

fn vltgs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("the vltgs binary runs")
}

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes/curb.mcap");

#[test]
fn plan_writes_the_decision_log() {
    let dir = tempfile::tempdir().unwrap();
    let o = vltgs(&["plan", "--mcap", SCENE, "--out", dir.path().to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("1 decisions (1 applied"), "{stdout}");
    let rec = Recording::open(dir.path().join("decisions.mcap")).unwrap();
    let topics: Vec<String> = rec.channels().unwrap().into_iter().map(|c| c.topic).collect();
    for t in [
        "/vltgs/overlay/compressed",
        "/vltgs/candidates",
        "/vltgs/selected_id",
        "/vltgs/selected_candidate",
        "/vltgs/prompt",
        "/vltgs/raw_answer",
        "/vltgs/latency/selector",
        "/vltgs/planner",
        "/vltgs/planner_path",
        "/cmd_vel",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} missing from {topics:?}");
    }
    let images = rec.read_topic::<CompressedImage>("/vltgs/overlay/compressed").unwrap();
    assert_eq!(images.len(), 1);
    assert!(images[0].1.to_rgb().is_ok());
    let markers = rec.read_topic::<MarkerArray>("/vltgs/candidates").unwrap();
    assert!(!markers[0].1.line_strips().unwrap().is_empty());
    let cmds = rec.read_topic::<Twist>("/cmd_vel").unwrap();
    assert!(cmds.len() >= 5, "{} commands", cmds.len());
    assert!(cmds.iter().all(|(_, c)| c.linear.x.is_finite() && c.linear.x <= 1.0 + 1e-9));
    // the fixture carries its mounts in /tf_static (vltgs_io::sim::scene writes them): read from
    // there, said so, and written into the log's tree
    assert!(stdout.contains("LiDAR mount from the recording's TF (base_link → velodyne)"), "{stdout}");
    let tf = rec.tf_buffer().unwrap();
    let lidar = tf.lookup("base_link", "velodyne", At::Latest).unwrap();
    assert!((lidar.translation.vector.z - 0.70).abs() < 1e-12);
    // the candidates are placed in the odometry frame at their own stamp
    let (stamp, arr) = &markers[0];
    assert_eq!(arr.markers[1].header.frame_id, "base_link");
    assert!(tf.lookup("odom", "camera_color_optical_frame", At::Time(*stamp)).is_ok());
}

/// `vltgs sim` writes /tf_static and /tf; `plan` takes the mounts from them and says so.
#[test]
fn plan_takes_the_mounts_from_the_recordings_tf() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim.mcap");
    let o = vltgs(&["sim", "--scenario", "curb", "--seed", "3", "--out", sim.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = vltgs(&["plan", "--bag", sim.to_str().unwrap(), "--out", dir.path().to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("LiDAR mount from the recording's TF (base_link → velodyne): xyz 0.000 0.000 0.700"),
        "{stdout}"
    );
    assert!(
        stdout.contains("camera mount from the recording's TF (base_link → camera_color_optical_frame)"),
        "{stdout}"
    );
    let log = Recording::open(dir.path().join("decisions.mcap")).unwrap();
    let channels = log.channels().unwrap();
    let tf_static = channels.iter().find(|c| c.topic == "/tf_static").expect("/tf_static in the log");
    assert_eq!((tf_static.schema_name.as_str(), tf_static.message_count), ("tf2_msgs/msg/TFMessage", 1));
    assert!(channels.iter().any(|c| c.topic == "/tf" && c.message_count >= 1));
}

#[test]
fn plan_takes_a_metric_goal_and_rejects_a_bad_one() {
    let dir = tempfile::tempdir().unwrap();
    let o = vltgs(&["plan", "--mcap", SCENE, "--goal", "20,-3", "--out", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = vltgs(&["plan", "--mcap", SCENE, "--goal", "20", "--out", dir.path().to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("two"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn drive_reports_failures_distance_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = vltgs(&["drive", "--scenario", "corner", "--route-length", "4", "--max-time-s", "8", "--out", out]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("route 4.0 m"), "{stdout}");
    assert!(stdout.contains("failures:") && stdout.contains("stuck > 10 s"), "{stdout}");
    assert!(stdout.contains(" s (simulated"), "{stdout}");
    // The log of the drive: decisions and one command per control cycle (20 Hz, at most 8 s).
    let rec = Recording::open(dir.path().join("decisions.mcap")).unwrap();
    let cmds = rec.read_topic::<Twist>("/cmd_vel").unwrap();
    assert!((2..=161).contains(&cmds.len()), "{} commands", cmds.len());
    assert!(cmds.windows(2).all(|w| w[1].0 - w[0].0 == 50_000_000), "commands are not 50 ms apart");
    assert!(!rec.read_topic::<CompressedImage>("/vltgs/overlay/compressed").unwrap().is_empty());
    let o = vltgs(&["drive", "--scenario", "moon"]);
    assert!(!o.status.success());
}

/// A rosbag2 SQLite bag of raw VLP-16 packets (TIER IV nebula's test bag in
/// `../shared/realdata/`, skipped when absent): it has no odometry, which `plan` names, and runs
/// with `--assume-still`; a VLP-32C bag's 32 rings do not fit the 16-row range image, which
/// `plan` says before the loop.
#[test]
fn plan_reads_rosbag2_sqlite_packet_bags() {
    let data = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/realdata/tier4_nebula");
    if !data.exists() {
        println!("skipping: {} not found (real data is optional)", data.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let vlp16 = data.join("vlp16/1673400471837873222");
    let vlp16 = vlp16.to_str().unwrap();
    let o = vltgs(&["plan", "--bag", vlp16, "--goal", "10,0", "--out", out]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("no odometry channel") && stderr.contains("--assume-still"),
        "{stderr}"
    );
    let o = vltgs(&["plan", "--bag", vlp16, "--assume-still", "--goal", "10,0", "--out", out]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("(sqlite3): LiDAR /velodyne_packets") && stdout.contains("2 frames"), "{stdout}");
    assert!(stdout.contains("1 decisions"), "{stdout}");
    let vlp32 = data.join("vlp32/1713492677464078412");
    let o = vltgs(&["plan", "--bag", vlp32.to_str().unwrap(), "--assume-still", "--goal", "10,0", "--out", out]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("ring") && stderr.contains("16 rows"), "{stderr}");
}
