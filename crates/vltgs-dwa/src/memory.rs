//! Obstacles remembered near the robot, where a LiDAR on top no longer sees them.
//!
//! A VLP-16 0.7 m up sees the ground no nearer than about 2.6 m (its lowest beam is 15° down),
//! and a 0.15 m curb's edge no nearer than about 2 m: a low obstacle the robot drives towards
//! vanishes from the newest scan just before the footprint reaches it, and the DWA then drives
//! over it. The memory keeps the obstacle points of recent scans in the odometry frame, one per
//! cell, and gives back those near the robot to be added to the newest scan's.

use std::collections::HashMap;

use vltgs_core::{Point2, Pose2};

/// Obstacle points of recent scans, odometry frame, at most one per `cell_m` cell, each with
/// the loop time it was last seen.
#[derive(Debug, Clone)]
pub struct ObstacleMemory {
    keep_s: f64,
    radius_m: f64,
    cell_m: f64,
    cells: HashMap<(i64, i64), (Point2, f64)>,
    last_prune_s: f64,
}

impl ObstacleMemory {
    /// Points are kept `keep_s` seconds and given back within `radius_m` of the robot, one per
    /// `cell_m` cell. Non-positive or non-finite values are replaced by 3 s, 3 m and 0.1 m.
    pub fn new(keep_s: f64, radius_m: f64, cell_m: f64) -> Self {
        let pos = |v: f64, d: f64| if v.is_finite() && v > 0.0 { v } else { d };
        ObstacleMemory {
            keep_s: pos(keep_s, 3.0),
            radius_m: pos(radius_m, 3.0),
            cell_m: pos(cell_m, 0.1),
            cells: HashMap::new(),
            last_prune_s: f64::NEG_INFINITY,
        }
    }

    /// Remembers `points` (robot frame at `odom_from_robot`, metres) seen at `now_s`. Only
    /// points within twice the recall radius are kept: farther ones the scan still sees.
    pub fn insert(&mut self, now_s: f64, odom_from_robot: Pose2, points: &[Point2]) {
        let keep = 2.0 * self.radius_m;
        for p in points {
            if !(p.x.is_finite() && p.y.is_finite()) || p.coords.norm() > keep {
                continue;
            }
            let q = odom_from_robot * *p;
            let key = ((q.x / self.cell_m).floor() as i64, (q.y / self.cell_m).floor() as i64);
            self.cells.insert(key, (q, now_s));
        }
        if now_s - self.last_prune_s >= 0.5 {
            let oldest = now_s - self.keep_s;
            self.cells.retain(|_, (_, t)| *t >= oldest);
            self.last_prune_s = now_s;
        }
    }

    /// The remembered points within the recall radius of the robot at `odom_from_robot`, seen
    /// no longer than `keep_s` before `now_s`, robot frame.
    pub fn near(&self, now_s: f64, odom_from_robot: Pose2) -> Vec<Point2> {
        let robot_from_odom = odom_from_robot.inverse();
        let oldest = now_s - self.keep_s;
        self.cells
            .values()
            .filter(|(_, t)| *t >= oldest)
            .map(|(q, _)| robot_from_odom * *q)
            .filter(|p| p.coords.norm() <= self.radius_m)
            .collect()
    }

    /// Forgets everything (after the robot was moved elsewhere).
    pub fn clear(&mut self) {
        self.cells.clear();
    }

    /// Cells held.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_seen_ahead_stays_put_in_the_odometry_frame_and_expires() {
        let mut m = ObstacleMemory::new(3.0, 3.0, 0.1);
        m.insert(0.0, Pose2::IDENTITY, &[Point2::new(4.0, 0.5), Point2::new(40.0, 0.0)]);
        assert_eq!(m.len(), 1, "far points are not remembered");
        // 2 m on, the point is 2 m ahead; 1.5 m to the side when the robot faces +y.
        let near = m.near(1.0, Pose2::new(2.0, 0.0, 0.0));
        assert_eq!(near.len(), 1);
        assert!((near[0] - Point2::new(2.0, 0.5)).norm() < 1e-9);
        assert!(m.near(1.0, Pose2::IDENTITY).is_empty(), "4 m away: beyond the recall radius");
        assert!(m.near(3.5, Pose2::new(2.0, 0.0, 0.0)).is_empty(), "expired");
        m.insert(4.0, Pose2::IDENTITY, &[]);
        assert!(m.is_empty(), "pruned");
        m.insert(5.0, Pose2::IDENTITY, &[Point2::new(1.0, 0.0), Point2::new(1.01, 0.0), Point2::new(f64::NAN, 0.0)]);
        assert_eq!(m.len(), 1, "one per cell, NaN dropped");
        m.clear();
        assert!(m.is_empty());
    }
}
