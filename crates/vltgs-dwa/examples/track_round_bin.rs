//! The tracker closing the loop on a built-in case: a selected path runs straight past a bin
//! that the path's generator missed, so the Husky would scrape it. Every 0.1 s the controller
//! sees the bin in the robot frame and picks a command; a perfect unicycle with perfect
//! odometry drives it. Prints, every 0.5 s, the pose, the command, how many of the 651
//! rollouts no critic rejected, and the footprint's clearance from the bin.
//!
//! Run: `cargo run -p vltgs-dwa --example track_round_bin`

use vltgs_core::{Path2, Point2, Pose2};
use vltgs_dwa::{DwaConfig, Footprint, PathTracker, TrackStatus};

/// Distance from the footprint at `world_from_robot` to the nearest point, metres.
fn clearance(footprint: &Footprint, world_from_robot: &Pose2, points: &[Point2]) -> f64 {
    let Footprint::Rectangle { front, rear, half_width } = *footprint else { unreachable!("the Husky is a box") };
    let robot_from_world = world_from_robot.inverse();
    let gap = |p: &Point2| {
        let q = robot_from_world * *p;
        (-rear - q.x).max(q.x - front).max(0.0).hypot((q.y.abs() - half_width).max(0.0))
    };
    points.iter().map(gap).fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = DwaConfig::husky();
    let mut tracker = PathTracker::new(config)?;

    // The selected path: 8 m straight ahead (x forward, y left, metres; origin excluded).
    let path = Path2::from_xy(&(1..=16).map(|i| (0.5 * f64::from(i), 0.0)).collect::<Vec<_>>())?;
    // A 0.4 m bin, 4 m ahead, its left side 0.25 m right of the path: closer than the Husky's
    // half width (0.335 m) plus the 0.05 m safety margin. Its outline every 5 cm, as a scan
    // would show it, in the world (= odometry) frame.
    let bin: Vec<Point2> = (0..8)
        .flat_map(|i| {
            let t = 0.05 * f64::from(i);
            [(3.8 + t, -0.25), (4.2, -0.25 - t), (4.2 - t, -0.65), (3.8, -0.65 + t)]
        })
        .map(|(x, y)| Point2::new(x, y))
        .collect();

    let mut pose = Pose2::IDENTITY;
    tracker.update_odometry(pose)?;
    tracker.set_path(&path, pose)?;
    let (mut closest, mut widest) = (f64::INFINITY, 0.0f64);
    println!("   t      x      y   yaw°     v      ω  valid  clearance");
    for cycle in 1..=200 {
        tracker.update_odometry(pose)?;
        let seen: Vec<Point2> = bin.iter().map(|p| pose.inverse() * *p).collect();
        let status = tracker.step_with_points(&seen)?;
        let command = status.command();
        pose = pose * command.integrate(config.control_period);
        let gap = clearance(&config.footprint, &pose, &bin);
        (closest, widest) = (closest.min(gap), widest.max(pose.y));
        if cycle % 5 == 0 || !matches!(status, TrackStatus::Drive { .. }) {
            println!(
                "{:4.1} {:6.2} {:6.2} {:6.1} {:5.2} {:6.2} {:6} {:8.2} m",
                f64::from(cycle) * config.control_period,
                pose.x,
                pose.y,
                pose.theta.to_degrees(),
                command.v,
                command.omega,
                tracker.rollouts().valid_count(),
                gap
            );
        }
        match status {
            TrackStatus::Arrived { command } if command.v == 0.0 && command.omega == 0.0 => break,
            TrackStatus::NoValidRollout { .. } => println!("  every rollout collides: braking"),
            _ => {}
        }
    }
    println!("closest approach {closest:.3} m (margin {} m), widest swerve {widest:.2} m left", config.safety_margin);
    Ok(())
}
