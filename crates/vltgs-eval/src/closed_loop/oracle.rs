//! The closed-loop benchmark's ceiling: a selector that reads the simulator's ground truth.

use std::time::{Duration, Instant};

use vltgs_core::GridMap;
use vltgs_core::{CandidateId, Path2, Point2};
use vltgs_metrics::{MetricsError, point_polyline_distance, traversability};
use vltgs_sim::{MapSpec, World};
use vltgs_vlm::{Selection, VlmError};

use vltgs_husky::{FrameSelector, Prepared};

use super::{OracleRanking, progress_along};

/// **Ground truth, for the benchmark's ceiling only.** Picks, among the candidates drawn on the
/// camera image (the live loop's offer, numbered as drawn), the one that gets furthest along
/// the human-like reference route from the robot's pose at the least cost: its end's progress
/// along the route, less twice its end's distance from the route and [`OFF_WALKABLE_COST`]
/// times its metres off semantically traversable ground ([`progress_pick`], by default; the
/// rankings of [`OracleRanking`] are the others). Ranking traversability first
/// ([`route_pick`], the default until 24 December) kept a path wholly on walkable ground over
/// one turning the route's corner across a metre of grass, into a dead end (corner seed 12:
/// 110 s, against 34 s ranking in one cost). Ranking by Fréchet distance alone (Table I's
/// [`vltgs_metrics::oracle_pick`]) prefers a short path that hugs the route's first metres
/// over one that follows it round a corner, and in closed loop did not arrive. It uses the
/// simulator's semantic map and route planner; no robot has either, and rows that use it say
/// "oracle".
///
/// It reads the prepared frame's odometry pose as the world pose, which holds for
/// [`vltgs_husky::sim::SimRobot`] (its odometry frame is the world frame).
#[derive(Debug, Clone)]
pub struct GroundTruthOracle {
    world: World,
    spec: MapSpec,
    ranking: OracleRanking,
}

impl GroundTruthOracle {
    /// The oracle of `world` (a copy of the world the robot drives in, goal included), scoring
    /// on the benchmark's robot-frame maps ([`MapSpec::default`]).
    pub fn new(world: World) -> Self {
        GroundTruthOracle { world, spec: MapSpec::default(), ranking: OracleRanking::default() }
    }

    /// Ranks by `ranking` ([`OracleRanking::Progress`] by default).
    pub fn with_ranking(mut self, ranking: OracleRanking) -> Self {
        self.ranking = ranking;
        self
    }

    /// Who chose, as the rows name it.
    pub fn name(&self) -> String {
        "oracle (ground truth)".into()
    }
}

fn truth_error(what: &str, e: impl std::fmt::Display) -> VlmError {
    VlmError::InvalidQuery { reason: format!("the ground-truth oracle has no {what}: {e}") }
}

impl FrameSelector for GroundTruthOracle {
    fn select_frame(&self, prepared: &Prepared, _budget: Duration) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let world_from_robot = prepared.odom_from_robot;
        let map = self.world.semantic_map(&world_from_robot, &self.spec).map_err(|e| truth_error("map", e))?;
        let route = self
            .world
            .reference_path_world(&world_from_robot.translation())
            .map_err(|e| truth_error("reference route", e))?;
        let robot_from_world = world_from_robot.inverse();
        // The route starts at the robot; scored paths exclude the origin.
        let reference: Vec<Point2> = route.iter().skip(1).map(|p| robot_from_world.transform_point(p)).collect();
        let reference = Path2::new(reference).map_err(|e| truth_error("reference route from here", e))?;
        let offered: Vec<Path2> = prepared.shown.iter().map(|&k| prepared.candidates[k].path.clone()).collect();
        let pick = match self.ranking {
            OracleRanking::Route => route_pick(&offered, &reference, &map),
            OracleRanking::Progress => progress_pick(&offered, &reference, &map),
            OracleRanking::Frechet => vltgs_metrics::oracle_pick(&offered, &reference, &map),
        };
        let pick = pick
            .map_err(|e| truth_error("score", e))?
            .ok_or_else(|| VlmError::InvalidQuery { reason: "no candidate trajectories".into() })?;
        Ok(Selection {
            id: CandidateId::new(pick),
            raw_answer: String::new(),
            latency: start.elapsed(),
            provider: self.name(),
            reasoning: Some(
                match self.ranking {
                    OracleRanking::Route => "ground-truth traversability, then progress along the reference route",
                    OracleRanking::Progress => {
                        "progress along the reference route less the metres off it and off ground-truth walkable ground"
                    }
                    OracleRanking::Frechet => {
                        "highest ground-truth traversability, then Fréchet to the reference route"
                    }
                }
                .into(),
            ),
            usage: None,
        })
    }
}

