//! The simulator in closed loop: the robot moves in a vltgs-sim world under the loop's
//! commands; scans are rendered at the LiDAR's 10 Hz and camera images only when a query is
//! prepared (the selector's rate), which keeps a 100 m drive to tens of seconds of CPU.
//!
//! The robot follows each command exactly (a perfect velocity controller) and odometry is the
//! true pose: the world frame (ENU) is the odometry frame.

use std::collections::VecDeque;
use std::sync::Arc;

use image::RgbImage;
use vltgs_core::{Point2, PointCloud, Pose2, Twist2};
use vltgs_sim::{ODOMETRY_HZ, SCANS_PER_FRAME, VELOCITY_HISTORY, World};

use crate::HuskyError;
use crate::perception::SensorFrame;
use crate::robot::{Robot, Sensed};
use crate::watchdog::Arrivals;

/// Something that would need a person to step in, as in the paper's real-robot table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveFailure {
    /// The footprint touched ground that is not geometrically traversable (an obstacle, a
    /// building, a curb's step).
    Collision {
        /// Loop time, seconds.
        at_s: f64,
        /// Where the robot was (world frame).
        position: Point2,
    },
    /// The robot's centre left semantically traversable ground (grass, a flower bed, the road
    /// outside a crossing).
    LeftTraversable {
        /// Loop time, seconds.
        at_s: f64,
        /// Where.
        position: Point2,
    },
    /// Less than 0.2 m of progress in 10 s (once per stop).
    Stuck {
        /// Loop time, seconds.
        at_s: f64,
        /// Where.
        position: Point2,
    },
}

/// The robot in a simulated world.
#[derive(Debug)]
pub struct SimRobot {
    world: World,
    pose: Pose2,
    command: Twist2,
    now_s: f64,
    velocities: VecDeque<Twist2>,
    scans: VecDeque<Arc<PointCloud>>,
    next_sample_s: f64,
    last_scan_s: Option<f64>,
    footprint: (f64, f64),
    goal_radius: f64,
    distance: f64,
    /// Distance driven with the centre off semantically traversable ground, metres.
    off_distance: f64,
    /// `distance` at the last check.
    checked_distance: f64,
    failures: Vec<DriveFailure>,
    in_collision: bool,
    off_ground: bool,
    stuck: bool,
    progress_mark: (f64, Point2),
    arrived_at: Option<f64>,
    trace: Vec<Point2>,
    /// The route an operator puts the robot back on after each failure (protocol b), if any.
    operator_route: Option<Vec<Point2>>,
    interventions: Vec<Intervention>,
    relocated: bool,
}

/// An operator's intervention (the paper's real-robot protocol): after a failure the robot is
/// put back on the reference route, [`INTERVENTION_AHEAD_M`] past the point nearest to where it
/// failed (or, where the footprint would touch an obstacle or the centre be off traversable
/// ground there, at the first place up to [`INTERVENTION_SEARCH_M`] farther on where it stands
/// clear), facing along the route, and the drive goes on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intervention {
    /// Loop time, seconds.
    pub at_s: f64,
    /// The failure it answered.
    pub failure: DriveFailure,
    /// Where the robot was put (world frame).
    pub to: Pose2,
}

/// How far past the nearest route point the operator puts the robot, metres: on the spot
/// itself the same obstacle or edge would often fail it again at once.
pub const INTERVENTION_AHEAD_M: f64 = 1.0;
/// How much farther along the route the operator looks for a place where the robot stands
/// clear, metres, in steps of [`INTERVENTION_STEP_M`].
pub const INTERVENTION_SEARCH_M: f64 = 5.0;
/// See [`INTERVENTION_SEARCH_M`].
pub const INTERVENTION_STEP_M: f64 = 0.25;

