//! Temporal pooling: the last t CVAE generations, moved into the current robot frame.

use std::collections::VecDeque;

use crate::error::{CandidateError, finite};
use crate::order::{Candidate, ShortlistConfig, shortlist};
use vltgs_core::{CoreError, Path2, Point2, Pose2};

/// Default number of generations pooled, the paper's t = 2.
pub const DEFAULT_GENERATIONS: usize = 2;

/// Default age limit of a generation, seconds. The paper re-prompts the VLM every 2–4 s, so a
/// generation one period old is at most ~4 s old; 8 s (two slow periods) keeps it through
/// jitter, but drops candidates kept across a stall, whose odometry may have drifted.
pub const DEFAULT_MAX_AGE_S: f64 = 8.0;

/// Arc-length slack, metres, under which a waypoint counts as level with the robot (kept).
const PASSED_SLACK_M: f64 = 1e-9;

/// Settings of a [`CandidateBuffer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BufferConfig {
    /// t: how many generations are pooled, the newest included (≥ 1; default 2).
    pub generations: usize,
    /// A generation older than this many seconds is not pooled (> 0; `f64::INFINITY` disables
    /// ageing; default 8 s).
    pub max_age_s: f64,
    /// Drop the leading waypoints of older generations that the robot has already driven past
    /// (default true). "Passed" is measured along the path: the robot's current position is
    /// projected on the polyline that starts at the robot's position when the path was made,
    /// and waypoints whose arc length is below the projection's are dropped; a path left with no
    /// waypoint is dropped. Without this, an old path starts behind the robot, where the camera
    /// cannot draw it, would send the tracker backwards first, and its start adds the distance
    /// driven to its Hausdorff distance from the same path made now.
    pub trim_passed: bool,
}

impl Default for BufferConfig {
    fn default() -> Self {
        Self { generations: DEFAULT_GENERATIONS, max_age_s: DEFAULT_MAX_AGE_S, trim_passed: true }
    }
}

/// Where a pooled path came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Source {
    /// 0 for the newest generation held, 1 for the one before, ...
    pub generation: usize,
    /// Position of the path in the generation as it was pushed (the CVAE's sample index).
    pub index: usize,
    /// Time stamp of the generation, seconds.
    pub stamp_s: f64,
}

/// The pooled candidates: paths in the current robot frame, and where each came from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pool {
    /// Waypoints in the current robot frame (REP-103, metres), origin excluded, newest
    /// generation first and CVAE order within a generation.
    pub paths: Vec<Path2>,
    /// `sources[i]` describes `paths[i]`.
    pub sources: Vec<Source>,
}

