//! The renderer and the workspace's one camera model agree: a point the renderer's ray for pixel
//! `(i, j)` hit projects, with the same `vltgs_core::CameraModel`, to `(i, j)` (pixel centres are
//! integer coordinates).

use nalgebra::Point2;
use vltgs_core::{PlumbBob, Pose2};
use vltgs_sim::{Camera, ScenarioKind, WorldConfig, generate};

/// Worst |Δ| (pixels) over a grid of pixels whose ray hits the ground (`|z| < 0.3 m` in the robot
/// frame), how many such pixels there were, and the smallest |Δ| had pixel centres been at
/// `(i + 0.5, j + 0.5)` instead (the convention the test must tell apart).
fn worst_ground_error(camera: Camera, kind: ScenarioKind, seed: u64, offset: Pose2) -> (f64, usize, f64) {
    let config = WorldConfig { camera, ..WorldConfig::default() };
    let world = generate(kind, seed, &config).unwrap();
    let start = world.start_pose();
    let world_from_robot = start * offset;
    let img = world.render(&world_from_robot);
    let k = camera.model.intrinsics();
    assert_eq!(img.dimensions(), (k.width, k.height));
    let (mut worst, mut n, mut shifted) = (0.0f64, 0usize, f64::INFINITY);
    for row in (0..k.height).step_by(7) {
        for col in (0..k.width).step_by(7) {
            let Some(p) = camera.hit_robot(&world, &world_from_robot, col, row) else { continue };
            if p.z.abs() > 0.3 {
                continue; // not the ground (a plant, a wall, a car)
            }
            let uv = camera.model.project(&p).expect("a rendered point is in front of the camera");
            worst = worst.max((uv - Point2::new(f64::from(col), f64::from(row))).norm());
            shifted = shifted.min((uv - Point2::new(f64::from(col) + 0.5, f64::from(row) + 0.5)).norm());
            n += 1;
        }
    }
    (worst, n, shifted)
}

#[test]
fn projected_ground_points_land_on_the_pixel_that_rendered_them() {
    let cases = [
        (Camera::default(), ScenarioKind::Crosswalk, 3, Pose2::IDENTITY),
        (Camera::default(), ScenarioKind::Curb, 5, Pose2::new(0.7, -0.4, 0.3)),
        (Camera::default().resized(1280, 720).unwrap(), ScenarioKind::FlowerBed, 1, Pose2::new(0.0, 0.0, -0.5)),
    ];
    for (camera, kind, seed, offset) in cases {
        let (worst, n, shifted) = worst_ground_error(camera, kind, seed, offset);
        println!(
            "{kind:?} seed {seed}, {}x{}: {n} ground pixels, worst |Δ| = {worst:.5} px",
            camera.model.intrinsics().width,
            camera.model.intrinsics().height
        );
        assert!(n > 500, "{kind:?}: only {n} ground pixels");
        assert!(worst <= 0.05, "{kind:?}: a ground point lands {worst:.4} px from the pixel that rendered it");
        assert!(shifted > 0.6, "a half-pixel shift would go unnoticed ({shifted:.3} px)");
    }
}

#[test]
fn a_distorted_lens_renders_where_it_projects() {
    let preset = Camera::default();
    let d = PlumbBob { k1: -0.12, k2: 0.02, p1: 5e-4, p2: -3e-4, k3: 0.0 };
    let model = vltgs_core::CameraModel::new(*preset.model.intrinsics(), d, *preset.model.camera_from_robot()).unwrap();
    let camera = Camera { model, ..preset };
    let (worst, n, _) = worst_ground_error(camera, ScenarioKind::Crosswalk, 3, Pose2::IDENTITY);
    println!("distorted lens: {n} ground pixels, worst |Δ| = {worst:.5} px");
    assert!(n > 500 && worst <= 0.05, "{n} pixels, worst {worst:.4} px");
}