/// The pose `s` metres along `route` (world frame), facing along it; `None` for a route without
/// length.
fn pose_along(route: &[Point2], s: f64) -> Option<Pose2> {
    let mut walked = 0.0;
    for w in route.windows(2) {
        let ab = w[1] - w[0];
        let len = ab.norm();
        if len > 1e-12 && walked + len >= s - 1e-9 {
            let p = w[0] + ab * ((s - walked) / len).clamp(0.0, 1.0);
            return Some(Pose2::new(p.x, p.y, ab.y.atan2(ab.x)));
        }
        walked += len;
    }
    // Past the end: the last segment with a length, at its end.
    route.windows(2).rev().find(|w| (w[1] - w[0]).norm() > 1e-12).map(|w| {
        let ab = w[1] - w[0];
        Pose2::new(w[1].x, w[1].y, ab.y.atan2(ab.x))
    })
}

impl SimRobot {
    /// The robot at the world's start pose, arriving with the world's approach velocities; a
    /// run ends within `goal_radius` metres of the goal. `footprint` is `[length, width]`.
    pub fn new(world: World, footprint: [f64; 2], goal_radius: f64) -> Self {
        let velocities: VecDeque<Twist2> = world.approach_velocities().into_iter().collect();
        let pose = world.start_pose();
        SimRobot {
            command: velocities.back().copied().unwrap_or(Twist2::ZERO),
            pose,
            world,
            now_s: 0.0,
            velocities,
            scans: VecDeque::new(),
            next_sample_s: 0.0,
            last_scan_s: None,
            footprint: (footprint[0], footprint[1]),
            goal_radius,
            distance: 0.0,
            off_distance: 0.0,
            checked_distance: 0.0,
            failures: Vec::new(),
            in_collision: false,
            off_ground: false,
            stuck: false,
            progress_mark: (0.0, pose.translation()),
            arrived_at: None,
            trace: vec![pose.translation()],
            operator_route: None,
            interventions: Vec::new(),
            relocated: false,
        }
    }

    /// With an operator: after each failure the robot is put back on `route` (world frame, the
    /// reference route from start to goal) and the drive goes on ([`Intervention`]).
    pub fn with_operator(mut self, route: Vec<Point2>) -> Self {
        self.operator_route = (route.len() >= 2).then_some(route);
        self
    }

    /// The operator's interventions so far.
    pub fn interventions(&self) -> &[Intervention] {
        &self.interventions
    }

    fn intervene(&mut self, failure: DriveFailure) {
        let Some(route) = &self.operator_route else { return };
        let here = self.pose.translation();
        let mut walked = 0.0;
        let (mut best_s, mut best_d) = (0.0, f64::INFINITY);
        for w in route.windows(2) {
            let ab = w[1] - w[0];
            let len = ab.norm();
            let t = if len > 1e-12 { ((here - w[0]).dot(&ab) / (len * len)).clamp(0.0, 1.0) } else { 0.0 };
            let d = (w[0] + ab * t - here).norm();
            if d < best_d {
                (best_s, best_d) = (walked + t * len, d);
            }
            walked += len;
        }
        // The first place from INTERVENTION_AHEAD_M on where the robot stands clear, as a person
        // would put it down: the route may pass a wall or a bed's edge closer than the
        // footprint's half-width, and a robot put down touching it fails again at once.
        let steps = (INTERVENTION_SEARCH_M / INTERVENTION_STEP_M).round() as usize;
        let along =
            |k: usize| pose_along(route, (best_s + INTERVENTION_AHEAD_M + k as f64 * INTERVENTION_STEP_M).min(walked));
        let first = along(0).unwrap_or(self.pose);
        let to = (0..=steps).filter_map(along).find(|&pose| self.stands_clear(pose)).unwrap_or(first);
        self.interventions.push(Intervention { at_s: self.now_s, failure, to });
        self.pose = to;
        self.command = Twist2::ZERO;
        // What the sensors held describes the place before: start afresh, standing still.
        self.scans.clear();
        self.velocities.iter_mut().for_each(|v| *v = Twist2::ZERO);
        // Where no clear place was found, what the operator put it down on is no new failure.
        self.in_collision = self.touches(to);
        self.off_ground = !self.world.is_traversable(&to.translation());
        self.stuck = false;
        self.progress_mark = (self.now_s, to.translation());
        self.relocated = true;
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The pose now, world frame.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// The command being followed.
    pub fn command_now(&self) -> Twist2 {
        self.command
    }

    /// Distance driven, metres.
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// Distance driven with the centre off semantically traversable ground (grass, road
    /// outside a crossing, a flower bed), metres, checked once per LiDAR period: a departure
    /// counts once however long it lasts, this says how long it was.
    pub fn off_distance(&self) -> f64 {
        self.off_distance
    }

    /// The failures so far.
    pub fn failures(&self) -> &[DriveFailure] {
        &self.failures
    }

    /// When the robot reached the goal, loop seconds.
    pub fn arrived_at(&self) -> Option<f64> {
        self.arrived_at
    }

    /// The positions driven through (world frame), one per LiDAR period.
    pub fn trace(&self) -> &[Point2] {
        &self.trace
    }

    fn footprint_points(&self, pose: Pose2) -> impl Iterator<Item = Point2> + '_ {
        let (l, w) = (self.footprint.0 / 2.0, self.footprint.1 / 2.0);
        (0..5).flat_map(move |i| (0..3).map(move |j| (i, j))).map(move |(i, j)| {
            let x = -l + 2.0 * l * i as f64 / 4.0;
            let y = -w + 2.0 * w * j as f64 / 2.0;
            pose.transform_point(&Point2::new(x, y))
        })
    }

