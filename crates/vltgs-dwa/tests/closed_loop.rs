//! Closed-loop runs of the tracker on a simulated unicycle.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{World, assert_limits};
use vltgs_core::{Path2, Point2, Pose2};
use vltgs_dwa::{DwaConfig, TrackStatus};
use vltgs_metrics::point_polyline_distance;

fn world_path(start: Pose2, path: &Path2) -> Vec<Point2> {
    path.with_start(Point2::origin()).points().iter().map(|p| start * *p).collect()
}

fn arrived(s: &TrackStatus, _: &Pose2) -> bool {
    matches!(s, TrackStatus::Arrived { command } if command.v == 0.0 && command.omega == 0.0)
}

fn max_cross_track(world: &World, line: &[Point2]) -> f64 {
    world.log.iter().map(|r| point_polyline_distance(&r.pose.translation(), line)).fold(0.0, f64::max)
}

#[test]
fn follows_a_straight_path_to_its_end() {
    let cfg = DwaConfig::husky();
    let start = Pose2::new(1.0, -2.0, 0.3);
    let path = Path2::from_xy(&(1..=40).map(|i| (0.25 * i as f64, 0.0)).collect::<Vec<_>>()).unwrap();
    let line = world_path(start, &path);
    let mut w = World::new(cfg, start, vec![]);
    w.select(&path);
    let steps = w.run_until(400, arrived);
    assert!(steps < 400, "did not arrive");
    let end = *line.last().unwrap();
    assert!((w.pose.translation() - end).norm() <= cfg.goal_tolerance + 0.05, "stopped at {:?}", w.pose);
    let xte = max_cross_track(&w, &line);
    assert!(xte < 0.03, "cross-track error {xte}");
    // 10 m at up to 1 m/s, with the ramps at both ends.
    assert!(steps as f64 * cfg.control_period < 16.0, "took {steps} steps");
    assert_limits(&cfg, &w.commands());
}

#[test]
fn follows_a_curved_path_to_its_end() {
    let cfg = DwaConfig::husky();
    // An S: a quarter circle of radius 4 m to the left, then one to the right.
    let r = 4.0;
    let mut xy = Vec::new();
    for i in 1..=32 {
        let a = FRAC_PI_2 * i as f64 / 32.0;
        xy.push((r * a.sin(), r * (1.0 - a.cos())));
    }
    for i in 1..=32 {
        let a = FRAC_PI_2 * i as f64 / 32.0;
        xy.push((r + r * (1.0 - a.cos()), r + r * a.sin()));
    }
    let path = Path2::from_xy(&xy).unwrap();
    let start = Pose2::IDENTITY;
    let line = world_path(start, &path);
    let mut w = World::new(cfg, start, vec![]);
    w.select(&path);
    let steps = w.run_until(600, arrived);
    assert!(steps < 600, "did not arrive, at {:?}", w.pose);
    assert!((w.pose.translation() - *line.last().unwrap()).norm() <= cfg.goal_tolerance + 0.05);
    let xte = max_cross_track(&w, &line);
    assert!(xte < 0.08, "cross-track error {xte}");
    assert_limits(&cfg, &w.commands());
}

#[test]
fn stops_before_an_obstacle_on_the_path() {
    let cfg = DwaConfig::husky();
    let path = Path2::from_xy(&(1..=40).map(|i| (0.25 * i as f64, 0.0)).collect::<Vec<_>>()).unwrap();
    // A 6 m wall across the path, 5 m ahead, one point every 5 cm.
    let wall: Vec<Point2> = (-60..=60).map(|i| Point2::new(5.0, 0.05 * i as f64)).collect();
    let mut w = World::new(cfg, Pose2::IDENTITY, wall);
    w.select(&path);
    w.run_until(300, |_, _| false);
    let closest = w.log.iter().map(|r| r.clearance).fold(f64::INFINITY, f64::min);
    assert!(closest > cfg.safety_margin, "came within {closest} m of the wall");
    let last = w.log.last().unwrap();
    assert!(last.status.command().v.abs() < 0.02, "still moving: {:?}", last.status);
    let front = w.pose.x + 0.495;
    assert!(front < 5.0 && front > 3.5, "front bumper at {front}");
    assert_limits(&cfg, &w.commands());
}

