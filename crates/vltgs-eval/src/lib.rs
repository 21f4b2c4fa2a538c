#![doc = include_str!("../README.md")]

mod bench;
pub mod closed_loop;
mod convoi;
pub mod demo;
mod error;
mod figure;
mod methods;
mod observation;
pub mod protocol;
mod score;
mod select;
mod spec;
mod summary;
mod table;
pub mod vlm_eval;

pub use bench::{STOP_HORIZON_M, run_benchmark};
pub use convoi::{ConvoiCells, OBSTACLE_FIELD_HALF_EXTENT_M, lidar_obstacles, lidar_obstacles_of};
pub use error::EvalError;
pub use figure::{REFERENCE_COLOUR, method_colour, render_figure};
pub use methods::{
    CandidateGenerator, CandidateSet, ConstantFan, CvaeOutputs, CvaePooled, CvaeSingle, RandomStraight, goal_distance,
    join_marks,
};
pub use observation::{Observation, OdometryModel, OdometryNoise, PastGeneration};
pub use protocol::{EvalFrame, LOOK_AHEAD_M, Protocol, TRAINING_SEED_START, scene_frame, scene_frames};
pub use score::{Better, Summary, improvement_percent};
pub use select::{
    CONVOI_PROMPT, Chosen, GroundTruth, SelectorKind, Selectors, VlmSetup, annotated_image, choose, mark_ids, offered,
};
pub use spec::{BenchConfig, FigureData, MethodSpec, paper_methods, row_name};
pub use summary::{
    BenchReport, CANDIDATE_CEILING_TRAVERSABILITY, Cell, FrameFailure, FrameRecord, Improvement, MethodInfo,
};
pub use table::markdown_table;
/// The one scoring of the workspace, from `vltgs-metrics`.
pub use vltgs_metrics::{PathScore, SCORE_SAMPLES, oracle_pick, score_path, stopped_score, traversability_over};