impl Pool {
    /// Number of pooled paths.
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    /// True when nothing was pooled.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// [`shortlist`] of the pooled paths; `goal` in the current robot frame, metres.
    /// `sources[candidate.input_index]` tells where each candidate came from.
    pub fn shortlist(&self, goal: Point2, config: &ShortlistConfig) -> Result<Vec<Candidate>, CandidateError> {
        shortlist(&self.paths, goal, config)
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Generation {
    stamp_s: f64,
    world_from_robot: Pose2,
    paths: Vec<Path2>,
}

/// The last t generations of candidate paths, each with the odometry pose it was made at.
///
/// The paper pools the CVAE outputs of the last t = 2 steps (Algorithm 1) but says nothing about
/// frames: each generation is in the robot frame of its own time, so [`Self::candidates`] maps
/// older ones by `current_from_past = world_from_current⁻¹ · world_from_past`. Only the relative
/// motion matters, so any drift-free-over-seconds odometry frame will do for "world".
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CandidateBuffer {
    config: BufferConfig,
    /// Newest first.
    generations: VecDeque<Generation>,
}

impl CandidateBuffer {
    /// An empty buffer. Errors: `generations` = 0, or `max_age_s` not > 0 (NaN included).
    pub fn new(config: BufferConfig) -> Result<Self, CandidateError> {
        if config.generations == 0 {
            return Err(CandidateError::InvalidConfig { what: "pooled generations t", expected: "≥ 1", value: 0.0 });
        }
        if config.max_age_s.is_nan() || config.max_age_s <= 0.0 {
            return Err(CandidateError::InvalidConfig {
                what: "generation age limit (s)",
                expected: "> 0 (or infinite)",
                value: config.max_age_s,
            });
        }
        Ok(Self { config, generations: VecDeque::with_capacity(config.generations + 1) })
    }

    /// The settings.
    pub fn config(&self) -> &BufferConfig {
        &self.config
    }

    /// Number of generations held (at most t; some may be too old to be pooled).
    pub fn len(&self) -> usize {
        self.generations.len()
    }

    /// True when no generation is held.
    pub fn is_empty(&self) -> bool {
        self.generations.is_empty()
    }

    /// The stamps of the generations held, newest first, seconds.
    pub fn stamps(&self) -> Vec<f64> {
        self.generations.iter().map(|g| g.stamp_s).collect()
    }

    /// Forgets every generation (after a relocalisation or a clock reset).
    pub fn clear(&mut self) {
        self.generations.clear();
    }

    /// Adds a generation: `paths` in the robot frame at `stamp_s` seconds, when the robot was at
    /// `world_from_robot` (odometry). Drops the oldest beyond t and any older than
    /// `max_age_s` at `stamp_s`. An empty `paths` is a valid generation (the CVAE gave nothing)
    /// and still takes a slot.
    ///
    /// Errors: a non-finite stamp or pose, a stamp earlier than the newest held, an empty path.
    pub fn push(&mut self, stamp_s: f64, world_from_robot: Pose2, paths: Vec<Path2>) -> Result<(), CandidateError> {
        finite("generation time stamp (s)", stamp_s)?;
        check_pose("pose of the generation", &world_from_robot)?;
        if let Some(newest) = self.generations.front()
            && stamp_s < newest.stamp_s
        {
            return Err(CandidateError::TimeWentBackwards { stamp_s, newest_s: newest.stamp_s });
        }
        if let Some(index) = paths.iter().position(Path2::is_empty) {
            return Err(CandidateError::EmptyPath { index });
        }
        self.generations.push_front(Generation { stamp_s, world_from_robot, paths });
        self.generations.truncate(self.config.generations);
        while self.generations.back().is_some_and(|g| stamp_s - g.stamp_s > self.config.max_age_s) {
            self.generations.pop_back();
        }
        Ok(())
    }

    /// The pooled paths in the current robot frame, newest generation first, skipping
    /// generations older than `max_age_s` at `now_s` (seconds). `world_from_current` is the
    /// robot's odometry pose now, in the frame the generations' poses were given in.
    ///
    /// Errors: non-finite `now_s` or pose, `now_s` earlier than the newest generation.
    pub fn candidates(&self, now_s: f64, world_from_current: &Pose2) -> Result<Pool, CandidateError> {
        finite("current time (s)", now_s)?;
        check_pose("current pose", world_from_current)?;
        if let Some(newest) = self.generations.front()
            && now_s < newest.stamp_s
        {
            return Err(CandidateError::TimeWentBackwards { stamp_s: now_s, newest_s: newest.stamp_s });
        }
        let capacity = self.generations.iter().map(|g| g.paths.len()).sum();
        let mut pool = Pool { paths: Vec::with_capacity(capacity), sources: Vec::with_capacity(capacity) };
        let current_from_world = world_from_current.inverse();
        for (generation, g) in self.generations.iter().enumerate() {
            // Stamps fall going back, so every later generation is older still.
            if now_s - g.stamp_s > self.config.max_age_s {
                break;
            }
            let source = |index| Source { generation, index, stamp_s: g.stamp_s };
            if g.world_from_robot == *world_from_current {
                // Not moved: exactly the paths as made, without rounding from a near-identity.
                for (index, path) in g.paths.iter().enumerate() {
                    pool.paths.push(path.clone());
                    pool.sources.push(source(index));
                }
                continue;
            }
            let current_from_past = current_from_world * g.world_from_robot;
            // Where the robot is now, in the frame of the generation.
            let robot_in_past = g.world_from_robot.inverse().transform_point(&world_from_current.translation());
            for (index, path) in g.paths.iter().enumerate() {
                let skip = if self.config.trim_passed { passed_waypoints(path.points(), robot_in_past) } else { 0 };
                if skip == path.len() {
                    continue;
                }
                let moved: Vec<Point2> =
                    path.points()[skip..].iter().map(|p| current_from_past.transform_point(p)).collect();
                // Only reachable with coordinates near f64::MAX, which a rigid motion overflows.
                let moved = Path2::new(moved).map_err(|e| CandidateError::NonFinite {
                    what: "candidate waypoint moved into the current frame (m)",
                    value: match e {
                        CoreError::NonFinite { value, .. } => value,
                        _ => f64::NAN,
                    },
                })?;
                pool.paths.push(moved);
                pool.sources.push(source(index));
            }
        }
        Ok(pool)
    }
}

fn check_pose(what: &'static str, pose: &Pose2) -> Result<(), CandidateError> {
    if pose.is_finite() {
        return Ok(());
    }
    let bad = [pose.x, pose.y, pose.theta].into_iter().find(|v| !v.is_finite()).unwrap_or(f64::NAN);
    Err(CandidateError::NonFinite { what, value: bad })
}

/// How many leading waypoints of `points` (a path from the origin of its frame) lie behind
/// `robot`, measured along the path: the arc length of `robot`'s projection on the polyline
/// `origin, points...` (the first nearest point on ties) against each waypoint's arc length.
/// A robot nearest to the last waypoint and ahead of it along the last segment has passed all.
pub(crate) fn passed_waypoints(points: &[Point2], robot: Point2) -> usize {
    let mut prev = Point2::origin();
    let mut arc = 0.0;
    let mut best_d2 = (robot - prev).norm_squared();
    let mut best_arc = 0.0;
    for &p in points {
        let seg = p - prev;
        let len2 = seg.norm_squared();
        let len = len2.sqrt();
        let t = if len2 > 0.0 { ((robot - prev).dot(&seg) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let d2 = (robot - (prev + seg * t)).norm_squared();
        if d2 < best_d2 {
            best_d2 = d2;
            best_arc = arc + t * len;
        }
        arc += len;
        prev = p;
    }
    // Nearest to the path's end and ahead of it along the last segment: driven past it all.
    if let Some(&last) = points.last() {
        let before = if points.len() >= 2 { points[points.len() - 2] } else { Point2::origin() };
        if best_arc >= arc && (robot - last).dot(&(last - before)) > 0.0 {
            return points.len();
        }
    }
    let mut prev = Point2::origin();
    let mut arc = 0.0;
    let mut passed = 0;
    for &p in points {
        arc += (p - prev).norm();
        if arc >= best_arc - PASSED_SLACK_M {
            break;
        }
        passed += 1;
        prev = p;
    }
    passed
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn straight() -> Path2 {
        let xy: Vec<(f64, f64)> = (1..=16).map(|i| (0.625 * i as f64, 0.0)).collect();
        Path2::from_xy(&xy).unwrap()
    }

    #[test]
    fn passed_waypoints_follow_the_arc() {
        let pts = straight().into_points();
        assert_eq!(passed_waypoints(&pts, Point2::origin()), 0);
        assert_eq!(passed_waypoints(&pts, Point2::new(-3.0, 0.0)), 0);
        // 2 m along: waypoints at 0.625, 1.25, 1.875 are behind; 2.5 is ahead.
        assert_eq!(passed_waypoints(&pts, Point2::new(2.0, 0.7)), 3);
        // Standing on a waypoint keeps it.
        assert_eq!(passed_waypoints(&pts, Point2::new(1.25, 0.0)), 1);
        assert_eq!(passed_waypoints(&pts, Point2::new(20.0, 0.0)), 16);
        // A quarter turn to the left of radius 2, the robot near its end.
        let turn: Vec<Point2> = (1..=8)
            .map(|i| {
                let a = FRAC_PI_2 * i as f64 / 8.0;
                Point2::new(2.0 * a.sin(), 2.0 - 2.0 * a.cos())
            })
            .collect();
        assert_eq!(passed_waypoints(&turn, Point2::new(2.0, 1.9)), 7);
    }

    #[test]
    fn trims_what_the_robot_drove_past() {
        let mut buf = CandidateBuffer::default();
        buf.push(0.0, Pose2::IDENTITY, vec![straight()]).unwrap();
        let pool = buf.candidates(1.0, &Pose2::new(2.0, 0.0, 0.0)).unwrap();
        let pts = pool.paths[0].points();
        assert_eq!(pts.len(), 13);
        assert!((pts[0] - Point2::new(0.5, 0.0)).norm() < 1e-12);
        assert!((pts[12] - Point2::new(8.0, 0.0)).norm() < 1e-12);
        // Driven past the end: nothing left to pool.
        assert!(buf.candidates(1.0, &Pose2::new(11.0, 0.0, 0.0)).unwrap().is_empty());
        let keep_all = BufferConfig { trim_passed: false, ..BufferConfig::default() };
        let mut buf = CandidateBuffer::new(keep_all).unwrap();
        buf.push(0.0, Pose2::IDENTITY, vec![straight()]).unwrap();
        let pool = buf.candidates(1.0, &Pose2::new(2.0, 0.0, 0.0)).unwrap();
        assert_eq!(pool.paths[0].len(), 16);
        assert!((pool.paths[0].points()[0] - Point2::new(-1.375, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn expires_by_count_and_age() {
        let mut buf = CandidateBuffer::default();
        for k in 0..4 {
            buf.push(k as f64, Pose2::IDENTITY, vec![straight(); k + 1]).unwrap();
        }
        assert_eq!(buf.len(), 2);
        let pool = buf.candidates(3.0, &Pose2::IDENTITY).unwrap();
        assert_eq!(pool.len(), 4 + 3);
        assert_eq!(pool.sources[0], Source { generation: 0, index: 0, stamp_s: 3.0 });
        assert_eq!(pool.sources[4], Source { generation: 1, index: 0, stamp_s: 2.0 });
        // At 10.5 s the generation of 2 s is 8.5 s old: only the one of 3 s (7.5 s) is pooled.
        assert_eq!(buf.candidates(10.5, &Pose2::IDENTITY).unwrap().len(), 4);
        assert!(buf.candidates(11.5, &Pose2::IDENTITY).unwrap().is_empty());
        // A push long after the last evicts the stale generation at once.
        buf.push(30.0, Pose2::IDENTITY, vec![straight()]).unwrap();
        assert_eq!(buf.len(), 1);
        // Empty generations take a slot.
        buf.push(31.0, Pose2::IDENTITY, vec![]).unwrap();
        buf.push(32.0, Pose2::IDENTITY, vec![]).unwrap();
        assert_eq!(buf.len(), 2);
        assert!(buf.candidates(32.0, &Pose2::IDENTITY).unwrap().is_empty());
        buf.clear();
        assert!(buf.is_empty());
    }

    #[test]
    fn rejects_bad_input() {
        assert!(CandidateBuffer::new(BufferConfig { generations: 0, ..BufferConfig::default() }).is_err());
        assert!(CandidateBuffer::new(BufferConfig { max_age_s: 0.0, ..BufferConfig::default() }).is_err());
        assert!(CandidateBuffer::new(BufferConfig { max_age_s: f64::NAN, ..BufferConfig::default() }).is_err());
        assert!(CandidateBuffer::new(BufferConfig { max_age_s: f64::INFINITY, ..BufferConfig::default() }).is_ok());
        let mut buf = CandidateBuffer::default();
        assert!(matches!(buf.push(f64::NAN, Pose2::IDENTITY, vec![]), Err(CandidateError::NonFinite { .. })));
        let bad_pose = Pose2 { x: 0.0, y: f64::INFINITY, theta: 0.0 };
        assert!(matches!(buf.push(0.0, bad_pose, vec![]), Err(CandidateError::NonFinite { .. })));
        assert!(matches!(
            buf.push(0.0, Pose2::IDENTITY, vec![straight(), Path2::empty()]),
            Err(CandidateError::EmptyPath { index: 1 })
        ));
        assert!(buf.is_empty(), "a rejected push leaves the buffer alone");
        buf.push(5.0, Pose2::IDENTITY, vec![straight()]).unwrap();
        assert!(matches!(buf.push(4.0, Pose2::IDENTITY, vec![]), Err(CandidateError::TimeWentBackwards { .. })));
        assert!(matches!(buf.candidates(4.0, &Pose2::IDENTITY), Err(CandidateError::TimeWentBackwards { .. })));
        assert!(buf.candidates(5.0, &bad_pose).is_err());
        assert!(buf.candidates(f64::INFINITY, &Pose2::IDENTITY).is_err());
        assert!(CandidateBuffer::default().candidates(0.0, &Pose2::IDENTITY).unwrap().is_empty());
        // Far-off waypoints that a rigid motion overflows are an error, not infinities.
        let mut buf = CandidateBuffer::new(BufferConfig { trim_passed: false, ..BufferConfig::default() }).unwrap();
        buf.push(0.0, Pose2::IDENTITY, vec![Path2::from_xy(&[(f64::MAX, f64::MAX)]).unwrap()]).unwrap();
        assert!(matches!(
            buf.candidates(0.0, &Pose2::new(0.0, 0.0, 0.7)),
            Err(CandidateError::NonFinite { value, .. }) if value.is_infinite()
        ));
    }
}
