//! The fast planner: scores each generation's paths at the LiDAR rate by progress towards the
//! goal, clearance in the newest scan, consistency with the path being tracked and similarity
//! to the selector's latest pick, whose weight decays with the pick's age. The selector's answer
//! steers; it does not freeze a path for seconds (after "Slow Brain, Fast Planner", 2026, which
//! fuses a stale VLM pick into a fast planner's scoring by geometric similarity with decay).
//!
//! ```
//! use vltgs_candidates::planner::{Advice, PlannerConfig, best, score_paths};
//! use vltgs_core::{Path2, Point2};
//!
//! let line = |dy: f64| Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64, dy * i as f64 / 16.0)).collect());
//! let paths = [line(4.0)?, line(0.0)?, line(-4.0)?]; // left, straight, right
//! let goal = Point2::new(30.0, 0.0);
//! let free = |_: Point2| f64::INFINITY; // no obstacle in the scan
//! let config = PlannerConfig::default();
//!
//! // Without advice the path straight at the goal wins.
//! let scored = score_paths(&paths, goal, free, None, None, &config)?;
//! assert_eq!(best(&scored), Some(1));
//!
//! // A fresh pick of the left path steers there; the same pick 40 s old no longer does.
//! let fresh = Advice { path: &paths[0], age_s: 0.5 };
//! assert_eq!(best(&score_paths(&paths, goal, free, None, Some(fresh), &config)?), Some(0));
//! let stale = Advice { path: &paths[0], age_s: 40.0 };
//! assert_eq!(best(&score_paths(&paths, goal, free, None, Some(stale), &config)?), Some(1));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! All paths are in the current robot frame (REP-103, metres), waypoints without the origin;
//! the caller moves the tracked and advised paths into that frame.

use vltgs_core::{Path2, Point2};
use vltgs_metrics::point_polyline_distance;

use crate::CandidateError;

/// Weights and limits of [`score_paths`]. Every weight is per metre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// Reward per metre the path brings the robot closer to the goal.
    pub progress_weight: f64,
    /// Clearance below this costs, metres.
    pub clearance_target_m: f64,
    /// Cost per metre of path per metre under `clearance_target_m`.
    pub clearance_weight: f64,
    /// A path nearer an obstacle than this within `contact_horizon_m` of the robot is
    /// rejected, metres (the footprint's half width).
    pub contact_m: f64,
    /// How far along each path the contact rule applies, metres: farther contacts cost only
    /// through the clearance term (the path is replanned well before the robot gets there).
    pub contact_horizon_m: f64,
    /// Cost per metre of mean distance to the path being tracked (hysteresis).
    pub consistency_weight: f64,
    /// Cost per metre of mean distance to the selector's pick, when the pick is fresh.
    pub advice_weight: f64,
    /// The pick's weight falls as `exp(-age / advice_decay_s)`, seconds.
    pub advice_decay_s: f64,
    /// Sample spacing along the paths, metres.
    pub step_m: f64,
}

impl Default for PlannerConfig {
    /// Measured in closed loop (docs/BENCHMARK.md, "The fast planner").
    fn default() -> Self {
        PlannerConfig {
            progress_weight: 1.0,
            clearance_target_m: 0.7,
            clearance_weight: 2.0,
            contact_m: 0.4,
            contact_horizon_m: 3.0,
            consistency_weight: 0.3,
            advice_weight: 3.0,
            advice_decay_s: 8.0,
            step_m: 0.25,
        }
    }
}

impl PlannerConfig {
    /// Checks every value: weights finite and `>= 0`, lengths and the decay finite and `> 0`.
    ///
    /// # Errors
    /// [`CandidateError::InvalidConfig`] naming the setting.
    pub fn validate(&self) -> Result<(), CandidateError> {
        let non_negative = [
            ("planner progress_weight", self.progress_weight),
            ("planner clearance_weight", self.clearance_weight),
            ("planner consistency_weight", self.consistency_weight),
            ("planner advice_weight", self.advice_weight),
            ("planner clearance_target_m", self.clearance_target_m),
            ("planner contact_m", self.contact_m),
            ("planner contact_horizon_m", self.contact_horizon_m),
        ];
        for (what, value) in non_negative {
            if !(value.is_finite() && (0.0..=1e6).contains(&value)) {
                return Err(CandidateError::InvalidConfig { what, expected: "finite, >= 0 and <= 1e6", value });
            }
        }
        for (what, value, max) in
            [("planner advice_decay_s", self.advice_decay_s, 1e4), ("planner step_m", self.step_m, 5.0)]
        {
            if !(value.is_finite() && value > 0.0 && value <= max) {
                return Err(CandidateError::InvalidConfig { what, expected: "finite, > 0 and not huge", value });
            }
        }
        Ok(())
    }