#[test]
fn swapping_paths_respects_the_acceleration_limits() {
    let cfg = DwaConfig::husky();
    let straight = Path2::from_xy(&(1..=40).map(|i| (0.25 * i as f64, 0.0)).collect::<Vec<_>>()).unwrap();
    let mut w = World::new(cfg, Pose2::IDENTITY, vec![]);
    w.select(&straight);
    w.run_until(40, |_, _| false);
    assert!(w.tracker.last_command().v > 0.9, "not at speed: {:?}", w.tracker.last_command());
    // A new selection, from an image taken 1 s (10 steps) ago: hard left, then back.
    let then = w.log[w.log.len() - 11].pose;
    let left = Path2::from_xy(&[(1.0, 0.0), (2.0, 1.0), (2.0, 4.0), (0.0, 6.0)]).unwrap();
    w.tracker.set_path(&left, then).unwrap();
    let line = world_path(then, &left);
    let steps = w.run_until(400, arrived);
    assert!(steps < 400, "did not arrive at the new path's end, at {:?}", w.pose);
    assert!((w.pose.translation() - *line.last().unwrap()).norm() <= cfg.goal_tolerance + 0.05);
    assert_limits(&cfg, &w.commands());
}

#[test]
fn ground_returns_are_not_obstacles() {
    use vltgs_core::{LidarPoint, PointCloud};
    let cfg = DwaConfig::husky();
    let mut t = vltgs_dwa::PathTracker::new(cfg).unwrap();
    t.set_path_here(&Path2::from_xy(&[(5.0, 0.0)]).unwrap()).unwrap();
    // Flat ground 0.6 m under the sensor all around, and a post 2 m ahead.
    let mut pts: Vec<LidarPoint> = (0..2000)
        .map(|i| {
            let (a, r) = (i as f32 * 0.0314, 0.5 + (i % 40) as f32 * 0.1);
            LidarPoint::xyz(r * a.cos(), r * a.sin(), -0.6)
        })
        .collect();
    let ground_only = PointCloud::new(pts.clone());
    let s = t.step(&ground_only).unwrap();
    assert!(matches!(s, TrackStatus::Drive { .. }), "{s:?}");
    assert_eq!(t.obstacles().stats().kept, 0);
    assert_eq!(t.obstacles().stats().outside_height_band, 2000);
    // 0.02, 0.22, …, 1.42 m above the ground: five inside the 0.15..1.2 m band.
    pts.extend((0..8).map(|i| LidarPoint::xyz(2.0, 0.0, -0.58 + 0.2 * i as f32)));
    t.step(&PointCloud::new(pts)).unwrap();
    assert_eq!(t.obstacles().stats().kept, 5);
}

/// PythonRobotics' `dynamic_window_approach.py` scenario: start (0, 0, π/8), goal (10, 10),
/// their 15 point obstacles against a disc robot of radius 1 m, their limits, 0.1 s steps and
/// 3 s horizon. The "selected path" is the straight line to the goal, which runs through the
/// obstacles: the controller has to leave it and come back.
#[test]
fn python_robotics_scenario_reaches_the_goal_without_collision() {
    let cfg = DwaConfig::python_robotics();
    let ob: Vec<Point2> = [
        (-1.0, -1.0),
        (0.0, 2.0),
        (4.0, 2.0),
        (5.0, 4.0),
        (5.0, 5.0),
        (5.0, 6.0),
        (5.0, 9.0),
        (8.0, 9.0),
        (7.0, 9.0),
        (8.0, 10.0),
        (9.0, 11.0),
        (12.0, 13.0),
        (12.0, 12.0),
        (15.0, 15.0),
        (13.0, 13.0),
    ]
    .iter()
    .map(|&(x, y)| Point2::new(x, y))
    .collect();
    assert_eq!(ob.len(), 15);
    let start = Pose2::new(0.0, 0.0, PI / 8.0);
    let goal = Point2::new(10.0, 10.0);
    let mut w = World::new(cfg, start, ob);
    w.select(&Path2::new(vec![start.inverse() * goal]).unwrap());
    let steps = w.run_until(1500, |_, p| (p.translation() - goal).norm() <= 1.0);
    assert!(steps < 1500, "did not reach the goal; at {:?}", w.pose);
    let closest = w.log.iter().map(|r| r.clearance).fold(f64::INFINITY, f64::min);
    assert!(closest > 0.0, "collided");
    assert_limits(&cfg, &w.commands());
    println!("reached the goal in {:.1} s, closest approach {closest:e} m", steps as f64 * 0.1);
}
