//! The CoNVOI-style generator and the one LiDAR obstacle rule of the benchmark.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Path2, Point2, PointCloud};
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

/// CoNVOI-style candidates: points on rings `ring_m` ahead of the robot, `per_ring` bearings
/// spread over the camera's field of view (each jittered by up to a quarter of the spacing),
/// kept where the frame's newest LiDAR scan shows no obstacle within `clearance_m`
/// ([`lidar_obstacles`], the live loop's obstacle rule). These are the
/// numbered marks; a candidate is one mark, or two marks at least 1 m apart in range, joined to
/// the robot by straight lines nearest first. Candidates and marks are numbered in goal order
/// ([`CandidateSet::order_by_goal`]). Nothing checks the ground between marks: that is
/// the weakness the paper points out. Low obstacles (a curb, a flower bed's border below the
/// obstacle band) and ground the scan never reached count as free, as for a real CoNVOI.
#[derive(Debug, Clone)]
pub struct ConvoiCells {
    /// Ring distances, metres.
    pub ring_m: Vec<f64>,
    /// Bearings per ring.
    pub per_ring: usize,
    /// Free radius a mark needs, metres.
    pub clearance_m: f64,
}

impl Default for ConvoiCells {
    fn default() -> Self {
        ConvoiCells { ring_m: vec![4.0, 7.0, 10.0, 13.0], per_ring: 5, clearance_m: 0.3 }
    }
}

impl ConvoiCells {
    /// The marks the LiDAR shows obstacle-free, nearest ring first.
    pub fn marks(&self, obs: &Observation<'_>, rng: &mut ChaCha8Rng) -> Result<Vec<Point2>, EvalError> {
        let field = lidar_obstacles(obs)?;
        let half = 0.5 * obs.camera.model.intrinsics().hfov() * 0.85;
        let n = self.per_ring.max(1);
        let spacing = if n > 1 { 2.0 * half / (n - 1) as f64 } else { 0.0 };
        let mut marks = Vec::new();
        for &ring in &self.ring_m {
            for k in 0..n {
                let base = if n > 1 { -half + spacing * k as f64 } else { 0.0 };
                let jitter = if spacing > 0.0 { rng.random_range(-0.25..=0.25) * spacing } else { 0.0 };
                let b = (base + jitter).clamp(-half, half);
                let range = ring + rng.random_range(-0.5..=0.5);
                let p = Point2::new(range * b.cos(), range * b.sin());
                if field.distance_at(p.x, p.y) > self.clearance_m {
                    marks.push(p);
                }
            }
        }
        Ok(marks)
    }
}

impl CandidateGenerator for ConvoiCells {
    fn name(&self) -> String {
        "convoi-cells".into()
    }
    fn input(&self) -> &'static str {
        "I+L"
    }
    fn propose(&self, obs: &Observation<'_>, _: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        let marks = self.marks(obs, rng)?;
        let mut sequences: Vec<Vec<usize>> = (0..marks.len()).map(|a| vec![a]).collect();
        for a in 0..marks.len() {
            for b in 0..marks.len() {
                if marks[b].coords.norm() >= marks[a].coords.norm() + 1.0 {
                    sequences.push(vec![a, b]);
                }
            }
        }
        let paths =
            sequences.iter().map(|s| Path2::new(s.iter().map(|&i| marks[i]).collect())).collect::<Result<_, _>>()?;
        Ok(CandidateSet { paths, marks, sequences }.order_by_goal(&obs.goal))
    }
}
