//! Recovery when progress stalls (stuck at an obstacle, boxed in, to and fro): back up when the
//! way back is clear, turn in place towards the goal, then plan afresh without the path and
//! the pick that led there (nav2's behaviour server does the same with spin, back up, wait).

use serde::Serialize;
use vltgs_core::{Pose2, Twist2};

use super::Controller;

/// A recovery behaviour's phase, as the tick records and the decision log name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RecoveryPhase {
    /// Backing up.
    BackUp,
    /// Turning in place towards the goal.
    Spin,
    /// Turning in place to bring the goal into the camera's view (`[planner] look_s`), not a
    /// recovery: the goal lay outside the view.
    Look,
}

impl RecoveryPhase {
    /// The name in logs.
    pub fn name(self) -> &'static str {
        match self {
            RecoveryPhase::BackUp => "back up",
            RecoveryPhase::Spin => "spin towards the goal",
            RecoveryPhase::Look => "turn to look towards the goal",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Recovery {
    pub(super) phase: RecoveryPhase,
    until_s: f64,
    /// A spin that runs its whole time instead of ending once the goal is ahead: the robot is
    /// stuck where the last recovery started, facing the goal already.
    full: bool,
}

/// Backing-up speed, m/s.
const BACKUP_SPEED: f64 = 0.25;
/// Turning rate in place, rad/s.
const SPIN_RATE: f64 = 0.6;
/// The spin ends once the goal is within this bearing, radians.
const SPIN_DONE_RAD: f64 = 0.3;
/// A look (`[planner] look_s`) starts at most this often, seconds: a route that runs round a
/// building keeps its goal out of view for long stretches.
const LOOK_EVERY_S: f64 = 15.0;
/// Coming this much nearer to the goal counts as progress for `[planner] look_after_s`, metres.
const LOOK_PROGRESS_M: f64 = 1.0;
/// A recovery that starts within this distance of where the last one started is a repeat,
/// metres: the first did not get the robot free.
const REPEAT_RADIUS_M: f64 = 0.5;
/// The clearance behind the robot a first back-up needs, metres; a repeat backs up with
/// [`REPEAT_REAR_CLEARANCE_M`] (wedged at a kerb with something behind, the cautious check
/// kept the robot where it was for the rest of the drive: 24 December, docs/BENCHMARK.md).
const REAR_CLEARANCE_M: f64 = 0.3;
/// The clearance behind the robot a repeated recovery's back-up needs, metres.
const REPEAT_REAR_CLEARANCE_M: f64 = 0.05;

impl Controller {
    /// The recovery's command this cycle, if one runs (or starts now). Watches the motion:
    /// less than `stall_m` in `stall_s` with a goal more than 1.5 m away starts one.
    pub(super) fn recover(&mut self, now_s: f64, odom_from_robot: Pose2) -> Option<Twist2> {
        let p = self.planner;
        if p.stall_s <= 0.0 {
            return None;
        }
        let here = odom_from_robot.translation();
        let goal = self.goal_odom.map(|g| odom_from_robot.inverse() * g);
        if let Some(r) = self.recovery {
            let turn = goal.map_or(0.0, |g| g.y.atan2(g.x));
            let turning = matches!(r.phase, RecoveryPhase::Spin | RecoveryPhase::Look);
            let done = now_s >= r.until_s || (turning && !r.full && turn.abs() < SPIN_DONE_RAD);
            if !done {
                return Some(match r.phase {
                    RecoveryPhase::BackUp => Twist2::new(-BACKUP_SPEED, 0.0),
                    RecoveryPhase::Spin | RecoveryPhase::Look => Twist2::new(0.0, SPIN_RATE.copysign(turn)),
                });
            }
            if r.phase == RecoveryPhase::BackUp && p.spin_s > 0.0 {
                self.recovery = Some(Recovery { phase: RecoveryPhase::Spin, until_s: now_s + p.spin_s, full: false });
                return self.recover(now_s, odom_from_robot);
            }
            // Done: plan afresh, without the path and the pick that led into the stall (a
            // look keeps the pick: nothing went wrong with it).
            self.recovery = None;
            self.current = None;
            if r.phase != RecoveryPhase::Look {
                self.advice = None;
            }
            self.stall_mark = Some((now_s, here));
            return None;
        }
        let (since, at) = *self.stall_mark.get_or_insert((now_s, here));
        if (here - at).norm() >= p.stall_m {
            self.stall_mark = Some((now_s, here));
            return None;
        }
        let far = goal.is_some_and(|g| g.coords.norm() > 1.5);
        if now_s - since < p.stall_s || !far || (self.current.is_none() && self.advice.is_none()) {
            return None;
        }
        self.recoveries += 1;
        self.tracker.clear_path();
        // A repeat where the last one started: back up with less room behind, else turn for the
        // whole spin (a spin towards a goal already ahead ends at once and changes nothing).
        let repeat = self.last_recovery_at.is_some_and(|q| (here - q).norm() < REPEAT_RADIUS_M);
        self.last_recovery_at = Some(here);
        let rear = if repeat { REPEAT_REAR_CLEARANCE_M } else { REAR_CLEARANCE_M };
        let phase = if p.backup_m > 0.0 && self.rear_clear(rear) {
            Recovery { phase: RecoveryPhase::BackUp, until_s: now_s + p.backup_m / BACKUP_SPEED, full: false }
        } else {
            Recovery { phase: RecoveryPhase::Spin, until_s: now_s + p.spin_s, full: repeat }
        };
        self.recovery = Some(phase);
        self.recover(now_s, odom_from_robot)
    }

    /// Starts turning in place to bring the goal (`goal`, robot frame) into the camera's view
    /// when `[planner] look_s` is on, it lies outside the view, the robot has come no nearer
    /// to it for `look_after_s`, no recovery runs and the last look was at least
    /// [`LOOK_EVERY_S`] ago; whether it started.
    pub(super) fn look(&mut self, now_s: f64, goal: vltgs_core::Point2) -> bool {
        let p = self.planner;
        let distance = goal.coords.norm();
        let (mark_m, since) = match self.closer_mark {
            Some((mark_m, _)) if distance <= mark_m - LOOK_PROGRESS_M => (distance, now_s),
            Some(mark) => mark,
            None => (distance, now_s),
        };
        self.closer_mark = Some((mark_m, since));
        let out_of_view = goal.y.atan2(goal.x).abs() > self.half_fov;
        let rested = self.last_look_s.is_none_or(|t| now_s - t >= LOOK_EVERY_S);
        let stalled = now_s - since >= p.look_after_s;
        if p.look_s <= 0.0 || self.recovery.is_some() || !out_of_view || !rested || !stalled || distance <= p.approach_m
        {
            return false;
        }
        // The next look waits for another stretch without progress.
        self.closer_mark = Some((distance, now_s));
        self.last_look_s = Some(now_s);
        self.looks += 1;
        self.tracker.clear_path();
        self.recovery = Some(Recovery { phase: RecoveryPhase::Look, until_s: now_s + p.look_s, full: false });
        true
    }

    /// Whether the last scan shows nothing within `margin` of the strip the footprint backs
    /// into.
    fn rear_clear(&self, margin: f64) -> bool {
        let field = self.tracker.obstacles();
        let (rear, half_width) = self.rear_extent;
        let reach = rear + self.planner.backup_m + 0.2;
        let mut x = rear;
        while x <= reach {
            for y in [-half_width, 0.0, half_width] {
                if field.distance_at(-x, y) < margin {
                    return false;
                }
            }
            x += 0.1;
        }
        true
    }

    /// Looks (`[planner] look_s`) started so far.
    pub fn looks(&self) -> usize {
        self.looks
    }

    /// The recovery phase running, if any.
    pub fn recovery(&self) -> Option<RecoveryPhase> {
        self.recovery.map(|r| r.phase)
    }

    /// Recoveries started so far.
    pub fn recoveries(&self) -> usize {
        self.recoveries
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Profile;
    use crate::control::Choice;
    use vltgs_core::{Path2, Point2, PointCloud};
    use vltgs_dwa::Footprint;

    #[test]
    fn a_stall_backs_up_spins_towards_the_goal_then_plans_afresh() {
        let profile = Profile::husky();
        let mut c = Controller::new(&profile).unwrap();
        let path = Path2::from_xy(&[(1.0, 0.0), (2.0, 0.0), (5.0, 0.0)]).unwrap();
        let choice = Choice::picked(path);
        c.apply(&choice).unwrap();
        // The goal is to the left; the robot never moves (pinned against something).
        c.goal_odom = Some(Point2::new(0.0, 20.0));
        let empty = PointCloud::default();
        let mut phases = Vec::new();
        let mut commands = Vec::new();
        for k in 0..400 {
            let now = k as f64 * 0.05;
            let status = c.tick(now, Pose2::IDENTITY, &empty).unwrap();
            phases.push(c.recovery());
            commands.push(status.command());
        }
        let p = profile.planner;
        let start = phases.iter().position(Option::is_some).expect("a recovery started");
        assert!((start as f64 * 0.05 - p.stall_s).abs() < 0.11, "started at {start}");
        assert_eq!(phases[start], Some(RecoveryPhase::BackUp));
        assert!(commands[start].v < 0.0 && commands[start].omega == 0.0);
        let spin = phases.iter().position(|x| *x == Some(RecoveryPhase::Spin)).expect("then a spin");
        assert!(commands[spin].omega > 0.0, "towards the goal on the left: {:?}", commands[spin]);
        let end = spin + phases[spin..].iter().position(Option::is_none).expect("the recovery ended");
        assert!(((end - start) as f64 * 0.05 - (p.backup_m / BACKUP_SPEED + p.spin_s)).abs() < 0.11);
        assert!(c.current().is_none() && c.advice().is_none(), "it plans afresh");
        assert_eq!(c.recoveries(), 1, "with nothing tracked or picked since, no second one");
        assert!(commands[start - 1].v > 0.0, "it was driving the path before");
    }

    #[test]
    fn a_recovery_where_the_last_one_started_backs_up_closer_to_what_is_behind() {
        // Wedged: a wall just ahead, a wall 0.15 m past the strip a back-up would sweep, the
        // goal straight ahead. The first recovery may not back up (0.3 m needed) and its spin
        // towards the goal ends at once; the second, at the same spot, backs up (0.05 m).
        let profile = Profile::husky();
        let dwa = profile.dwa_config();
        let Footprint::Rectangle { front, rear, .. } = dwa.footprint else { panic!("the Husky is a rectangle") };
        let lidar_from_robot = dwa.lidar.robot_from_lidar.inverse();
        let z = (0.5 - dwa.lidar.lidar_height) as f32;
        let mut points = Vec::new();
        for k in -5..=5 {
            let y = f64::from(k) * 0.1;
            for x in [front + 0.05, -(rear + profile.planner.backup_m + 0.2 + 0.15)] {
                let q = lidar_from_robot.transform_point(&Point2::new(x, y));
                points.push(vltgs_core::LidarPoint::xyz(q.x as f32, q.y as f32, z));
            }
        }
        let scan = PointCloud::new(points);
        let mut c = Controller::new(&profile).unwrap();
        c.goal_odom = Some(Point2::new(20.0, 0.0));
        let path = Path2::from_xy(&[(1.0, 0.0), (2.0, 0.0), (5.0, 0.0)]).unwrap();
        let mut first_backup = None;
        for k in 0..600 {
            if c.current().is_none() && c.recovery().is_none() {
                c.apply(&Choice::picked(path.clone())).unwrap(); // the selector answers again
            }
            c.tick(k as f64 * 0.05, Pose2::IDENTITY, &scan).unwrap();
            if first_backup.is_none() && c.recovery() == Some(RecoveryPhase::BackUp) {
                first_backup = Some(c.recoveries());
            }
        }
        // The first recovery's spin ended in the tick it started; the second backed up.
        assert_eq!(first_backup, Some(2));
    }

    #[test]
    fn a_goal_out_of_view_is_turned_to_once_then_not_again_for_a_while() {
        let mut profile = Profile::husky();
        let goal = Point2::new(-5.0, 20.0); // behind-left, out of the camera's view
        profile.planner.look_s = 0.0;
        let mut c = Controller::new(&profile).unwrap();
        assert!(!c.look(0.0, goal), "off with look_s = 0");
        profile.planner.look_s = 4.0;
        profile.planner.look_after_s = 0.0;
        let mut c = Controller::new(&profile).unwrap();
        assert!(!c.look(0.0, Point2::new(20.0, 1.0)), "in view");
        assert!(!c.look(0.0, Point2::new(-2.0, 3.0)), "within the approach radius");
        assert!(c.look(0.0, goal));
        assert_eq!((c.recovery(), c.looks()), (Some(RecoveryPhase::Look), 1));
        c.goal_odom = Some(goal);
        // Turning in place to the left; the goal comes into line after about 1.8 rad.
        let empty = PointCloud::default();
        let mut theta = 0.0;
        let mut k = 0;
        while c.recovery().is_some() {
            let status = c.tick(k as f64 * 0.05, Pose2::new(0.0, 0.0, theta), &empty).unwrap();
            let cmd = status.command();
            assert!(cmd.v == 0.0 && cmd.omega > 0.0, "{cmd:?}");
            theta += cmd.omega * 0.05;
            k += 1;
            assert!(k < 200, "the look never ended");
        }
        let bearing = (goal.y.atan2(goal.x) - theta).abs();
        assert!(bearing < SPIN_DONE_RAD + 0.05, "ended {bearing:.2} rad off the goal");
        assert!(!c.look(5.0, goal), "not again within 15 s");
        assert!(c.look(LOOK_EVERY_S + 0.1, goal));
        assert_eq!(c.recoveries(), 0, "a look is not a recovery");
    }

    #[test]
    fn a_look_waits_until_the_robot_has_come_no_nearer_to_the_goal_for_look_after_s() {
        let mut profile = Profile::husky();
        profile.planner.look_s = 4.0;
        profile.planner.look_after_s = 5.0;
        let mut c = Controller::new(&profile).unwrap();
        let behind = |y: f64| Point2::new(-5.0, y);
        assert!(!c.look(0.0, behind(20.0)), "out of view, but progress is only now measured");
        assert!(!c.look(4.0, behind(19.5)), "half a metre nearer is not progress, 4 s < 5 s");
        // A swerve round a bed: the goal is out of view while the robot closes on it.
        assert!(!c.look(4.5, behind(18.0)), "progress: the wait starts again");
        assert!(!c.look(9.0, behind(18.2)));
        assert!(c.look(9.6, behind(18.4)), "5 s without coming 1 m nearer");
        assert_eq!(c.looks(), 1);
    }

    #[test]
    fn no_recovery_without_a_goal_or_with_stall_s_zero() {
        let mut profile = Profile::husky();
        let empty = PointCloud::default();
        let mut c = Controller::new(&profile).unwrap();
        for k in 0..300 {
            c.tick(k as f64 * 0.05, Pose2::IDENTITY, &empty).unwrap();
        }
        assert_eq!(c.recoveries(), 0, "nothing to do, nothing to recover from");
        profile.planner.stall_s = 0.0;
        let mut c = Controller::new(&profile).unwrap();
        c.goal_odom = Some(Point2::new(10.0, 0.0));
        c.advice = c.current.clone();
        for k in 0..300 {
            c.tick(k as f64 * 0.05, Pose2::IDENTITY, &empty).unwrap();
        }
        assert_eq!(c.recoveries(), 0);
    }
}
