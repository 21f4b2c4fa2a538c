//! Tracking a selected path across control cycles while the robot moves.

use vltgs_core::{Path2, Point2, PointCloud, Pose2, Twist2};

use crate::{Decision, DwaConfig, DwaError, DwaPlanner, DynamicWindow, LocalPath, ObstacleField, RolloutSet};

/// What the tracker wants driven this cycle. Every variant carries a command within the
/// velocity and acceleration limits, so the caller can always send [`TrackStatus::command`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackStatus {
    /// Following the path: drive `command`, from rollout `best` of [`PathTracker::rollouts`].
    Drive {
        /// The command.
        command: Twist2,
        /// Index of the chosen rollout.
        best: usize,
    },
    /// Every rollout collides: stop. `command` brakes as hard as the limits allow.
    NoValidRollout {
        /// The braking command.
        command: Twist2,
    },
    /// The path's end is within the goal tolerance (or behind the robot): braking to a stop.
    Arrived {
        /// The braking command (zero once stopped).
        command: Twist2,
    },
    /// No path to track: braking to a stop.
    Idle {
        /// The braking command (zero once stopped).
        command: Twist2,
    },
    /// Told to stop by the caller ([`PathTracker::halt`]: a stale or faulted input): braking
    /// as hard as the limits allow; the path is kept for when the fault clears.
    Halted {
        /// The braking command (zero once stopped).
        command: Twist2,
    },
}

impl TrackStatus {
    /// The command to send.
    pub fn command(&self) -> Twist2 {
        match *self {
            TrackStatus::Drive { command, .. }
            | TrackStatus::NoValidRollout { command }
            | TrackStatus::Arrived { command }
            | TrackStatus::Idle { command }
            | TrackStatus::Halted { command } => command,
        }
    }
}

/// The tracked path, kept in the odometry frame so that it stays put while the robot moves.
#[derive(Debug, Clone)]
struct OdomPath {
    /// First point: where the robot stood when the path was selected.
    points: Vec<Point2>,
    s: Vec<f64>,
    /// Segment (`points[seg]..points[seg + 1]`) holding the robot's projection.
    seg: usize,
    /// Arc length of the projection, metres; never decreases.
    progress: f64,
}