    /// Whether the footprint at `pose` touches ground that is not geometrically traversable.
    fn touches(&self, pose: Pose2) -> bool {
        self.footprint_points(pose).any(|p| !self.world.is_geometrically_traversable(&p))
    }

    /// Whether the robot at `pose` fails nothing: footprint clear, centre on traversable ground.
    fn stands_clear(&self, pose: Pose2) -> bool {
        !self.touches(pose) && self.world.is_traversable(&pose.translation())
    }

    fn check(&mut self) {
        let before = self.failures.len();
        self.check_failures();
        if self.failures.len() > before && self.arrived_at.is_none() {
            let failure = self.failures[before];
            self.intervene(failure);
        }
    }

    fn check_failures(&mut self) {
        let here = self.pose.translation();
        let hit = self.touches(self.pose);
        if hit && !self.in_collision {
            self.failures.push(DriveFailure::Collision { at_s: self.now_s, position: here });
        }
        self.in_collision = hit;
        let off = !self.world.is_traversable(&here);
        // The stretch since the last check counts where it ends (10 cm at the top speed).
        if off {
            self.off_distance += self.distance - self.checked_distance;
        }
        self.checked_distance = self.distance;
        if off && !self.off_ground {
            self.failures.push(DriveFailure::LeftTraversable { at_s: self.now_s, position: here });
        }
        self.off_ground = off;
        // One stuck episode per stop: it ends when the robot makes progress again.
        if (here - self.progress_mark.1).norm() >= 0.2 {
            self.progress_mark = (self.now_s, here);
            self.stuck = false;
        } else if !self.stuck && self.now_s - self.progress_mark.0 > 10.0 {
            self.failures.push(DriveFailure::Stuck { at_s: self.now_s, position: here });
            self.stuck = true;
        }
        if self.arrived_at.is_none() && (here - self.world.goal()).norm() <= self.goal_radius {
            self.arrived_at = Some(self.now_s);
        }
    }
}