    /// The advice's weight factor at `age_s` seconds, in `(0, 1]`.
    pub fn advice_factor(&self, age_s: f64) -> f64 {
        (-age_s.max(0.0) / self.advice_decay_s).exp()
    }
}

/// The selector's latest pick: its path in the current robot frame, and how old the frame it
/// was chosen on is, seconds.
#[derive(Debug, Clone, Copy)]
pub struct Advice<'a> {
    /// The picked path, current robot frame, the part not yet driven.
    pub path: &'a Path2,
    /// Seconds since the frame the pick was made on.
    pub age_s: f64,
}

/// One path's score and its parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoredPath {
    /// Index in the slice given.
    pub index: usize,
    /// Higher is better; `-inf` for a rejected path.
    pub total: f64,
    /// How much closer to the goal the path comes than the robot is, metres (can be negative).
    pub progress_m: f64,
    /// The nearest obstacle along the path, metres (`inf` without one).
    pub clearance_m: f64,
    /// Mean distance to the tracked path, metres (0 without one).
    pub consistency_m: f64,
    /// Mean distance to the advised path, metres (0 without advice).
    pub advice_m: f64,
    /// Rejected: an obstacle nearer than `contact_m` within `contact_horizon_m`.
    pub rejected: bool,
}

/// Scores `paths` (current robot frame) for a robot heading to `goal` (same frame):
/// `progress_weight · progress − clearance cost − consistency_weight · mean distance to
/// tracked − advice_weight · exp(−age / decay) · mean distance to the advice`. `clearance(p)`
/// is the distance from `p` to the nearest obstacle of the newest scan (infinite where there
/// is none known).
///
/// # Errors
/// [`CandidateError::EmptyPath`] for a path without waypoints, [`CandidateError::NonFinite`]
/// for a non-finite goal or advice age, [`CandidateError::InvalidConfig`] for a bad config.
pub fn score_paths(
    paths: &[Path2],
    goal: Point2,
    clearance: impl Fn(Point2) -> f64,
    tracked: Option<&Path2>,
    advice: Option<Advice<'_>>,
    config: &PlannerConfig,
) -> Result<Vec<ScoredPath>, CandidateError> {
    config.validate()?;
    if !(goal.x.is_finite() && goal.y.is_finite()) {
        return Err(CandidateError::NonFinite { what: "planner goal", value: goal.x + goal.y });
    }
    if let Some(a) = advice
        && !a.age_s.is_finite()
    {
        return Err(CandidateError::NonFinite { what: "advice age", value: a.age_s });
    }
    let here = goal.coords.norm();
    let tracked_line = tracked.filter(|t| !t.is_empty()).map(with_origin);
    let advice_line = advice.filter(|a| !a.path.is_empty()).map(|a| (with_origin(a.path), a.age_s));
    let mut out = Vec::with_capacity(paths.len());
    for (index, path) in paths.iter().enumerate() {
        if path.is_empty() {
            return Err(CandidateError::EmptyPath { index });
        }
        let samples = samples(path, config.step_m);
        let nearest_goal = samples.iter().map(|(p, _)| (p - goal).norm()).fold(f64::INFINITY, f64::min);
        let progress_m = here - nearest_goal;
        let (mut clearance_m, mut cost, mut rejected) = (f64::INFINITY, 0.0, false);
        for (p, s) in &samples {
            let d = clearance(*p);
            clearance_m = clearance_m.min(d);
            if d < config.contact_m && *s <= config.contact_horizon_m {
                rejected = true;
            }
            cost += (config.clearance_target_m - d).max(0.0) * config.step_m;
        }
        // Similarity over the stretch both paths cover, so that a shorter (partly driven) path
        // is compared where it exists.
        let mean_to = |line: &[Point2], reach: f64| {
            let near: Vec<f64> = samples
                .iter()
                .filter(|(_, s)| *s <= reach + 0.5)
                .map(|(p, _)| point_polyline_distance(p, line))
                .collect();
            if near.is_empty() { 0.0 } else { near.iter().sum::<f64>() / near.len() as f64 }
        };
        let consistency_m = tracked_line.as_ref().map_or(0.0, |(line, len)| mean_to(line, *len));
        let (advice_m, advice_w) = advice_line
            .as_ref()
            .map_or((0.0, 0.0), |((line, len), age)| (mean_to(line, *len), config.advice_factor(*age)));
        let total = if rejected {
            f64::NEG_INFINITY
        } else {
            config.progress_weight * progress_m
                - config.clearance_weight * cost
                - config.consistency_weight * consistency_m
                - config.advice_weight * advice_w * advice_m
        };
        out.push(ScoredPath { index, total, progress_m, clearance_m, consistency_m, advice_m, rejected });
    }
    Ok(out)
}

