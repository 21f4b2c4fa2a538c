//! The CoNVOI-style generator and the one LiDAR obstacle rule of the benchmark.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vltgs_candidates::marks::{MarkRings, mark_paths};
use vltgs_core::{Point2, PointCloud};
use vltgs_dwa::{DwaConfig, ObstacleField, StepFilter};
use vltgs_sim::Vlp16;

use crate::methods::{CandidateGenerator, CandidateSet, CvaeOutputs};
use crate::{EvalError, Observation};

/// Half the side of the square around the robot that [`lidar_obstacles`] covers, metres
/// (CoNVOI's farthest ring is 13.5 m).
pub const OBSTACLE_FIELD_HALF_EXTENT_M: f64 = 16.0;

/// The obstacles the frame's newest LiDAR scan shows, robot frame: the live loop's rule
/// ([`vltgs_dwa::ObstacleField::rebuild_from_cloud`] with the Husky's height band,
/// `DwaConfig::husky().lidar`, at the frame's LiDAR mount), on a 0.1 m grid. Every method
/// that needs obstacles uses this.
pub fn lidar_obstacles(obs: &Observation<'_>) -> Result<ObstacleField, EvalError> {
    lidar_obstacles_of(obs.scans.last().map(|s| &s.cloud), obs.lidar)
}

/// [`lidar_obstacles`] of one scan (`None`: an empty field) from a LiDAR mounted as `lidar`
/// (levelled by its pitch and roll).
pub fn lidar_obstacles_of(cloud: Option<&PointCloud>, lidar: &Vlp16) -> Result<ObstacleField, EvalError> {
    let config = DwaConfig::husky();
    let [pitch, roll] = lidar.robot_from_lidar_pitch_roll;
    let mut filter = config.lidar.mounted(lidar.robot_from_lidar(), lidar.robot_from_lidar_xyz[2], [roll, pitch]);
    // The height band only: the shipped weights and the published offline tables were made
    // before the loop's step detector (docs/BENCHMARK.md, Table II), and are kept comparable.
    filter.steps = StepFilter::OFF;
    let mut field = ObstacleField::new(OBSTACLE_FIELD_HALF_EXTENT_M, 0.1)?;
    if let Some(cloud) = cloud {
        field.rebuild_from_cloud(cloud, &filter, &config.footprint);
    }
    Ok(field)
}

/// CoNVOI-style candidates ([`vltgs_candidates::marks`], the same placement as Table II's
/// CoNVOI row): points on rings `ring_m` ahead of the robot, `per_ring` bearings spread over
/// the camera's field of view (each jittered by up to a quarter of the spacing), kept where the
/// frame's newest LiDAR scan shows no obstacle within `clearance_m` ([`lidar_obstacles`], the
/// live loop's obstacle rule). These are the numbered marks; a candidate is one mark, or two
/// marks at least 1 m apart in range, joined to the robot by straight lines nearest first.
/// Candidates and marks are numbered in goal order ([`CandidateSet::order_by_goal`]). Nothing
/// checks the ground between marks: that is the weakness the paper points out. Low obstacles
/// (a curb, a flower bed's border below the obstacle band) and ground the scan never reached
/// count as free, as for a real CoNVOI.
pub type ConvoiCells = MarkRings;

/// The marks of `rings` the frame's LiDAR shows obstacle-free, nearest ring first.
fn marks(rings: &ConvoiCells, obs: &Observation<'_>, rng: &mut ChaCha8Rng) -> Result<Vec<Point2>, EvalError> {
    let field = lidar_obstacles(obs)?;
    Ok(rings.marks(
        obs.camera.model.intrinsics().hfov(),
        |p| field.distance_at(p.x, p.y),
        |lo, hi| rng.random_range(lo..=hi),
    ))
}

impl CandidateGenerator for ConvoiCells {
    fn name(&self) -> String {
        "convoi-cells".into()
    }
    fn input(&self) -> &'static str {
        "I+L"
    }
    fn propose(&self, obs: &Observation<'_>, _: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        let marks = marks(self, obs, rng)?;
        let (paths, sequences) = mark_paths(&marks)?;
        Ok(CandidateSet { paths, marks, sequences }.order_by_goal(&obs.goal))
    }
}
