//! `vltgs convert` turns a KITTI object folder and a PCD folder into recordings that
//! `vltgs plan` replays (the real KITTI frames of `../shared/realdata/`, skipped when absent).

use std::process::{Command, Output};

use vltgs_core::{LidarPoint, PointCloud};
use vltgs_io::Recording;
use vltgs_io::pcd::{PcdWriteFormat, write_pcd};
use vltgs_io::tf::At;

fn vltgs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("the vltgs binary runs")
}

fn text(o: &Output) -> String {
    format!("{}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn convert_a_pcd_folder_and_refuse_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let pcds = dir.path().join("pcds");
    std::fs::create_dir(&pcds).unwrap();
    for i in 0..3 {
        let c = PointCloud::new(vec![LidarPoint::xyz(5.0, i as f32, 0.0)]);
        std::fs::write(pcds.join(format!("{i}.pcd")), write_pcd(&c, PcdWriteFormat::Ascii)).unwrap();
    }
    let out = dir.path().join("p.mcap");
    let o = vltgs(&[
        "convert",
        "--pcd-dir",
        pcds.to_str().unwrap(),
        "--lidar-height",
        "0.9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("3 clouds (3 points)"), "{}", text(&o));
    let tf = Recording::open(&out).unwrap().tf_buffer().unwrap();
    assert_eq!(tf.lookup("base_link", "velodyne", At::Latest).unwrap().translation.vector.z, 0.9);
    let o = vltgs(&["convert", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o).contains("--kitti-raw"), "{}", text(&o));
    let o = vltgs(&["convert", "--pcd-dir", pcds.to_str().unwrap(), "--rate-hz", "0", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o).contains("rate 0 Hz"), "{}", text(&o));
}

/// KITTI object frames (an HDL-64E without ring numbers) → MCAP → `vltgs plan`.
#[test]
fn converted_kitti_object_frames_replay_through_plan() {
    let data = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/realdata/kitti_object_more");
    if !data.exists() {
        println!("skipping: {} not found (real data is optional)", data.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("kitti.mcap");
    let o = vltgs(&["convert", "--kitti-object", data.to_str().unwrap(), "--out", mcap.to_str().unwrap()]);
    println!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("3 clouds") && text(&o).contains("3 images"), "{}", text(&o));
    let out = dir.path().join("plan");
    let o = vltgs(&[
        "plan",
        "--bag",
        mcap.to_str().unwrap(),
        "--assume-still",
        "--goal",
        "15,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    println!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("LiDAR mount from the recording's TF (base_link → velodyne): xyz 0.000 0.000 1.730"), "{t}");
    assert!(t.contains("camera mount from the recording's TF (base_link → camera_color_optical_frame)"), "{t}");
    assert!(t.contains("1 decisions"), "{t}");
}