/// Candidates this close to the best semantic traversability (a share of waypoints) count as
/// equally good, and progress along the route decides between them.
pub const TRAVERSABILITY_TOLERANCE: f64 = 0.05;

/// The index of the candidate [`GroundTruthOracle`] picks among `candidates` (robot frame),
/// given the reference route from the robot (`reference`, robot frame, origin excluded) and the
/// semantic map; `None` without candidates.
///
/// # Errors
/// An empty candidate path, a map the metrics refuse.
pub fn route_pick(candidates: &[Path2], reference: &Path2, map: &GridMap) -> Result<Option<usize>, MetricsError> {
    let route = from_robot(reference);
    let scored = candidates.iter().map(|path| trav_and_along(path, &route, map)).collect::<Result<Vec<_>, _>>()?;
    let best_trav = scored.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    Ok(scored
        .iter()
        .enumerate()
        .filter(|(_, s)| s.0 >= best_trav - TRAVERSABILITY_TOLERANCE)
        .fold(None::<(usize, f64)>, |b, (i, s)| match b {
            Some((_, a)) if a >= s.1 => b,
            _ => Some((i, s.1)),
        })
        .map(|(i, _)| i))
}

/// The route from the robot, its origin first (`reference` excludes it).
fn from_robot(reference: &Path2) -> Vec<Point2> {
    std::iter::once(Point2::origin()).chain(reference.points().iter().copied()).collect()
}

/// What both rankings read of `path`: its semantic traversability, and how far its end lies
/// along `route` less twice its end's distance from it.
fn trav_and_along(path: &Path2, route: &[Point2], map: &GridMap) -> Result<(f64, f64), MetricsError> {
    let trav = traversability(path, map)?;
    let end = path.last().ok_or(MetricsError::EmptyPath { which: "candidate" })?;
    Ok((trav, progress_along(route, &end) - 2.0 * point_polyline_distance(&end, route)))
}

/// What a metre of path off semantically traversable ground costs in [`progress_pick`], in
/// metres of progress along the route: a lawn shortcut must gain four times its length.
pub const OFF_WALKABLE_COST: f64 = 4.0;