impl Robot for SimRobot {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        // Integrate the held command in steps of at most 10 ms.
        while self.now_s + 1e-9 < now_s {
            let dt = (now_s - self.now_s).min(0.01);
            let before = self.pose.translation();
            self.pose = self.pose.compose(&self.command.integrate(dt));
            self.distance += (self.pose.translation() - before).norm();
            self.now_s += dt;
        }
        self.now_s = now_s;
        let mut frame = None;
        if now_s + 1e-9 >= self.next_sample_s {
            self.next_sample_s += 1.0 / ODOMETRY_HZ;
            self.velocities.push_back(self.command);
            while self.velocities.len() > VELOCITY_HISTORY {
                self.velocities.pop_front();
            }
            let scan = self.world.scan(&self.pose, &self.command, now_s);
            self.last_scan_s = Some(now_s);
            self.scans.push_back(Arc::new(scan.cloud));
            while self.scans.len() > SCANS_PER_FRAME {
                self.scans.pop_front();
            }
            self.trace.push(self.pose.translation());
            self.check();
            if self.scans.len() == SCANS_PER_FRAME {
                frame = Some(SensorFrame {
                    stamp_s: now_s,
                    scans: self.scans.iter().cloned().collect(),
                    velocities: self.velocities.iter().copied().collect(),
                    odom_from_robot: self.pose,
                    image: None,
                    // Rendered on demand, when a query is prepared for this frame.
                    image_stamp_s: Some(now_s),
                    fix: Some(self.world.fix_of(&self.pose.translation())),
                });
            }
        }
        Ok(Sensed {
            odom_from_robot: self.pose,
            scan: self.scans.back().cloned(),
            frame,
            finished: self.arrived_at.is_some(),
            // Odometry and the camera are made on demand; scans and fixes at 10 Hz.
            arrivals: Arrivals {
                odometry_s: Some(now_s),
                lidar_s: self.last_scan_s,
                camera_s: Some(now_s),
                gps_s: self.last_scan_s,
            },
            dropped: Vec::new(),
            stop_requested: false,
            relocated: std::mem::take(&mut self.relocated),
        })
    }

    fn command(&mut self, _now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        self.command = command;
        Ok(())
    }

    fn camera_image(&mut self) -> Result<Option<Arc<RgbImage>>, HuskyError> {
        Ok(Some(Arc::new(self.world.render(&self.pose))))
    }
}

#[cfg(test)]
mod tests {
    use vltgs_sim::{ScenarioKind, WorldConfig};

    use super::*;

    #[test]
    fn the_pose_along_a_route_faces_along_it_and_stops_at_its_end() {
        let route = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 3.0)];
        let p = pose_along(&route, 3.0).unwrap();
        assert!((p.translation() - Point2::new(2.0, 1.0)).norm() < 1e-12);
        assert!((p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let end = pose_along(&route, 99.0).unwrap();
        assert!((end.translation() - Point2::new(2.0, 3.0)).norm() < 1e-12);
        assert!(pose_along(&[Point2::new(1.0, 1.0), Point2::new(1.0, 1.0)], 0.5).is_none());
    }

    #[test]
    fn the_operator_puts_the_robot_down_where_it_stands_clear() {
        let world = vltgs_sim::generate(ScenarioKind::Corner, 1, &WorldConfig::default()).unwrap();
        let start = world.start_pose().translation();
        let mut robot = SimRobot::new(world, [0.99, 0.67], 1.0);
        // A straight route, along +x, from a place where the robot touches something 1 m on
        // (where the operator used to put it down) to one where it stands clear within the
        // search: found by scanning the world.
        let touching_ahead = |b: Point2| robot.touches(Pose2::new(b.x + INTERVENTION_AHEAD_M, b.y, 0.0));
        let clear_within = |b: Point2| {
            (1..=(INTERVENTION_SEARCH_M / INTERVENTION_STEP_M) as usize).any(|k| {
                robot.stands_clear(Pose2::new(b.x + INTERVENTION_AHEAD_M + k as f64 * INTERVENTION_STEP_M, b.y, 0.0))
            })
        };
        let b = (-80..80)
            .flat_map(|i| (-80..80).map(move |j| start + vltgs_core::Vector2::new(0.5 * i as f64, 0.5 * j as f64)))
            .find(|&b| touching_ahead(b) && clear_within(b))
            .expect("a place with an obstacle just ahead and clear ground behind it");
        let route = vec![b, b + vltgs_core::Vector2::new(20.0, 0.0)];
        robot = robot.with_operator(route);
        robot.pose = Pose2::new(b.x, b.y, 0.0);
        robot.intervene(DriveFailure::Collision { at_s: 0.0, position: b });
        let to = robot.interventions()[0].to;
        assert_eq!(robot.pose(), to);
        assert!(robot.stands_clear(to), "put down at {to:?}");
        assert!(to.x > b.x + INTERVENTION_AHEAD_M && to.x <= b.x + INTERVENTION_AHEAD_M + INTERVENTION_SEARCH_M + 1e-9);
        assert!((to.y - b.y).abs() < 1e-12 && to.theta.abs() < 1e-12);
        assert!(!robot.in_collision && !robot.off_ground);
    }
}