impl OdomPath {
    fn total(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    fn point_at_progress(&self) -> Point2 {
        let i = self.seg;
        if i + 1 >= self.points.len() {
            return self.points[i];
        }
        let len = self.s[i + 1] - self.s[i];
        let t = if len > 0.0 { ((self.progress - self.s[i]) / len).clamp(0.0, 1.0) } else { 1.0 };
        self.points[i] + (self.points[i + 1] - self.points[i]) * t
    }

    /// Moves the projection forward to the nearest point within `ahead` metres of arc.
    fn advance(&mut self, here: Point2, ahead: f64) {
        let mut best = (f64::INFINITY, self.seg, self.progress);
        for i in self.seg..self.points.len().saturating_sub(1) {
            if self.s[i] > self.progress + ahead {
                break;
            }
            let (a, b) = (self.points[i], self.points[i + 1]);
            let ab = b - a;
            let len2 = ab.norm_squared();
            let t = if len2 > 0.0 { ((here - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let s = (self.s[i] + t * (self.s[i + 1] - self.s[i])).max(self.progress);
            let d = (here - (a + ab * t)).norm();
            if d < best.0 - 1e-12 {
                best = (d, i, s);
            }
        }
        if best.2 >= self.progress {
            (self.seg, self.progress) = (best.1, best.2);
        }
    }
}

/// Tracks one selected path at a time with a [`DwaPlanner`].
///
/// A path is given in the robot frame of the moment it was selected, together with the
/// odometry pose (`odom_from_robot`) of that moment; the tracker keeps it in the odometry frame
/// and re-expresses it in the current robot frame every cycle. Commands are planned from the
/// last command sent, so swapping in a new path (or losing one) never asks for more than the
/// acceleration limits allow.
#[derive(Debug)]
pub struct PathTracker {
    config: DwaConfig,
    planner: DwaPlanner,
    field: ObstacleField,
    odom_from_robot: Option<Pose2>,
    path: Option<OdomPath>,
    last_command: Twist2,
    local: LocalPath,
}

impl PathTracker {
    /// A tracker with the built-in critics.
    pub fn new(config: DwaConfig) -> Result<Self, DwaError> {
        Self::with_planner(DwaPlanner::new(config)?)
    }

    /// A tracker around a planner you built (e.g. with your own critics).
    pub fn with_planner(planner: DwaPlanner) -> Result<Self, DwaError> {
        let config = *planner.config();
        Ok(Self {
            field: ObstacleField::for_config(&config)?,
            config,
            planner,
            odom_from_robot: None,
            path: None,
            last_command: Twist2::ZERO,
            local: LocalPath::default(),
        })
    }

    /// The planner (to change weights).
    pub fn planner_mut(&mut self) -> &mut DwaPlanner {
        &mut self.planner
    }

    /// Records the robot's current odometry pose (`odom_from_robot`: x, y in metres, yaw in
    /// radians).
    pub fn update_odometry(&mut self, odom_from_robot: Pose2) -> Result<(), DwaError> {
        if !odom_from_robot.is_finite() {
            return Err(DwaError::NonFinite { what: "odometry pose" });
        }
        self.odom_from_robot = Some(odom_from_robot);
        Ok(())
    }

    /// Starts tracking `path`, given in the robot frame of the moment it was selected, when the
    /// odometry read `odom_from_robot_at_selection`. Waypoints exclude that moment's origin,
    /// which becomes the path's start. Replaces any previous path; the velocity carries over.
    pub fn set_path(&mut self, path: &Path2, odom_from_robot_at_selection: Pose2) -> Result<(), DwaError> {
        if path.is_empty() {
            return Err(DwaError::EmptyPath);
        }
        if !odom_from_robot_at_selection.is_finite() {
            return Err(DwaError::NonFinite { what: "odometry pose at selection" });
        }
        let t = odom_from_robot_at_selection;
        let mut points = Vec::with_capacity(path.len() + 1);
        points.push(t.translation());
        points.extend(path.points().iter().map(|p| t * *p));
        let mut s = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                acc += (p - points[i - 1]).norm();
            }
            s.push(acc);
        }
        self.odom_from_robot.get_or_insert(t);
        self.path = Some(OdomPath { points, s, seg: 0, progress: 0.0 });
        Ok(())
    }

    /// Starts tracking `path` given in the current robot frame.
    pub fn set_path_here(&mut self, path: &Path2) -> Result<(), DwaError> {
        let here = self.odom_from_robot.unwrap_or(Pose2::IDENTITY);
        self.set_path(path, here)
    }

    /// Stops tracking; later cycles brake to a stop.
    pub fn clear_path(&mut self) {
        self.path = None;
    }

    /// Overrides the velocity the next cycle plans from (e.g. the measured velocity after the
    /// robot was stopped by someone else).
    pub fn set_velocity(&mut self, velocity: Twist2) -> Result<(), DwaError> {
        if !velocity.is_finite() {
            return Err(DwaError::NonFinite { what: "velocity" });
        }
        self.last_command = velocity;
        Ok(())
    }

    /// The last command returned.
    pub fn last_command(&self) -> Twist2 {
        self.last_command
    }

    /// Arc length still to go from the robot's projection to the path's end, metres.
    pub fn remaining(&self) -> Option<f64> {
        self.path.as_ref().map(|p| p.total() - p.progress)
    }

    /// The path part planned against in the last cycle, current robot frame.
    pub fn local_path(&self) -> &LocalPath {
        &self.local
    }

    /// The rollouts of the last planning cycle (current robot frame at that cycle).
    pub fn rollouts(&self) -> &RolloutSet {
        self.planner.rollouts()
    }

    /// The obstacles of the last cycle.
    pub fn obstacles(&self) -> &ObstacleField {
        &self.field
    }

    /// One control cycle against a LiDAR scan in the sensor frame (filtered and placed by
    /// `config.lidar`).
    pub fn step(&mut self, cloud: &PointCloud) -> Result<TrackStatus, DwaError> {
        self.field.rebuild_from_cloud(cloud, &self.config.lidar, &self.config.footprint);
        self.cycle()
    }

    /// One control cycle against obstacle points already in the current robot frame (metres).
    pub fn step_with_points(&mut self, obstacles: &[Point2]) -> Result<TrackStatus, DwaError> {
        self.field.rebuild_from_points(obstacles);
        self.cycle()
    }

    /// One control cycle that only brakes: the command nearest to standing still inside the
    /// dynamic window of the last command, with neither odometry nor a scan. For a caller that
    /// no longer trusts its inputs; the path is kept.
    pub fn halt(&mut self) -> Result<TrackStatus, DwaError> {
        let cfg = self.config;
        let window = DynamicWindow::new(self.last_command, &cfg.limits, cfg.control_period, None)?;
        self.last_command = window.brake();
        Ok(TrackStatus::Halted { command: self.last_command })
    }

    fn cycle(&mut self) -> Result<TrackStatus, DwaError> {
        let cfg = self.config;
        let window = DynamicWindow::new(self.last_command, &cfg.limits, cfg.control_period, None)?;
        let Some(path) = self.path.as_mut() else {
            self.last_command = window.brake();
            return Ok(TrackStatus::Idle { command: self.last_command });
        };
        let odom_from_robot = self.odom_from_robot.unwrap_or(Pose2::IDENTITY);
        let robot_from_odom = odom_from_robot.inverse();
        let horizon_len = cfg.lookahead + cfg.reach() + 1.0;
        path.advance(odom_from_robot.translation(), horizon_len);
        let remaining = path.total() - path.progress;
        let end = robot_from_odom * *path.points.last().unwrap_or(&Point2::origin());
        if end.coords.norm() <= cfg.goal_tolerance || (remaining <= 1e-9 && end.x <= 0.0) {
            self.last_command = window.brake();
            return Ok(TrackStatus::Arrived { command: self.last_command });
        }
        let start = path.point_at_progress();
        let cut = path.progress + horizon_len;
        let mut tail = path.points[path.seg + 1..].iter().zip(&path.s[path.seg + 1..]);
        let mut ahead = Vec::new();
        for (p, &s) in tail.by_ref() {
            ahead.push(robot_from_odom * *p);
            if s > cut {
                break;
            }
        }
        self.local.rebuild(std::iter::once(robot_from_odom * start).chain(ahead), Some(remaining))?;
        let speed_limit = (2.0 * cfg.approach_decel * remaining.max(end.coords.norm())).sqrt();
        let status = match self.planner.plan(self.last_command, &self.local, &self.field, Some(speed_limit))? {
            Decision::Drive { command, best, .. } => TrackStatus::Drive { command, best },
            Decision::NoValidRollout { brake } => TrackStatus::NoValidRollout { command: brake },
        };
        self.last_command = status.command();
        Ok(status)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_is_kept_in_the_odometry_frame() {
        let mut t = PathTracker::new(DwaConfig::husky()).unwrap();
        t.update_odometry(Pose2::new(5.0, 0.0, 0.0)).unwrap();
        // Selected when the robot stood at (3, 0) facing +y: 2 m "ahead" is (3, 2) in odom.
        t.set_path(&Path2::from_xy(&[(2.0, 0.0)]).unwrap(), Pose2::new(3.0, 0.0, std::f64::consts::FRAC_PI_2)).unwrap();
        let s = t.step_with_points(&[]).unwrap();
        assert!(matches!(s, TrackStatus::Drive { .. }), "{s:?}");
        let local = t.local_path();
        // Robot at (5, 0) facing +x: the path end (3, 2) is 2 m behind and 2 m to the left.
        assert!((local.end() - Point2::new(-2.0, 2.0)).norm() < 1e-9, "{:?}", local.end());
        assert!((local.points()[0] - Point2::new(-2.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn no_path_brakes_to_idle_and_bad_input_is_an_error() {
        let mut t = PathTracker::new(DwaConfig::husky()).unwrap();
        t.set_velocity(Twist2::new(0.6, 0.5)).unwrap();
        let s = t.step_with_points(&[]).unwrap();
        let TrackStatus::Idle { command } = s else { panic!("{s:?}") };
        assert!((command.v - 0.35).abs() < 1e-12 && (command.omega - 0.18).abs() < 1e-12, "{command:?}");
        assert!(t.set_path(&Path2::empty(), Pose2::IDENTITY).is_err());
        assert!(t.update_odometry(Pose2 { x: f64::NAN, y: 0.0, theta: 0.0 }).is_err());
        assert!(t.set_velocity(Twist2::new(f64::INFINITY, 0.0)).is_err());
        assert_eq!(t.remaining(), None);
    }

    #[test]
    fn halt_brakes_at_the_limits_and_keeps_the_path() {
        let mut t = PathTracker::new(DwaConfig::husky()).unwrap();
        t.set_path_here(&Path2::from_xy(&[(5.0, 0.0)]).unwrap()).unwrap();
        t.set_velocity(Twist2::new(0.6, 0.5)).unwrap();
        let mut speeds = Vec::new();
        for _ in 0..40 {
            let s = t.halt().unwrap();
            let TrackStatus::Halted { command } = s else { panic!("{s:?}") };
            speeds.push(command);
        }
        // The same first step as braking without a path: the limits, one period.
        assert!((speeds[0].v - 0.35).abs() < 1e-12 && (speeds[0].omega - 0.18).abs() < 1e-12, "{:?}", speeds[0]);
        assert!(speeds.windows(2).all(|w| w[1].v <= w[0].v && w[1].omega <= w[0].omega));
        assert_eq!(*speeds.last().unwrap(), Twist2::ZERO);
        assert!(t.remaining().is_some(), "the path is kept");
        assert!(matches!(t.step_with_points(&[]).unwrap(), TrackStatus::Drive { .. }));
    }
}
