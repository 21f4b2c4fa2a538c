//! LiDAR and camera models against analytic answers.

mod common;

use common::{curb_world, flat_world, small_config};
use nalgebra::Point3;
use proptest::prelude::*;
use vltgs_core::CameraModel;
use vltgs_core::camera::robot_from_camera_mount;
use vltgs_core::{Point2, Pose2, SemanticClass as C, Twist2};
use vltgs_sim::{Camera, Layout, Material, Obstacle, ObstacleKind, ScenarioKind, World};

#[test]
fn flat_ground_gives_each_ring_its_analytic_range() {
    let mut config = small_config();
    config.lidar.dropout = 0.0;
    let h = config.lidar.robot_from_lidar_xyz[2];
    let world = flat_world(config.clone());
    let scan = world.scan(&Pose2::new(1.0, -2.0, 0.4), &Twist2::ZERO, 0.0);
    let sigma = config.lidar.range_noise_sigma;
    for ring in 0..16 {
        let e = config.lidar.elevation(ring);
        let pts: Vec<_> = scan.cloud.points().iter().filter(|p| p.ring == Some(ring as u16)).collect();
        if e >= 0.0 {
            assert!(pts.is_empty(), "ring {ring} looks up and must see only sky");
            continue;
        }
        assert_eq!(pts.len(), 1800, "ring {ring}");
        // horizontal distance h / tan|e|, slant range h / sin|e|, noise σ along the ray
        let horizontal = h / e.abs().tan();
        let mean: f64 = pts.iter().map(|p| (p.x as f64).hypot(p.y as f64)).sum::<f64>() / pts.len() as f64;
        assert!((mean - horizontal).abs() < 0.01, "ring {ring}: mean {mean} vs {horizontal}");
        for p in &pts {
            let d = (p.range() as f64 - h / e.abs().sin()).abs();
            assert!(d < 6.0 * sigma, "ring {ring}: range off by {d} m");
        }
        let std =
            (pts.iter().map(|p| (p.range() as f64 - h / e.abs().sin()).powi(2)).sum::<f64>() / pts.len() as f64).sqrt();
        assert!((std - sigma).abs() < 0.3 * sigma, "ring {ring}: noise σ {std}");
    }
}

#[test]
fn scan_has_rings_times_and_dropouts() {
    let world = flat_world(small_config());
    let scan = world.scan(&Pose2::IDENTITY, &Twist2::new(1.0, 0.2), 3.0);
    assert!(scan.cloud.has_rings());
    let max_points = 8 * 1800;
    let lost = max_points - scan.cloud.len();
    // 0.3 % dropouts of 14,400 downward firings: about 43
    assert!(lost > 10 && lost < 100, "{lost} dropouts");
    for p in scan.cloud.points() {
        assert!((0.0..0.1).contains(&p.time));
        assert!(p.ring.is_some_and(|r| r < 8));
        assert!((0.0..=255.0).contains(&p.intensity));
    }
    // same call, same scan; another stamp, other noise
    let bits = |s: &vltgs_sim::LidarScan| s.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
    let again = world.scan(&Pose2::IDENTITY, &Twist2::new(1.0, 0.2), 3.0);
    assert!(bits(&scan) == bits(&again) && scan.cloud == again.cloud, "same call, different scan");
    assert!(bits(&scan) != bits(&world.scan(&Pose2::IDENTITY, &Twist2::new(1.0, 0.2), 3.1)));
}

#[test]
fn curb_shows_as_a_step_in_the_scan() {
    let curb = 0.15;
    let mut config = small_config();
    config.lidar.range_noise_sigma = 0.005;
    config.lidar.dropout = 0.0;
    let h = config.lidar.robot_from_lidar_xyz[2];
    let world = curb_world(curb, config);
    let scan = world.scan(&Pose2::IDENTITY, &Twist2::ZERO, 0.0);
    // the forward-looking firings: column 0 (azimuth 0) and its neighbours
    let fwd: Vec<_> = scan.cloud.points().iter().filter(|p| p.y.abs() < 0.3 && p.x > 0.0 && p.z < 0.0).collect();
    let near: Vec<_> = fwd.iter().filter(|p| p.x < 3.7).collect();
    let far: Vec<_> = fwd.iter().filter(|p| p.x > 4.1).collect();
    assert!(near.len() >= 3 && far.len() >= 3, "{} near, {} far", near.len(), far.len());
    for p in &near {
        assert!((p.z as f64 + h).abs() < 0.03, "sidewalk point at z {}", p.z);
    }
    for p in &far {
        assert!((p.z as f64 + h + curb).abs() < 0.03, "road point at z {}", p.z);
    }
    // and geometry alone marks the curb line as not traversable
    assert!(!world.is_geometrically_traversable(&Point2::new(3.98, 0.0)));
    assert!(!world.is_geometrically_traversable(&Point2::new(4.02, 0.0)));
    assert!(world.is_geometrically_traversable(&Point2::new(2.0, 0.0)));
    assert!(world.is_geometrically_traversable(&Point2::new(6.0, 0.0)));
}