/// The index of the best path that is not rejected, if any (the first of equals).
pub fn best(scored: &[ScoredPath]) -> Option<usize> {
    scored
        .iter()
        .filter(|s| !s.rejected)
        .fold(None::<&ScoredPath>, |b, s| match b {
            Some(b) if b.total >= s.total => Some(b),
            _ => Some(s),
        })
        .map(|s| s.index)
}

/// Cell size of [`route_to`]'s grid, metres.
pub const ROUTE_CELL_M: f64 = 0.2;

/// A way from the robot (the origin) to `goal` (robot frame, metres) round what the scan shows:
/// the workspace's grid A* ([`vltgs_core::grid_astar`]) on [`ROUTE_CELL_M`] cells in the box
/// round robot and goal widened by `margin_m`, cells nearer than `contact_m` to an obstacle
/// (by `clearance`) blocked and cells under `target_m` dearer; `None` when there is none, or
/// when it is longer than `max_length_m`. Cells the scan never saw count as free (what a
/// mapless robot can know). Waypoints every 0.5 m, origin excluded, the goal last.
pub fn route_to(
    goal: Point2,
    clearance: impl Fn(Point2) -> f64,
    contact_m: f64,
    target_m: f64,
    margin_m: f64,
    max_length_m: f64,
) -> Option<Path2> {
    if !(goal.x.is_finite() && goal.y.is_finite() && margin_m.is_finite() && margin_m >= 0.0) {
        return None;
    }
    let h = ROUTE_CELL_M;
    let lo = Point2::new(goal.x.min(0.0) - margin_m, goal.y.min(0.0) - margin_m);
    let hi = Point2::new(goal.x.max(0.0) + margin_m, goal.y.max(0.0) + margin_m);
    let width = ((hi.x - lo.x) / h).ceil() as usize + 1;
    let height = ((hi.y - lo.y) / h).ceil() as usize + 1;
    if width > 600 || height > 600 {
        return None;
    }
    let centre = |(ix, iy): (usize, usize)| Point2::new(lo.x + ix as f64 * h, lo.y + iy as f64 * h);
    let cell_of = |p: Point2| (((p.x - lo.x) / h).round() as usize, ((p.y - lo.y) / h).round() as usize);
    let span = (target_m - contact_m).max(1e-9);
    let multiplier: Vec<Option<f64>> = (0..width * height)
        .map(|i| {
            let d = clearance(centre((i % width, i / width)));
            if d.is_nan() || d < contact_m {
                return None;
            }
            Some(1.0 + 4.0 * ((target_m - d) / span).clamp(0.0, 1.0))
        })
        .collect();
    let start = cell_of(Point2::origin());
    let (cells, _) = vltgs_core::grid_astar(width, height, start, cell_of(goal), |(x, y)| multiplier[y * width + x])?;
    let mut route: Vec<Point2> = cells.iter().map(|&c| centre(c)).collect();
    route[0] = Point2::origin();
    *route.last_mut()? = goal;
    let length: f64 = route.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    if length > max_length_m {
        return None;
    }
    let path = Path2::new(route).ok()?;
    let n = ((length / 0.5).ceil() as usize).max(1);
    let even = vltgs_metrics::resample(&path, n + 1).ok()?;
    Path2::new(even.points()[1..].to_vec()).ok()
}

/// The waypoints with the robot's origin in front, and the path's length from the origin.
fn with_origin(path: &Path2) -> (Vec<Point2>, f64) {
    let mut pts = Vec::with_capacity(path.len() + 1);
    pts.push(Point2::origin());
    pts.extend_from_slice(path.points());
    let len = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    (pts, len)
}