/// The index of the candidate with the most progress along the route from the robot
/// (`reference`, robot frame, origin excluded), less twice its end's distance from the route and
/// [`OFF_WALKABLE_COST`] times its metres off walkable ground (the share of its waypoints off
/// it times its length); `None` without candidates.
///
/// # Errors
/// An empty candidate path, a map the metrics refuse.
pub fn progress_pick(candidates: &[Path2], reference: &Path2, map: &GridMap) -> Result<Option<usize>, MetricsError> {
    let route = from_robot(reference);
    let mut best: Option<(usize, f64)> = None;
    for (i, path) in candidates.iter().enumerate() {
        let (trav, along) = trav_and_along(path, &route, map)?;
        let length = (path.points()[0] - Point2::origin()).norm() + path.length();
        let score = along - OFF_WALKABLE_COST * (1.0 - trav) * length;
        if best.is_none_or(|(_, b)| score > b) {
            best = Some((i, score));
        }
    }
    Ok(best.map(|(i, _)| i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2, SemanticClass};

    /// 20 m x 20 m of sidewalk round the robot at 0.1 m, grass on the cells `grass(i, j)`
    /// picks (i along x, j along y, from the corner at (-10, -10)).
    fn sidewalk_with_grass(grass: impl Fn(usize, usize) -> bool) -> GridMap {
        let origin = Pose2::new(-10.0, -10.0, 0.0);
        let mut map =
            GridMap::filled(0.1, origin, 200, 200, SemanticClass::Sidewalk.id(), ClassTable::semantic()).unwrap();
        for j in 0..200 {
            for i in 0..200 {
                if grass(i, j) {
                    map.set(i, j, SemanticClass::Grass.id());
                }
            }
        }
        map
    }

    #[test]
    fn the_pick_follows_the_route_round_its_corner_on_walkable_ground() {
        // All sidewalk but a grass strip at y < -2.
        let map = sidewalk_with_grass(|_, j| j < 80);
        // The route goes 2 m ahead, then left.
        let reference = Path2::from_xy(&[(1.0, 0.0), (2.0, 0.0), (2.0, 2.0), (2.0, 6.0)]).unwrap();
        let straight = Path2::from_xy(&[(2.0, 0.0), (4.0, 0.0), (8.0, 0.0)]).unwrap();
        let left = Path2::from_xy(&[(1.5, 0.5), (2.0, 2.0), (2.0, 5.0)]).unwrap();
        let right = Path2::from_xy(&[(1.5, -1.5), (2.0, -3.0), (2.0, -6.0)]).unwrap();
        let pick = route_pick(&[straight.clone(), right.clone(), left.clone()], &reference, &map).unwrap();
        assert_eq!(pick, Some(2));
        // Off the walkable ground loses whatever its progress.
        let grass_left = Path2::from_xy(&[(1.5, -2.5), (2.0, -2.5), (2.0, 6.0)]).unwrap();
        assert_eq!(route_pick(&[grass_left, straight], &reference, &map).unwrap(), Some(1));
        assert_eq!(route_pick(&[], &reference, &map).unwrap(), None);
    }

    #[test]
    fn progress_ranking_turns_the_corner_over_a_short_stretch_of_grass_rather_than_go_back() {
        // Sidewalk everywhere but a grass strip 0.5 m wide across the way ahead (x in 1.5..2);
        // the route goes 3 m ahead, then left.
        let strip = |i: usize| (115..120).contains(&i);
        let map = sidewalk_with_grass(|i, _| strip(i));
        let reference = Path2::from_xy(&[(1.0, 0.0), (3.0, 0.0), (3.0, 3.0), (3.0, 8.0)]).unwrap();
        let onward: Vec<(f64, f64)> =
            (1..=8).map(|i| f64::from(i) * 0.5).map(|x| (x.min(3.0), (x - 3.0).max(0.0) * 4.0)).collect();
        let onward = Path2::from_xy(&onward).unwrap();
        let back: Vec<(f64, f64)> = (1..=8).map(|i| (-f64::from(i) * 0.5, 0.0)).collect();
        let back = Path2::from_xy(&back).unwrap();
        let candidates = [back.clone(), onward.clone()];
        // Traversability first keeps the walkable way back; one cost turns the corner.
        assert_eq!(route_pick(&candidates, &reference, &map).unwrap(), Some(0));
        assert_eq!(progress_pick(&candidates, &reference, &map).unwrap(), Some(1));
        // A long way over grass does not pay for its progress.
        let lawn: Vec<(f64, f64)> = (1..=8).map(|i| (f64::from(i) * 0.5, 0.0)).collect();
        let grass = sidewalk_with_grass(|i, j| strip(i) || (i >= 100 && (95..105).contains(&j)));
        let short_on_walk = Path2::from_xy(&[(0.0, 0.5), (0.0, 1.0)]).unwrap();
        let lawn = Path2::from_xy(&lawn).unwrap();
        assert_eq!(progress_pick(&[lawn, short_on_walk], &reference, &grass).unwrap(), Some(1));
        assert_eq!(progress_pick(&[], &reference, &map).unwrap(), None);
    }
}
