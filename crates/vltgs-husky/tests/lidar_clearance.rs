//! The LiDAR clearance step in the live perception: with `candidates.lidar_clearance` on, a
//! generated path that runs into a wall the scan shows is cut before it; off (the default),
//! the generator's paths are pooled as they come.

use std::sync::Arc;

use vltgs_core::{LidarPoint, Path2, Point2, PointCloud, Pose2, Twist2};
use vltgs_husky::{HuskyError, Perception, Profile, SensorFrame, TrajectoryGenerator};
use vltgs_vlm::PromptTemplate;

/// Straight ahead 10 m, and 45° to the left 10 m, whatever the scans.
#[derive(Debug)]
struct TwoPaths;

impl TrajectoryGenerator for TwoPaths {
    fn inputs(&self) -> (usize, usize) {
        (1, 1)
    }
    fn generate(&self, _: &[PointCloud], _: &[Twist2]) -> Result<Vec<Path2>, HuskyError> {
        let ray = |a: f64| {
            Path2::from_xy(&(1..=16).map(|i| 0.625 * i as f64).map(|r| (r * a.cos(), r * a.sin())).collect::<Vec<_>>())
        };
        Ok(vec![ray(0.0).unwrap(), ray(45f64.to_radians()).unwrap()])
    }
}

/// A wall across the robot's way 5 m ahead (y from -2 to 2 m), 0.5 m above the ground, in the
/// LiDAR frame of the default Husky mount (level, `lidar.xyz` above the base origin).
fn wall_scan(profile: &Profile) -> PointCloud {
    let [x0, y0, z0] = profile.lidar.xyz;
    let points = (-40..=40)
        .map(|k| LidarPoint::xyz((5.0 - x0) as f32, (k as f64 * 0.05 - y0) as f32, (0.5 - z0) as f32))
        .collect();
    PointCloud::new(points)
}

fn frame(cloud: PointCloud) -> SensorFrame {
    SensorFrame {
        stamp_s: 0.0,
        scans: vec![Arc::new(cloud)],
        velocities: vec![Twist2::new(0.5, 0.0)],
        odom_from_robot: Pose2::IDENTITY,
        image: None,
        image_stamp_s: None,
        fix: None,
    }
}

fn min_distance(path: &Path2, obstacles: &PointCloud, profile: &Profile) -> f64 {
    let [x0, y0, _] = profile.lidar.xyz;
    path.points()
        .iter()
        .flat_map(|p| {
            obstacles.points().iter().map(move |o| (p - Point2::new(o.x as f64 + x0, o.y as f64 + y0)).norm())
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_clearance_step_cuts_a_path_before_a_wall_the_scan_shows() {
    let off = Profile::husky();
    assert!(!off.candidates.lidar_clearance, "off by default (docs/TRAINING.md says why)");
    let cloud = wall_scan(&off);
    let mut plain = Perception::new(Arc::new(TwoPaths), &off, PromptTemplate::default()).unwrap();
    let raw = plain.push(&frame(cloud.clone())).unwrap().to_vec();
    assert_eq!(raw, TwoPaths.generate(&[], &[]).unwrap(), "off: the generator's paths as they come");
    assert!(min_distance(&raw[0], &cloud, &off) < 0.1, "the straight path runs into the wall");

    let on = Profile::from_toml_str("[candidates]\nlidar_clearance = true\n").unwrap();
    let mut cleared = Perception::new(Arc::new(TwoPaths), &on, PromptTemplate::default()).unwrap();
    let paths = cleared.push(&frame(cloud.clone())).unwrap().to_vec();
    assert_eq!(paths.len(), 2);
    let straight = &paths[0];
    assert_eq!(straight.len(), 16, "a cut path keeps its waypoint count");
    assert!(straight.last().unwrap().x < 5.0 - 0.34, "cut before the wall: {:?}", straight.last());
    assert!(min_distance(straight, &cloud, &on) >= 0.34 - 1e-6, "{}", min_distance(straight, &cloud, &on));
    // The 45° path passes the wall's left end (y = 2 m at x = 5 m) with room: pushed at most,
    // never cut, and clear of the wall.
    assert!(min_distance(&paths[1], &cloud, &on) >= 0.34 - 1e-6);
    assert!(paths[1].length() > 9.0, "{}", paths[1].length());
}

#[test]
fn bad_clearance_settings_are_named() {
    let e = Profile::from_toml_str("[candidates]\nlidar_clearance = true\nclearance_target_m = 0.1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("candidates.clearance_target_m"), "{e}");
}
