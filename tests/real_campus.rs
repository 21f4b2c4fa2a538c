//! The shipped generator on a real outdoor VLP-16 scan with no map (`../shared/realdata/`,
//! skipped when absent): its candidates must keep further from the scan's obstacle returns
//! (0.15-1.0 m above the ground) than a straight fan does. `cargo run --release --example
//! real_campus` prints the figures and draws them.

use vltgs::core::Twist2;
use vltgs::cvae::Generator;
use vltgs::cvae::train::{lidar_obstacles, point_contact, straight_fan};

#[test]
fn candidates_on_the_real_campus_scan_avoid_its_obstacles() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/realdata/vlp16_outdoor_campus/1621940222454757.pcd");
    if !path.exists() {
        println!("skipping: {} not found (real data is optional)", path.display());
        return;
    }
    let cloud = vltgs::io::pcd::Pcd::read(&path).unwrap().to_point_cloud().unwrap();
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
