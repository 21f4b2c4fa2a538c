//! A tiny closed-loop simulator shared by the integration tests: a perfect unicycle driven by
//! the tracker's commands, with perfect odometry (odom frame = world frame) and obstacle points
//! seen in the robot frame.

#![allow(dead_code)]

use vltgs_core::{Path2, Point2, Pose2, Twist2};
use vltgs_dwa::{DwaConfig, Footprint, PathTracker, TrackStatus};

/// Exact distance from the footprint at `pose` (world) to the nearest point, metres.
pub fn footprint_distance(fp: &Footprint, pose: &Pose2, points: &[Point2]) -> f64 {
    let robot_from_world = pose.inverse();
    points
        .iter()
        .map(|p| {
            let l = robot_from_world * *p;
            match *fp {
                Footprint::Rectangle { front, rear, half_width } => {
                    let ex = (-rear - l.x).max(l.x - front).max(0.0);
                    let ey = (l.y.abs() - half_width).max(0.0);
                    ex.hypot(ey)
                }
                Footprint::Circle { radius } => (l.coords.norm() - radius).max(0.0),
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// One simulated step's record.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    pub pose: Pose2,
    pub status: TrackStatus,
    /// Footprint-to-obstacle distance at `pose`, metres.
    pub clearance: f64,
}

/// The simulated world.
pub struct World {
    pub config: DwaConfig,
    pub tracker: PathTracker,
    pub pose: Pose2,
    pub obstacles: Vec<Point2>,
    pub log: Vec<Record>,
}

impl World {
    pub fn new(config: DwaConfig, start: Pose2, obstacles: Vec<Point2>) -> Self {
        let mut tracker = PathTracker::new(config).unwrap();
        tracker.update_odometry(start).unwrap();
        Self { config, tracker, pose: start, obstacles, log: Vec::new() }
    }

    /// Gives the tracker `path`, in the current robot frame.
    pub fn select(&mut self, path: &Path2) {
        self.tracker.set_path(path, self.pose).unwrap();
    }

    /// One control period: odometry in, obstacles in, command out, robot moves.
    pub fn step(&mut self) -> TrackStatus {
        self.tracker.update_odometry(self.pose).unwrap();
        let robot_from_world = self.pose.inverse();
        let seen: Vec<Point2> = self.obstacles.iter().map(|p| robot_from_world * *p).collect();
        let status = self.tracker.step_with_points(&seen).unwrap();
        let cmd = status.command();
        self.pose = self.pose * cmd.integrate(self.config.control_period);
        let clearance = footprint_distance(&self.config.footprint, &self.pose, &self.obstacles);
        self.log.push(Record { pose: self.pose, status, clearance });
        status
    }

    /// Steps until `stop` says so or `max_steps` pass; returns the number of steps.
    pub fn run_until(&mut self, max_steps: usize, mut stop: impl FnMut(&TrackStatus, &Pose2) -> bool) -> usize {
        for i in 0..max_steps {
            let s = self.step();
            if stop(&s, &self.pose) {
                return i + 1;
            }
        }
        max_steps
    }

    /// Commands of the log, starting from rest.
    pub fn commands(&self) -> Vec<Twist2> {
        std::iter::once(Twist2::ZERO).chain(self.log.iter().map(|r| r.status.command())).collect()
    }
}

/// Asserts every command is within the velocity limits and one period's acceleration of the
/// previous one.
pub fn assert_limits(config: &DwaConfig, commands: &[Twist2]) {
    let l = config.limits;
    let (dv, dw) = (l.accel * config.control_period + 1e-9, l.alpha * config.control_period + 1e-9);
    for (i, w) in commands.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        assert!(b.v >= l.v_min - 1e-9 && b.v <= l.v_max + 1e-9, "step {i}: v {} out of limits", b.v);
        assert!(b.omega.abs() <= l.omega_max + 1e-9, "step {i}: omega {} out of limits", b.omega);
        assert!((b.v - a.v).abs() <= dv, "step {i}: dv {} > {dv}", b.v - a.v);
        assert!((b.omega - a.omega).abs() <= dw, "step {i}: domega {} > {dw}", b.omega - a.omega);
    }
}
