//! The paper's Table I on the simulator: VL-TGS against MTG, PIVOT-style and CoNVOI-style
//! baselines, and its two ablations, over the four benchmark scenarios of `vltgs-sim`.
//!
//! ```
//! use vltgs_eval::{BenchConfig, MethodSpec, Protocol, RandomStraight, SelectorKind, run_benchmark};
//! use vltgs_sim::{ScenarioKind, WorldConfig};
//!
//! // One frame of one flower-bed scene; the same random candidates, two selectors.
//! let config = BenchConfig {
//!     protocol: Protocol { scenarios: vec![ScenarioKind::FlowerBed], frames: 1, scenes: 1, ..Protocol::default() },
//!     methods: vec![
//!         MethodSpec::new("random (heuristic)", RandomStraight::default(), SelectorKind::Heuristic),
//!         MethodSpec::new("random (oracle)", RandomStraight::default(), SelectorKind::Oracle),
//!     ],
//!     selector: SelectorKind::Heuristic,
//!     vlm_model: None,
//!     figure_frame: 0,
//!     world: WorldConfig::default(),
//!     clearance: None,
//! };
//! // No method here uses the CVAE; a tiny random network stands in.
//! let cvae = vltgs_cvae::Generator::random(vltgs_cvae::MtgConfig::tiny(), 0)?;
//! let report = run_benchmark(&config, &cvae, None, &|_, _| {})?;
//! let h = report.cell("random (heuristic)", "flower_bed").unwrap();
//! let o = report.cell("random (oracle)", "flower_bed").unwrap();
//! assert_eq!((h.frames, o.frames), (1, 1));
//! assert!(o.traversability_pct.mean >= h.traversability_pct.mean); // the ceiling
//! println!("{}", vltgs_eval::markdown_table(&report));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Methods = a candidate generator + a selector, and a row says which
//! [`CandidateGenerator`]s: [`CvaeSingle`] (MTG), [`CvaePooled`] (VL-TGS: Algorithm 1's t = 2
//! pooling, dedup, goal ordering), [`RandomStraight`] (PIVOT-style, optional iterative refit),
//! [`ConvoiCells`] (CoNVOI-style numbered cells the LiDAR shows free, [`lidar_obstacles`]),
//! [`ConstantFan`] (the generator ablation's fixed fan). [`SelectorKind`]s: the heuristic
//! (closest to the goal), the oracle ([`oracle_pick`]: ground truth, the ceiling of selection)
//! and a VLM ([`VlmSetup`], e.g. `vltgs_vlm::HttpSelector`) shown [`annotated_image`]: the
//! paper's numbered overlay for line candidates, numbered marks for CoNVOI. Image rows offer
//! their selector only the candidates in the camera's view, numbered as drawn ([`offered`]),
//! as the live loop does. [`paper_methods`] is Table I's rows plus the ablation rows, each
//! named with its selector ([`row_name`]: `VL-TGS (heuristic)`, `VL-TGS (oracle)`).
//!
//! # No ground truth inside a method
//! Generators and selectors get an [`Observation`] (scans, image, odometry, goal); only the
//! oracle gets the [`GroundTruth`], and the harness scores with it.
//!
//! # Protocol ([`Protocol`], [`protocol`] module docs)
//! Four scenarios x 20 frames x 5 scenes x repetitions: a scene is a seed (below
//! [`TRAINING_SEED_START`], disjoint from the CVAE's training scenes), a frame is a pose along
//! the scene's reference path, a repetition asks every method again. Pooling uses a noisy
//! wheel/IMU odometry by default ([`OdometryModel`]). Each chosen path is scored by
//! [`score_path`]; a failed frame counts as the robot stopping ([`stopped_score`]).
//! [`BenchReport`] holds per scenario and method the frames, failures by cause, fallbacks, the
//! means over all frames and over the answered ones, the paper's improvement rates (only between
//! rows with the same selector, [`improvement_percent`]), both ablations and every per-frame
//! record; [`markdown_table`] lays it out like Table I, [`render_figure`] draws a scenario's
//! figure. The crate does no file I/O: the `vltgs bench-nav` command writes the files.
//!
//! # Scoring a VLM ([`vlm_eval`])
//! A fixed set of numbered overlays with known best answers ([`vlm_eval::make_set`]) and the
//! figures of any selector on it ([`vlm_eval::score_answers`]), beside the heuristic, the
//! oracle and a random selector: what `vltgs vlm-eval` runs.

mod bench;
mod convoi;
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
    CONVOI_PROMPT, Chosen, GroundTruth, SelectorKind, VlmSetup, annotated_image, choose, mark_ids, offered,
};
pub use spec::{BenchConfig, FigureData, MethodSpec, paper_methods, row_name};
pub use summary::{BenchReport, CANDIDATE_CEILING_TRAVERSABILITY, Cell, Failure, FrameRecord, Improvement, MethodInfo};
pub use table::markdown_table;
/// The one scoring of the workspace, from `vltgs-metrics`.
pub use vltgs_metrics::{SCORE_SAMPLES, Score, oracle_pick, score_path, stopped_score, traversability_over};
