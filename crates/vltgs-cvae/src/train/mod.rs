//! Training the MTG network on simulated frames (feature `train`): the dataset record, the
//! losses with their exact gradients, the loop state with checkpoints, and the validation figures.
//!
//! ```
//! use vltgs_core::{ClassTable, GridMap, Path2, Pose2, SemanticClass, Twist2};
//! use vltgs_cvae::train::{DistanceField, SampleSource, TrainConfig, Trainer, TrainingSample};
//! use vltgs_cvae::{MtgConfig, RangeImage};
//!
//! // One frame: open pavement, a wall 6 m ahead, one ground-truth path straight on.
//! let cfg = MtgConfig::tiny();
//! let image = RangeImage::new(3, 16, cfg.columns, vec![6.0; 3 * 16 * cfg.columns])?;
//! let map = GridMap::filled(0.1, Pose2::new(-4.0, -10.0, 0.0), 200, 200, SemanticClass::Sidewalk.id(), ClassTable::geometric())?;
//! let path = Path2::from_xy(&(1..=16).map(|i| (i as f64 * 0.6, 0.0)).collect::<Vec<_>>())?;
//! let source = SampleSource { scenario: "doc".into(), seed: 1, world_from_robot: Pose2::IDENTITY };
//! let sample = TrainingSample { image, velocities: vec![Twist2::new(0.8, 0.0); 10], map, paths: vec![path], source };
//! let field = DistanceField::from_map(&sample.map);
//!
//! let mut trainer = Trainer::new(TrainConfig::new(cfg))?;
//! let first = trainer.step(&[&sample], &[&field])?;
//! for _ in 0..5 {
//!     trainer.step(&[&sample], &[&field])?;
//! }
//! let later = trainer.step(&[&sample], &[&field])?;
//! assert!(later.total < first.total);
//! let generator = trainer.generator()?; // ready for inference or `save`
//! # let _ = generator;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod dataset;
mod eval;
mod field;
mod lidar;
mod loss;
mod report;
mod run;
mod sample;
mod trainer;

pub use eval::{
    EvalOptions, EvalReport, FramePaths, arc_points, best_straight_fan, evaluate, evaluate_constant,
    evaluate_generator, generate_all, generate_with_swaps, lidar_obstacles, mean_paths, point_contact, straight_fan,
    swap_partner,
};
pub use field::DistanceField;
pub use lidar::{OBSTACLE_CELL_M, OBSTACLE_HALF_EXTENT_M, cleared, frame_obstacles};
pub use loss::{
    CONTACT_MARGIN_M, CONTACT_SEGMENT_SAMPLES, DIVERSITY_SCALE_M, LossWeights, Matching, TRAVERSABILITY_FAR_M,
    TRAVERSABILITY_KNEE_M, WaypointTerms, average_hausdorff, contact_penalty, match_paths, traversability_penalty,
    waypoint_losses, waypoint_losses_with,
};
pub use report::{EvalRow, eval_markdown, evaluate_with_baselines};
pub use run::{LOSS_COLUMNS, LossHistory, RunFiles, StepProgress, TrainOverrides};
pub use sample::{SHARD_MAGIC, SampleSource, TrainingSample, decode_shard, encode_shard, read_dataset_dir};
pub use trainer::{Checkpoint, LossReport, TrainConfig, TrainState, Trainer};