#[test]
fn a_known_point_lands_on_the_predicted_pixel() {
    let config = small_config();
    let cam = config.camera;
    let mut l = Layout::new(Point2::new(-20.0, -20.0), Point2::new(20.0, 20.0), C::Sidewalk, Material::Concrete);
    let centre = [6.0, 0.8, 1.0];
    l.obstacles.push(Obstacle {
        kind: ObstacleKind::Plant,
        position: Point2::new(centre[0], centre[1]),
        base_z: 0.0,
        radius: 0.15,
        height: centre[2] + 0.15,
        yaw: 0.0,
        colour: [255, 0, 0],
    });
    let world =
        World::from_layout(l, Pose2::IDENTITY, Point2::new(-5.0, 0.0), ScenarioKind::Custom, 1, config).unwrap();
    let img = world.render(&Pose2::IDENTITY);
    let (mut su, mut sv, mut n) = (0.0, 0.0, 0.0);
    for (u, v, px) in img.enumerate_pixels() {
        if px[0] > 120 && px[1] < 60 && px[2] < 60 {
            // pixel centres are integer coordinates (vltgs_core::camera)
            su += f64::from(u);
            sv += f64::from(v);
            n += 1.0;
        }
    }
    assert!(n >= 4.0, "the ball covers {n} pixels");
    let [pu, pv] = project(&cam, centre);
    assert!(
        (su / n - pu).abs() < 1.0 && (sv / n - pv).abs() < 1.0,
        "centroid ({}, {}) vs projection ({pu}, {pv})",
        su / n,
        sv / n
    );
    // the same pixel seen from a turned robot moves to where the model says
    let turned = Pose2::new(0.0, 0.0, 0.1);
    let p_robot = turned.inverse().transform_point(&Point2::new(centre[0], centre[1]));
    assert!(project(&cam, [p_robot.x, p_robot.y, centre[2]])[0] > pu);
}

fn project(cam: &Camera, p: [f64; 3]) -> [f64; 2] {
    let uv = cam.model.project(&Point3::new(p[0], p[1], p[2])).expect("in front of the camera");
    [uv.x, uv.y]
}

#[test]
fn the_default_camera_is_the_preset_at_640x360() {
    let c = Camera::default();
    let preset = CameraModel::d435i_on_husky();
    assert_eq!(c.model, preset.resized(640, 360).unwrap());
    let k = c.model.intrinsics();
    assert!((k.hfov() - preset.intrinsics().hfov()).abs() < 1e-12 && (k.fx - k.fy).abs() < 1e-12);
    assert_eq!(Camera::default().resized(1280, 720).unwrap().model, preset);
}

proptest! {
    #[test]
    fn pixel_rays_pass_through_projected_points(x in 1.0..40.0f64, y in -20.0..20.0f64, z in -1.0..5.0f64,
                                                 pitch in -0.3..0.3f64, yaw in -0.5..0.5f64) {
        let mount = robot_from_camera_mount(0.35, 0.0, 0.65, 0.0, pitch, yaw);
        let cam = Camera::default().model.with_mount(mount).unwrap();
        if let Some(uv) = cam.project(&Point3::new(x, y, z)) {
            let d = cam.pixel_ray(&uv).unwrap();
            let to = Point3::new(x, y, z) - Point3::from(cam.robot_from_camera().translation.vector);
            let dot = d.dot(&to) / to.norm();
            prop_assert!(dot > 1.0 - 1e-9, "ray misses the point: cos = {}", dot);
        }
    }
}
