//! `vltgs walkable` end to end: a simulated camera image in, a mask of its size out; bad input
//! named in the error.

use std::process::Command;

fn vltgs(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("run vltgs")
}

#[test]
fn the_mask_has_the_images_size_and_marks_the_pavement_under_the_robot() {
    let dir = tempfile::tempdir().unwrap();
    let config = vltgs_sim::WorldConfig::default();
    let world = vltgs_sim::generate(vltgs_sim::ScenarioKind::Curb, 2, &config).unwrap();
    let image = config.camera.render(&world, &world.start_pose());
    let input = dir.path().join("frame.png");
    image.save(&input).unwrap();
    let mask_path = dir.path().join("mask.png");
    let out = vltgs(&["walkable", "--image", input.to_str().unwrap(), "--out", mask_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("% walkable"), "{stdout}");
    let mask = image::open(&mask_path).unwrap().to_luma8();
    assert_eq!(mask.dimensions(), image.dimensions());
    // the robot starts on the sidewalk: the bottom centre is walkable, the top row (sky) is not
    let (w, h) = mask.dimensions();
    assert!(mask.get_pixel(w / 2, h - 1)[0] > 200, "bottom centre {}", mask.get_pixel(w / 2, h - 1)[0]);
    assert!(mask.get_pixel(w / 2, 0)[0] < 55, "top centre {}", mask.get_pixel(w / 2, 0)[0]);
}

#[test]
fn a_missing_or_broken_image_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.png");
    std::fs::write(&broken, b"not a png").unwrap();
    let out_path = dir.path().join("m.png");
    for input in [dir.path().join("absent.png"), broken] {
        let out = vltgs(&["walkable", "--image", input.to_str().unwrap(), "--out", out_path.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(input.file_name().unwrap().to_str().unwrap()), "{err}");
    }
}
