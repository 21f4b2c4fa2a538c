//! The fast planner's side of the controller: each generation is scored with the tracked path
//! and the selector's latest pick ([`vltgs_candidates::planner`]), and near the goal the robot
//! heads straight for it when the scan shows the way free.

use vltgs_candidates::planner::{Advice, ScoredPath, best, route_to, score_paths};
use vltgs_core::{CandidateId, Path2, Point2, Pose2};
use vltgs_dwa::ObstacleField;

use super::{Choice, ChoiceSource, Controller};
use crate::HuskyError;
use crate::perception::Generation;

/// What a replanning did.
#[derive(Debug, Clone, PartialEq)]
pub enum Replan {
    /// The planner is off, or a recovery runs: nothing changed.
    Off,
    /// The tracked path scored best (or every path was rejected): kept.
    Kept,
    /// Another path is tracked now.
    Switched {
        /// Who it came from: the planner (a path of this generation), the selector (its pick,
        /// tracked again) or the approach to the goal.
        source: ChoiceSource,
        /// The scores of this cycle: the generation's paths, then the tracked path and the
        /// selector's pick when there were any (empty for the approach to the goal).
        scores: Vec<ScoredPath>,
        /// Where in `scores` the tracked path is, if it was scored.
        tracked_at: Option<usize>,
        /// Where in `scores` the selector's pick is, if it was scored.
        advice_at: Option<usize>,
    },
}

impl Replan {
    /// How many of a switch's scores are the generation's own paths: they come first, before
    /// the tracked path and the selector's pick (0 for the approach to the goal and no switch).
    pub fn generated(&self) -> usize {
        match self {
            Replan::Switched { scores, tracked_at, advice_at, .. } => tracked_at.or(*advice_at).unwrap_or(scores.len()),
            Replan::Off | Replan::Kept => 0,
        }
    }
}

/// Clearance the way to the goal needs before the robot heads for it, metres more than the
/// planner's contact distance.
const APPROACH_EXTRA_CLEARANCE_M: f64 = 0.2;
/// The way round to the goal is searched in the box round robot and goal widened by this,
/// metres, and may be this much longer than the straight line (plus the margin).
const APPROACH_MARGIN_M: f64 = 6.0;
/// See [`APPROACH_MARGIN_M`].
const APPROACH_MAX_DETOUR: f64 = 3.0;

