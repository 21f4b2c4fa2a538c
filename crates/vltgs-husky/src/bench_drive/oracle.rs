//! The closed-loop benchmark's ceiling: a selector that reads the simulator's ground truth.

use std::time::{Duration, Instant};

use vltgs_core::{CandidateId, Path2, Point2};
use vltgs_metrics::oracle_pick;
use vltgs_sim::{MapSpec, World};
use vltgs_vlm::{Selection, VlmError};

use crate::perception::Prepared;
use crate::runner::FrameSelector;

/// **Ground truth, for the benchmark's ceiling only.** Picks, among the candidates drawn on the
/// camera image (the live loop's offer, numbered as drawn), the one the benchmark's oracle ranks
/// first ([`vltgs_metrics::oracle_pick`]: semantic traversability, then Fréchet distance to the
/// human-like reference route from the robot's pose), using the simulator's semantic map and
/// route planner. No robot has either; rows that use it say "oracle".
///
/// It reads the prepared frame's odometry pose as the world pose, which holds for
/// [`crate::sim::SimRobot`] (its odometry frame is the world frame).
#[derive(Debug, Clone)]
pub struct GroundTruthOracle {
    world: World,
    spec: MapSpec,
}

impl GroundTruthOracle {
    /// The oracle of `world` (a copy of the world the robot drives in, goal included), scoring
    /// on the benchmark's robot-frame maps ([`MapSpec::default`]).
    pub fn new(world: World) -> Self {
        GroundTruthOracle { world, spec: MapSpec::default() }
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
        let pick = oracle_pick(&offered, &reference, &map)
            .map_err(|e| truth_error("score", e))?
            .ok_or_else(|| VlmError::InvalidQuery { reason: "no candidate trajectories".into() })?;
        Ok(Selection {
            id: CandidateId::new(pick),
            raw_answer: String::new(),
            latency: start.elapsed(),
            provider: self.name(),
            reasoning: Some("highest ground-truth traversability, then Fréchet to the reference route".into()),
            usage: None,
        })
    }
}
