//! The shipped generator on a real outdoor VLP-16 scan with no map (`../shared/realdata/`,
//! skipped when absent): its candidates must keep further from the scan's obstacle returns
//! (0.15-1.0 m above the ground) than a straight fan does. `cargo run --release --example
//! real_campus` prints the figures and draws them.

use vltgs::core::Twist2;
use vltgs::cvae::Generator;
use vltgs::cvae::train::{lidar_obstacles, point_contact, straight_fan};

/// The real scan, or `None` (with a message) when `../shared` is absent.
fn real_scan() -> Option<vltgs::core::PointCloud> {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/realdata/vlp16_outdoor_campus/1621940222454757.pcd");
    if !path.exists() {
        println!("skipping: {} not found (real data is optional)", path.display());
        return None;
    }
    Some(vltgs::io::pcd::Pcd::read(&path).unwrap().to_point_cloud().unwrap())
}

#[test]
fn candidates_on_the_real_campus_scan_avoid_its_obstacles() {
    let Some(cloud) = real_scan() else { return };
    let g = Generator::embedded().unwrap();
    let candidates = g.generate(&[cloud.clone(), cloud.clone(), cloud.clone()], &[Twist2::new(0.0, 0.0); 10]).unwrap();
    assert_eq!(candidates.len(), 5);
    let (ground, obstacles) = lidar_obstacles(&cloud, (0.15, 1.0), 15.0).unwrap();
    // the README's figure: the sensor sits about 1.0 m up
    assert!((-1.1..-0.9).contains(&ground), "ground at {ground}");
    let ours = point_contact(&candidates, &obstacles, 0.34, 0.25);
    let fan = point_contact(&straight_fan(5, 16, 10.0, 40f64.to_radians()), &obstacles, 0.34, 0.25);
    println!("obstacle contact: generator {:.1} %, straight fan ±40° {:.1} %", 100.0 * ours, 100.0 * fan);
    assert!(ours < fan, "generator {ours:.3} vs fan {fan:.3}");
}

/// The loop's step detector (`vltgs_dwa::StepFilter`) on the real scan: a real VLP-16's noise
/// and a real sidewalk's texture must not turn the ground into steps. The sensor sits about
/// 1.0 m up (see above); the figures are printed for the README.
#[test]
fn the_step_detector_keeps_few_ground_returns_of_the_real_scan() {
    use vltgs::core::Pose2;
    use vltgs::dwa::{DwaConfig, ObstacleField, StepFilter};
    let Some(cloud) = real_scan() else { return };
    let config = DwaConfig::husky();
    let filter = config.lidar.mounted(Pose2::IDENTITY, 1.0, [0.0, 0.0]);
    let mut field = ObstacleField::new(12.0, 0.1).unwrap();
    field.rebuild_from_cloud(&cloud, &vltgs::dwa::LidarFilter { steps: StepFilter::OFF, ..filter }, &config.footprint);
    let band = field.stats();
    field.rebuild_from_cloud(&cloud, &filter, &config.footprint);
    let steps = field.stats();
    let ground = band.outside_height_band;
    println!(
        "real scan: {} returns, {} below or above the band, {} kept by the band, {} step edges ({:.2} % of those), \
         {} of the band's read as raised ground",
        band.input,
        ground,
        band.kept,
        steps.step_edges,
        100.0 * steps.step_edges as f64 / ground.max(1) as f64,
        steps.raised_ground,
    );
    // Every point the band kept stays or is raised ground; what is added are step edges
    // among the ground returns (edges are tested within 10 m, inside the grid).
    let added = (steps.kept + steps.raised_ground) as i64 - band.kept as i64;
    assert!((0..=steps.step_edges as i64).contains(&added), "{added} added: {band:?} -> {steps:?}");
    assert!(steps.raised_ground < band.kept / 2, "most of what the band keeps is upright: {steps:?}");
    assert!(steps.step_edges > 0, "a real sidewalk scene has curbs and kerbs: {steps:?}");
    assert!((steps.step_edges as f64) < 0.05 * ground as f64, "{steps:?}");
}