impl Controller {
    /// A new generation (`goal` in its robot frame): with `[planner] enabled`, tracks the best
    /// of its paths, the tracked path and the selector's latest pick; within `approach_m` of the
    /// goal it heads straight for it when the newest scan shows the line clear, else along the
    /// way round what the scan shows ([`route_to`]) when there is one.
    ///
    /// # Errors
    /// A path the tracker refuses, a bad planner setting.
    pub fn replan(&mut self, g: &Generation, goal: Point2, now_s: f64) -> Result<Replan, HuskyError> {
        self.goal_odom = Some(g.odom_from_robot * goal);
        if !self.planner.enabled || self.recovery.is_some() || self.look(now_s, goal) {
            return Ok(Replan::Off);
        }
        let distance = goal.coords.norm();
        if distance <= self.planner.approach_m && distance > 1e-6 {
            let line = straight_to(goal);
            let need = self.planner.contact_m + APPROACH_EXTRA_CLEARANCE_M;
            let field = &g.field;
            // Straight when the scan shows the line clear, else round what it shows (a curb
            // between the robot and a goal on the sidewalk: back to the ramp).
            let way = if clearance_along(&line, field) >= need {
                Some(line)
            } else {
                route_to(
                    goal,
                    |p| field.distance_at(p.x, p.y),
                    need,
                    self.planner.clearance_target_m.max(need),
                    APPROACH_MARGIN_M,
                    APPROACH_MAX_DETOUR * distance + APPROACH_MARGIN_M,
                )
            };
            if let Some(line) = way {
                let already = self.current.as_ref().is_some_and(|c| c.source == ChoiceSource::Goal);
                self.track(g, line, CandidateId::new(0), ChoiceSource::Goal)?;
                return Ok(if already {
                    Replan::Kept
                } else {
                    Replan::Switched {
                        source: ChoiceSource::Goal,
                        scores: Vec::new(),
                        tracked_at: None,
                        advice_at: None,
                    }
                });
            }
        }
        let robot_from_odom = g.odom_from_robot.inverse();
        // With `drop_passed_picks`, a path whose rest ends behind the robot is neither tracked
        // nor advice: the robot has driven past its turn.
        let keep = |p: &Path2| !(self.planner.drop_passed_picks && ends_behind(p));
        let tracked = self.current.as_ref().and_then(|c| remaining(c, &robot_from_odom)).filter(|p| keep(p));
        let advice = self
            .advice
            .as_ref()
            .and_then(|c| remaining(c, &robot_from_odom).map(|p| (p, now_s - c.stamp_s)))
            .filter(|(p, _)| keep(p));
        let mut paths = g.paths.clone();
        let tracked_at = tracked.as_ref().map(|p| {
            paths.push(p.clone());
            paths.len() - 1
        });
        // With `score_pick_once`, while the pick itself is tracked it is scored as the tracked
        // path only (it still steers through the advice term).
        let pick_tracked = self.planner.score_pick_once
            && tracked.is_some()
            && self.current.as_ref().is_some_and(|c| c.source == ChoiceSource::Selector);
        let advice_at = advice.as_ref().filter(|_| !pick_tracked).map(|(p, _)| {
            paths.push(p.clone());
            paths.len() - 1
        });
        let field = &g.field;
        let scores = score_paths(
            &paths,
            goal,
            |p| field.interpolated_distance_at(p.x, p.y),
            tracked.as_ref(),
            advice.as_ref().map(|(path, age_s)| Advice { path, age_s: *age_s }),
            &self.planner.config(),
        )?;
        let mut scores = scores;
        if let Some(view) = g.walkable.as_ref().filter(|_| self.planner.walkable_weight > 0.0) {
            // The semantic term between the selector's answers: a path whose footprint the
            // walkable-ground model finds off the pavement costs up to `walkable_weight` metres
            // of progress (paths out of the camera's view are not judged).
            for (s, path) in scores.iter_mut().zip(&paths) {
                if let Some(w) = view.score(&g.odom_from_robot, path).walkable
                    && !s.rejected
                {
                    s.total -= self.planner.walkable_weight * (1.0 - w);
                }
            }
        }
        let Some(pick) = best(&scores) else { return Ok(Replan::Kept) };
        // The tracked path is kept while it is safe and within the margin of the best (ties
        // too: a new twin of it is no reason to switch).
        let margin = self.planner.switch_margin + 1e-9;
        if tracked_at.is_some_and(|t| !scores[t].rejected && scores[t].total >= scores[pick].total - margin) {
            return Ok(Replan::Kept);
        }
        let source = if Some(pick) == advice_at { ChoiceSource::Selector } else { ChoiceSource::Planner };
        let path = paths.swap_remove(pick);
        self.track(g, path, CandidateId::new(pick), source)?;
        Ok(Replan::Switched { source, scores, tracked_at, advice_at })
    }

    /// Tracks `path` (robot frame of `g`) from now on; the selector's advice stays.
    fn track(&mut self, g: &Generation, path: Path2, id: CandidateId, source: ChoiceSource) -> Result<(), HuskyError> {
        let choice = Choice { stamp_s: g.stamp_s, odom_from_robot: g.odom_from_robot, id, candidate: id, path, source };
        self.tracker.set_path(&choice.path, choice.odom_from_robot)?;
        self.current = Some(choice);
        Ok(())
    }
}

/// Whether `path` (robot frame) ends behind the robot.
fn ends_behind(path: &Path2) -> bool {
    path.last().is_some_and(|end| end.x < 0.0)
}

/// Waypoints every 0.5 m from the robot to `goal` (robot frame), the goal last.
fn straight_to(goal: Point2) -> Path2 {
    let d = goal.coords.norm();
    let n = (d / 0.5).ceil().max(1.0) as usize;
    Path2::new((1..=n).map(|i| Point2::from(goal.coords * (i as f64 / n as f64))).collect()).unwrap_or_default()
}

/// The nearest obstacle to the segments of `path` from the robot, sampled every 0.1 m, metres.
fn clearance_along(path: &Path2, field: &ObstacleField) -> f64 {
    let mut prev = Point2::origin();
    let mut nearest = f64::INFINITY;
    for &p in path.points() {
        let n = ((p - prev).norm() / 0.1).ceil().max(1.0) as usize;
        for k in 1..=n {
            let q = prev + (p - prev) * (k as f64 / n as f64);
            nearest = nearest.min(field.distance_at(q.x, q.y));
        }
        prev = p;
    }
    nearest
}

