//! The paper's Table I on the simulator: VL-TGS against MTG, PIVOT-style and CoNVOI-style
//! baselines, and its two ablations, over the four benchmark scenarios of `vltgs-sim`.
//!
//! ```
//! use vltgs_eval::{BenchConfig, MethodSpec, Protocol, RandomStraight, SelectorKind, run_benchmark};
//! use vltgs_sim::{ScenarioKind, WorldConfig};
//!
//! // One frame of one flower-bed scene; the same random candidates, two selectors.
//! let config = BenchConfig {
//!     protocol: Protocol { scenarios: vec![ScenarioKind::FlowerBed], frames: 1, repetitions: 1, ..Protocol::default() },
//!     methods: vec![
//!         MethodSpec::new("random / heuristic", RandomStraight::default(), SelectorKind::Heuristic),
//!         MethodSpec::new("random / oracle", RandomStraight::default(), SelectorKind::Oracle),
//!     ],
//!     selector: SelectorKind::Oracle,
//!     figure_frame: 0,
//!     world: WorldConfig::default(),
//! };
//! // No method here uses the CVAE; a tiny random network stands in.
//! let cvae = vltgs_cvae::Generator::random(vltgs_cvae::MtgConfig::tiny(), 0)?;
//! let report = run_benchmark(&config, &cvae, None, &|_, _| {})?;
//! let h = report.cell("random / heuristic", "flower_bed").unwrap();
//! let o = report.cell("random / oracle", "flower_bed").unwrap();
//! assert_eq!((h.n, o.n), (1, 1));
//! assert!(o.traversability_pct.mean >= h.traversability_pct.mean); // the ceiling
//! println!("{}", vltgs_eval::markdown_table(&report));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Methods = a candidate generator + a selector
//! [`CandidateGenerator`]s: [`CvaeSingle`] (MTG), [`CvaePooled`] (VL-TGS: Algorithm 1's t = 2
//! pooling, dedup, goal ordering), [`RandomStraight`] (PIVOT-style, optional iterative refit),
//! [`ConvoiCells`] (CoNVOI-style numbered free cells). [`SelectorKind`]s: the heuristic (closest
//! to the goal), the oracle (ground-truth semantic traversability: the ceiling of selection) and
//! a VLM ([`VlmSetup`], e.g. `vltgs_vlm::HttpSelector`) shown [`annotated_image`]: the paper's
//! numbered overlay for line candidates, numbered marks for CoNVOI. [`paper_methods`] is Table
//! I's rows plus the ablation rows.
//!
//! # Protocol ([`Protocol`], [`protocol`] module docs)
//! Four scenarios x 20 frames x 5 repetitions: a repetition is a scene seed (below
//! [`TRAINING_SEED_START`], disjoint from the CVAE's training scenes), a frame is a pose along the
//! scene's reference path. Each chosen path is scored by [`score_path`]: semantic traversability
//! and Fréchet distance to the reference path over the same arc length. [`BenchReport`] holds
//! mean ± std per scenario and method, the paper's improvement rates
//! ([`improvement_percent`]), both ablations and every per-frame record;
//! [`markdown_table`] lays it out like Table I, [`render_figure`] draws a scenario's figure.
//! The crate does no file I/O: the `vltgs bench-nav` command writes the files.
//!
//! # Scoring a VLM ([`vlm_eval`])
//! A fixed set of numbered overlays with known best answers ([`vlm_eval::make_set`]) and the
//! figures of any selector on it ([`vlm_eval::score_answers`]), beside the heuristic, the
//! oracle and a random selector: what `vltgs vlm-eval` runs.

mod bench;
mod error;
mod figure;
mod methods;
pub mod protocol;
mod score;
mod select;
mod table;
pub mod vlm_eval;

pub use bench::{
    BenchConfig, BenchReport, CANDIDATE_CEILING_TRAVERSABILITY, Cell, FigureData, FrameRecord, Improvement, MethodInfo,
    MethodSpec, paper_methods, run_benchmark,
};
pub use error::EvalError;
pub use figure::{REFERENCE_COLOUR, method_colour, render_figure};
pub use methods::{
    CandidateGenerator, CandidateSet, ConvoiCells, CvaeOutputs, CvaePooled, CvaeSingle, RandomStraight, goal_distance,
    join_marks,
};
pub use protocol::{EvalFrame, LOOK_AHEAD_M, PastGeneration, Protocol, TRAINING_SEED_START, scene_frame, scene_frames};
pub use score::{Better, SCORE_SAMPLES, Score, Summary, improvement_percent, score_path, traversability_over};
pub use select::{CONVOI_PROMPT, Chosen, SelectorKind, VlmSetup, annotated_image, camera_model, choose, mark_ids};
pub use table::markdown_table;