/// Points every `step` metres along the path from the robot's origin (excluded) to its end
/// (included), each with its arc length from the origin.
fn samples(path: &Path2, step: f64) -> Vec<(Point2, f64)> {
    let (pts, _) = with_origin(path);
    let mut out = Vec::new();
    let mut s = 0.0;
    let mut next = step;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b - a).norm();
        while len > 0.0 && next <= s + len {
            out.push((a + (b - a) * ((next - s) / len), next));
            next += step;
        }
        s += len;
    }
    if out.last().is_none_or(|(p, _)| (p - pts[pts.len() - 1]).norm() > 1e-9) {
        out.push((pts[pts.len() - 1], s));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(dx: f64, dy: f64, n: usize) -> Path2 {
        Path2::new((1..=n).map(|i| Point2::new(dx * i as f64, dy * i as f64)).collect()).unwrap()
    }

    #[test]
    fn progress_counts_the_nearest_point_so_passing_the_goal_is_not_a_loss() {
        let c = PlannerConfig::default();
        let goal = Point2::new(3.0, 0.0);
        let s =
            score_paths(&[line(0.5, 0.0, 20), line(0.0, 0.5, 20)], goal, |_| f64::INFINITY, None, None, &c).unwrap();
        assert!((s[0].progress_m - 3.0).abs() < 1e-9, "{:?}", s[0]);
        assert!(s[1].progress_m < 0.0);
        assert_eq!(best(&s), Some(0));
    }

    #[test]
    fn near_obstacles_reject_and_far_ones_cost() {
        let c = PlannerConfig::default();
        let goal = Point2::new(20.0, 0.0);
        // An obstacle at (2, 0): straight ahead is rejected, a path 1 m to the left passes.
        let wall = |p: Point2| (p - Point2::new(2.0, 0.0)).norm();
        let paths = [line(0.5, 0.0, 20), line(0.5, 0.2, 20)];
        let s = score_paths(&paths, goal, wall, None, None, &c).unwrap();
        assert!(s[0].rejected && s[0].total == f64::NEG_INFINITY);
        assert!(!s[1].rejected, "{:?}", s[1]);
        assert_eq!(best(&s), Some(1));
        // The same obstacle 8 m out only costs.
        let far = |p: Point2| (p - Point2::new(8.0, 0.0)).norm();
        let s = score_paths(&paths[..1], goal, far, None, None, &c).unwrap();
        assert!(!s[0].rejected && s[0].clearance_m < 0.1);
        assert!(s[0].total < s[0].progress_m);
        assert_eq!(best(&score_paths(&paths[..1], goal, wall, None, None, &c).unwrap()), None);
    }

    #[test]
    fn the_tracked_path_and_the_advice_pull_and_the_advice_decays() {
        let c = PlannerConfig::default();
        let goal = Point2::new(20.0, 0.0);
        let paths = [line(0.6, 0.1, 16), line(0.6, -0.1, 16)];
        let free = |_: Point2| f64::INFINITY;
        let s = score_paths(&paths, goal, free, Some(&paths[1]), None, &c).unwrap();
        assert!(s[1].consistency_m < 1e-9);
        assert_eq!(best(&s), Some(1), "{s:?}");
        let advice = |age_s| Some(Advice { path: &paths[0], age_s });
        assert_eq!(best(&score_paths(&paths, goal, free, Some(&paths[1]), advice(1.0), &c).unwrap()), Some(0));
        assert!(c.advice_factor(0.0) == 1.0 && c.advice_factor(c.advice_decay_s) < 0.37);
        assert!(score_paths(&paths, goal, free, None, advice(f64::NAN), &c).is_err());
    }

    #[test]
    fn bad_input_is_named() {
        let c = PlannerConfig { advice_decay_s: 0.0, ..PlannerConfig::default() };
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("advice_decay_s"), "{e}");
        let e = PlannerConfig { progress_weight: -1.0, ..PlannerConfig::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("progress_weight"), "{e}");
        let ok = PlannerConfig::default();
        let e = score_paths(&[Path2::empty()], Point2::new(1.0, 0.0), |_| 1.0, None, None, &ok).unwrap_err();
        assert!(matches!(e, CandidateError::EmptyPath { index: 0 }));
        assert!(score_paths(&[], Point2::new(f64::NAN, 0.0), |_| 1.0, None, None, &ok).is_err());
    }

    #[test]
    fn the_route_to_the_goal_goes_round_a_wall_through_its_gap() {
        // A wall at x = 3 from y = -6 to 6 with a gap at y in [3, 4.5].
        let wall: Vec<Point2> =
            (-60..=60).map(|k| Point2::new(3.0, 0.1 * k as f64)).filter(|p| !(3.0..=4.5).contains(&p.y)).collect();
        let near = |p: Point2| wall.iter().map(|w| (w - p).norm()).fold(f64::INFINITY, f64::min);
        let goal = Point2::new(6.0, 0.0);
        let route = route_to(goal, near, 0.4, 0.7, 5.0, 30.0).expect("a way through the gap");
        assert_eq!(route.last(), Some(goal));
        assert!(route.points().iter().all(|p| near(*p) >= 0.4 - 0.15), "clear of the wall");
        assert!(route.points().iter().any(|p| p.y > 3.0), "through the gap: {:?}", route.points());
        assert!(route.length() < 20.0);
        // Too long a way, or none: nothing.
        assert!(route_to(goal, near, 0.4, 0.7, 5.0, 8.0).is_none());
        assert!(route_to(goal, near, 0.4, 0.7, 0.5, 30.0).is_none(), "the gap is outside the box");
        assert!(route_to(Point2::new(f64::NAN, 0.0), near, 0.4, 0.7, 5.0, 30.0).is_none());
    }

    #[test]
    fn samples_are_evenly_spaced_and_end_at_the_end() {
        let s = samples(&line(1.0, 0.0, 2), 0.25);
        assert_eq!(s.len(), 8);
        assert!((s[0].1 - 0.25).abs() < 1e-12 && (s[7].0 - Point2::new(2.0, 0.0)).norm() < 1e-12);
    }
}