/// The part of `choice`'s path not yet passed, in the current robot frame: from the waypoint
/// after the one nearest to the robot. `None` when less than 1 m is left.
fn remaining(choice: &Choice, robot_from_odom: &Pose2) -> Option<Path2> {
    let current_from_choice = *robot_from_odom * choice.odom_from_robot;
    let pts: Vec<Point2> = choice.path.points().iter().map(|p| current_from_choice * *p).collect();
    let nearest =
        pts.iter().enumerate().min_by(|a, b| a.1.coords.norm().total_cmp(&b.1.coords.norm())).map(|(i, _)| i)?;
    // A nearest waypoint still ahead of the robot is kept.
    let from = if pts[nearest].x > 0.0 { nearest } else { nearest + 1 };
    let rest: Vec<Point2> = pts.get(from..)?.to_vec();
    let path = Path2::new(rest).ok()?;
    (path.len() >= 2 && path.with_start(Point2::origin()).length() >= 1.0).then_some(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_remaining_part_starts_past_the_robot() {
        let path = Path2::new((1..=10).map(|i| Point2::new(i as f64, 0.0)).collect()).unwrap();
        let choice = Choice::picked(path);
        // The robot has driven 3.5 m along it.
        let robot_from_odom = Pose2::new(3.5, 0.0, 0.0).inverse();
        let rest = remaining(&choice, &robot_from_odom).unwrap();
        assert!((rest.points()[0] - Point2::new(0.5, 0.0)).norm() < 1e-12, "{:?}", rest.points()[0]);
        assert_eq!(rest.len(), 7);
        // Near the end nothing worth tracking is left.
        assert!(remaining(&choice, &Pose2::new(9.5, 0.0, 0.0).inverse()).is_none());
    }

    #[test]
    fn the_straight_line_ends_at_the_goal_and_its_clearance_is_measured() {
        let line = straight_to(Point2::new(3.0, 4.0));
        assert_eq!(line.len(), 10);
        assert!((line.last().unwrap() - Point2::new(3.0, 4.0)).norm() < 1e-12);
        let mut field = ObstacleField::new(8.0, 0.1).unwrap();
        field.rebuild_from_points(&[Point2::new(1.5, 3.0)]);
        let c = clearance_along(&line, &field);
        assert!((0.3..0.8).contains(&c), "{c}");
    }
}

#[cfg(test)]
mod replan_tests {
    use std::sync::Arc;
    use std::time::Duration;

    use super::*;
    use crate::Profile;

    fn generation(paths: Vec<Path2>, obstacles: &[Point2]) -> Generation {
        let mut field = ObstacleField::new(16.0, 0.1).unwrap();
        field.rebuild_from_points(obstacles);
        Generation {
            stamp_s: 1.0,
            odom_from_robot: Pose2::IDENTITY,
            paths,
            field: Arc::new(field),
            generate_time: Duration::ZERO,
            walkable: None,
        }
    }

    fn bend(dy: f64) -> Path2 {
        Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64, dy * (i as f64 / 16.0).powi(2))).collect()).unwrap()
    }

    #[test]
    fn the_planner_takes_the_clear_path_towards_the_goal_and_the_pick_steers() {
        let mut c = Controller::new(&Profile::husky()).unwrap();
        let goal = Point2::new(30.0, 10.0);
        // A post straight ahead at 3 m: the straight path is out, the left bend leads on.
        let wall: Vec<Point2> = (-2..=2).map(|k| Point2::new(3.0, 0.1 * k as f64)).collect();
        let g = generation(vec![bend(0.0), bend(10.0), bend(-10.0)], &wall);
        let r = c.replan(&g, goal, 1.0).unwrap();
        assert!(matches!(r, Replan::Switched { source: ChoiceSource::Planner, .. }), "{r:?}");
        assert_eq!(c.current().map(|x| x.id.index()), Some(1));
        // The selector picked the right bend: fresh, it steers there.
        let pick = Choice {
            stamp_s: 1.0,
            odom_from_robot: Pose2::IDENTITY,
            id: CandidateId::new(0),
            candidate: CandidateId::new(2),
            path: bend(-10.0),
            source: ChoiceSource::Selector,
        };
        c.apply(&pick).unwrap();
        let g = generation(vec![bend(0.0), bend(10.0), bend(-10.0)], &wall);
        assert_eq!(c.replan(&g, goal, 1.5).unwrap(), Replan::Kept, "the pick is what is tracked");
        // Long after, the pick has faded and progress wins again.
        let r = c.replan(&g, goal, 60.0).unwrap();
        assert!(matches!(r, Replan::Switched { .. }), "{r:?}");
        assert_eq!(c.current().map(|x| x.path.clone()), Some(bend(10.0)));
    }

    #[test]
    fn a_pick_whose_rest_ends_behind_the_robot_is_dropped_when_the_profile_says_so() {
        // The pick turned right 2 m ahead of where it was asked; the robot has driven 3 m on,
        // so what is left of it ends 1 m behind, 6 m to the right.
        let turn = Path2::from_xy(&[(1.0, 0.0), (2.0, 0.0), (2.0, -2.0), (2.0, -4.0), (2.0, -6.0)]).unwrap();
        let pick = Choice {
            stamp_s: 1.0,
            odom_from_robot: Pose2::IDENTITY,
            id: CandidateId::new(0),
            candidate: CandidateId::new(0),
            path: turn,
            source: ChoiceSource::Selector,
        };
        let goal = Point2::new(30.0, -25.0);
        let ahead = |odom_from_robot: Pose2| {
            let mut g = generation(vec![bend(0.0)], &[]);
            g.odom_from_robot = odom_from_robot;
            g.stamp_s = 2.0;
            g
        };
        let moved = Pose2::new(3.0, 0.0, 0.0);
        for (drop, tracked_after) in [(false, Some(ChoiceSource::Selector)), (true, Some(ChoiceSource::Planner))] {
            let mut profile = Profile::husky();
            profile.planner.drop_passed_picks = drop;
            let mut c = Controller::new(&profile).unwrap();
            c.apply(&pick).unwrap();
            c.replan(&ahead(moved), goal, 2.0).unwrap();
            assert_eq!(c.current().map(|x| x.source), tracked_after, "drop_passed_picks = {drop}");
        }
        assert!(ends_behind(&Path2::from_xy(&[(1.0, 0.0), (-0.5, -3.0)]).unwrap()));
        assert!(!ends_behind(&bend(-10.0)));
    }

    #[test]
    fn with_score_pick_once_a_tracked_pick_is_not_scored_twice() {
        // The pick runs straight into a post 3 m ahead: tracked, it is rejected, and the
        // planner switches to the left bend. Scored once (tracked) or twice (tracked and advice).
        let pick = Choice {
            stamp_s: 1.0,
            odom_from_robot: Pose2::IDENTITY,
            id: CandidateId::new(0),
            candidate: CandidateId::new(0),
            path: bend(0.0),
            source: ChoiceSource::Selector,
        };
        let post: Vec<Point2> = (-2..=2).map(|k| Point2::new(3.0, 0.1 * k as f64)).collect();
        let goal = Point2::new(30.0, 10.0);
        for (once, scored) in [(false, 3), (true, 2)] {
            let mut profile = Profile::husky();
            profile.planner.score_pick_once = once;
            let mut c = Controller::new(&profile).unwrap();
            c.apply(&pick).unwrap();
            let r = c.replan(&generation(vec![bend(10.0)], &post), goal, 1.2).unwrap();
            let Replan::Switched { source, scores, tracked_at, advice_at } = r else { panic!("{r:?}") };
            assert_eq!(source, ChoiceSource::Planner, "score_pick_once = {once}");
            assert_eq!((scores.len(), tracked_at), (scored, Some(1)), "score_pick_once = {once}");
            assert_eq!(advice_at, (!once).then_some(2));
        }
    }

    #[test]
    fn near_the_goal_with_the_way_clear_it_heads_straight_there() {
        let mut c = Controller::new(&Profile::husky()).unwrap();
        let goal = Point2::new(4.0, -2.0);
        let g = generation(vec![bend(0.0)], &[]);
        let r = c.replan(&g, goal, 1.0).unwrap();
        assert!(matches!(r, Replan::Switched { source: ChoiceSource::Goal, .. }), "{r:?}");
        assert_eq!(c.current().and_then(|x| x.path.last()), Some(goal));
        assert_eq!(c.replan(&g, goal, 1.1).unwrap(), Replan::Kept);
        // A post on the line: the way round it.
        let mut c = Controller::new(&Profile::husky()).unwrap();
        let post = Point2::new(2.0, -1.0);
        let g = generation(vec![bend(0.0)], &[post]);
        let r = c.replan(&g, goal, 1.0).unwrap();
        assert!(matches!(r, Replan::Switched { source: ChoiceSource::Goal, .. }), "{r:?}");
        let way = c.current().unwrap().path.clone();
        assert!(way.points().iter().all(|p| (p - post).norm() > 0.5), "{:?}", way.points());
        // Walled in: the planner's paths again.
        let mut c = Controller::new(&Profile::husky()).unwrap();
        let ring: Vec<Point2> = (0..360)
            .map(|k| Point2::new(2.0 * (k as f64).to_radians().cos(), 2.0 * (k as f64).to_radians().sin()))
            .collect();
        let g = generation(vec![bend(0.0)], &ring);
        assert!(!matches!(c.replan(&g, goal, 1.0).unwrap(), Replan::Switched { source: ChoiceSource::Goal, .. }));
        // Planner off: nothing changes.
        let mut profile = Profile::husky();
        profile.planner.enabled = false;
        let mut c = Controller::new(&profile).unwrap();
        assert_eq!(c.replan(&g, goal, 1.0).unwrap(), Replan::Off);
        assert!(c.current().is_none());
    }
}
