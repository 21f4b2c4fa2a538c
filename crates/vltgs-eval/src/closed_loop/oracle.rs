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
/// camera image (the live loop's offer, numbered as drawn), the one that keeps to semantically
/// traversable ground and gets furthest along the remaining route: among the candidates within
/// [`TRAVERSABILITY_TOLERANCE`] of the best traversability, the one whose end lies furthest
/// along the human-like reference route from the robot's pose, less twice its distance from
/// that route. Ranking by Fréchet distance alone (Table I's [`vltgs_metrics::oracle_pick`])
/// prefers a short path that hugs the route's first metres over one that follows it round a
/// corner, and in closed loop did not arrive. It uses the simulator's semantic map and route
/// planner; no robot has either, and rows that use it say "oracle".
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
        GroundTruthOracle { world, spec: MapSpec::default(), ranking: OracleRanking::Route }
    }

    /// Ranks by `ranking` ([`OracleRanking::Route`] by default).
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
    let route: Vec<Point2> = std::iter::once(Point2::origin()).chain(reference.points().iter().copied()).collect();
    let mut scored = Vec::with_capacity(candidates.len());
    for path in candidates {
        let trav = traversability(path, map)?;
        let end = path.last().ok_or(MetricsError::EmptyPath { which: "candidate" })?;
        let along = progress_along(&route, &end) - 2.0 * point_polyline_distance(&end, &route);
        scored.push((trav, along));
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2, SemanticClass};

    #[test]
    fn the_pick_follows_the_route_round_its_corner_on_walkable_ground() {
        // All sidewalk but a grass strip at y < -2.
        let origin = Pose2::new(-10.0, -10.0, 0.0);
        let mut map =
            GridMap::filled(0.1, origin, 200, 200, SemanticClass::Sidewalk.id(), ClassTable::semantic()).unwrap();
        for j in 0..80 {
            for i in 0..200 {
                map.set(i, j, SemanticClass::Grass.id());
            }
        }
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
}
