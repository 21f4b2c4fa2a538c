//! What the robot's LiDAR shows in each validation frame, for scoring the generator *with* the
//! LiDAR clearance step of `vltgs-candidates` ([`vltgs_candidates::keep_clear`]) that the live
//! loop runs after the network.
//!
//! A dataset frame stores the network's input (the range image), not the point cloud, so the
//! scans are regenerated from the frame's scene: the recipe is deterministic, and every
//! regenerated frame is checked against the stored range image before it is used. The
//! obstacles are the live loop's rule (`vltgs_dwa::ObstacleField::rebuild_from_cloud` with the
//! Husky's height band, at the scene's LiDAR mount, levelled): only what a robot has, no map.

use std::collections::BTreeMap;

use rayon::prelude::*;
use vltgs_candidates::{ClearanceConfig, keep_clear};
use vltgs_core::{Path2, Point2};
use vltgs_dwa::{DwaConfig, ObstacleField, StepFilter};
use vltgs_sim::{FrameOptions, World};

use super::dataset::{DatasetSpec, scene_world};
use super::sample::TrainingSample;
use crate::{CvaeError, RangeImage, RangeImageConfig};

/// Half the side of the obstacle square around the robot, metres: beyond the 12 m reach of a
/// generated path plus its clearance.
pub const OBSTACLE_HALF_EXTENT_M: f64 = 16.0;
/// Cell size of the obstacle distance field, metres.
pub const OBSTACLE_CELL_M: f64 = 0.1;

/// The obstacle points (robot frame, metres) of each frame's newest scan, regenerated from its
/// scene. Each scene is tried with the training recipe and then with the open-scenes recipe
/// (`vltgs dataset --open-scenes`); a frame that neither reproduces (within 2 cm on 99 % of its
/// range-image cells) is an error naming it.
pub fn frame_obstacles(samples: &[TrainingSample]) -> Result<Vec<Vec<Point2>>, CvaeError> {
    let mut scenes: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, s) in samples.iter().enumerate() {
        scenes.entry(s.source.seed).or_default().push(i);
    }
    let per_scene: Vec<Result<SceneObstacles, CvaeError>> =
        scenes.into_par_iter().map(|(seed, frames)| scene_obstacles(seed, &frames, samples)).collect();
    let mut out = vec![Vec::new(); samples.len()];
    for scene in per_scene {
        for (i, points) in scene? {
            out[i] = points;
        }
    }
    Ok(out)
}

/// `(frame index, obstacle points)` of one scene's frames.
type SceneObstacles = Vec<(usize, Vec<Point2>)>;

fn scene_obstacles(seed: u64, frames: &[usize], samples: &[TrainingSample]) -> Result<SceneObstacles, CvaeError> {
    let mut tried = Vec::new();
    for spec in [DatasetSpec::default(), DatasetSpec::open_scenes()] {
        let (world, _) = scene_world(seed, &spec)?;
        let mut out = Vec::with_capacity(frames.len());
        let mut mismatch = None;
        for &i in frames {
            match frame_points(&world, &spec, &samples[i])? {
                Ok(points) => out.push((i, points)),
                Err(share) => {
                    mismatch = Some((i, share));
                    break;
                }
            }
        }
        match mismatch {
            None => return Ok(out),
            Some(m) => tried.push(m),
        }
    }
    let (i, share) = tried[0];
    let s = &samples[i].source;
    Err(CvaeError::Dataset(format!(
        "frame {i} ({} scene {}) is not reproduced by the dataset recipe ({:.1} % of its range-image cells differ): \
         its LiDAR obstacles cannot be regenerated",
        s.scenario,
        s.seed,
        100.0 * share
    )))
}

/// The frame's obstacle points, or the share of range-image cells that differ from the stored
/// image when the scene does not reproduce it.
fn frame_points(
    world: &World,
    spec: &DatasetSpec,
    sample: &TrainingSample,
) -> Result<Result<Vec<Point2>, f64>, CvaeError> {
    let sim = |e: vltgs_sim::SimError| CvaeError::Dataset(format!("scene {}: {e}", sample.source.seed));
    let opts = FrameOptions { map: spec.map, image: false, reference_path: false };
    let frame = world.frame(sample.source.world_from_robot, &sample.velocities, 0.0, &opts).map_err(sim)?;
    let clouds: Vec<_> = frame.scans.iter().map(|s| s.cloud.clone()).collect();
    let image = RangeImage::from_scans(&clouds, &RangeImageConfig::vlp16())?;
    if image.data().len() != sample.image.data().len() {
        return Ok(Err(1.0));
    }
    let differ = image.data().iter().zip(sample.image.data()).filter(|(a, b)| (*a - *b).abs() > 0.02).count();
    let share = differ as f64 / image.data().len().max(1) as f64;
    if share > 0.01 {
        return Ok(Err(share));
    }
    let lidar = &frame.lidar;
    let config = DwaConfig::husky();
    let [pitch, roll] = lidar.robot_from_lidar_pitch_roll;
    let mut filter = config.lidar.mounted(lidar.robot_from_lidar(), lidar.robot_from_lidar_xyz[2], [roll, pitch]);
    // The height band only: the shipped weights and the published offline tables were made
    // before the loop's step detector (docs/BENCHMARK.md, Table II), and are kept comparable.
    filter.steps = StepFilter::OFF;
    let mut field = obstacle_field()?;
    if let Some(scan) = frame.scans.last() {
        field.rebuild_from_cloud(&scan.cloud, &filter, &config.footprint);
    }
    Ok(Ok(field.points().to_vec()))
}

fn obstacle_field() -> Result<ObstacleField, CvaeError> {
    ObstacleField::new(OBSTACLE_HALF_EXTENT_M, OBSTACLE_CELL_M).map_err(|e| CvaeError::Dataset(e.to_string()))
}

/// `generated[i]` kept clear of `obstacles[i]` ([`keep_clear`] on the distance field of the
/// points), frame by frame.
pub fn cleared(
    generated: &[Vec<Path2>],
    obstacles: &[Vec<Point2>],
    config: &ClearanceConfig,
) -> Result<Vec<Vec<Path2>>, CvaeError> {
    if generated.len() != obstacles.len() {
        return Err(CvaeError::BatchMismatch { frames: obstacles.len(), velocities: generated.len() });
    }
    generated
        .par_iter()
        .zip(obstacles)
        .map(|(paths, points)| {
            let mut field = obstacle_field()?;
            field.rebuild_from_points(points);
            keep_clear(paths, |p| field.interpolated_distance_at(p.x, p.y), config)
                .map(|c| c.paths)
                .map_err(|e| CvaeError::Dataset(format!("LiDAR clearance: {e}")))
        })
        .collect()
}
