//! VL-TGS for wheeled robots: one dependency for the whole system.
//!
//! This facade re-exports the vltgs crates under short names; the `vltgs` command-line tool
//! is the `vltgs-cli` package (`cargo install vltgs-cli`, `vltgs --help`). Depend on a single
//! crate instead (e.g. `vltgs-metrics`) to pull only what it needs.
//!
//! ```
//! use vltgs::core::Path2;
//!
//! let human = Path2::from_xy(&[(0.0, 0.0), (5.0, 0.0), (10.0, 1.0)])?;
//! let robot = Path2::from_xy(&[(0.0, 0.0), (5.0, 0.5), (10.0, 1.0)])?;
//! let d = vltgs::metrics::frechet(&human, &robot)?;
//! assert!(d > 0.0 && d <= 0.5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`core`] | `vltgs-core` | paths, poses, twists, point clouds, grid maps, GPS, candidate ids, the one camera model, grid A* and exact distance transform |
//! | [`metrics`] | `vltgs-metrics` | Fréchet, Hausdorff, traversability |
//! | [`sim`] | `vltgs-sim` | procedural campus scenes, VLP-16, camera, ground truth |
//! | [`io`] | `vltgs-io` | ROS 2 recordings (MCAP, rosbag2 SQLite) + CDR, Velodyne packets, PCD, KITTI |
//! | [`cvae`] | `vltgs-cvae` | the MTG CVAE: range images, inference, the shipped weights; training with feature `train` |
//! | [`candidates`] | `vltgs-candidates` | pooling, Hausdorff dedup, goal ordering |
//! | [`overlay`] | `vltgs-overlay` | projection of paths and points through the core camera model, numbered overlays, encoding |
//! | [`draw`] | `vltgs_core::draw` | the one drawing module: anti-aliased lines, discs, text in the embedded font, legends |
//! | [`vlm`] | `vltgs-vlm` | trajectory selectors: VLM providers and offline ones |
//! | [`dwa`] | `vltgs-dwa` | Dynamic Window Approach path tracking |
//! | [`walkable`] | `vltgs-walkable` | the learned walkable-ground model (burn) and the selector that reads the image with it |
//! | [`eval`] | `vltgs-eval` | the benchmarks: Table I (methods, protocol, tables, figures) and Table II in closed loop |
//! | [`husky`] | `vltgs-husky` | the loop on a robot: profiles, schedules, watchdogs, simulated and ROS 2 robots |
//!
//! Features: `http` (default) a VLM over HTTP (`vlm::HttpSelector`; reqwest, tokio). No clap,
//! no burn autodiff and no DDS by default: `train` turns on
//! `vltgs-cvae/train` and `vltgs-walkable/train` (burn's autodiff); `ros2` the live robot
//! (`husky::ros2`, pure-Rust DDS); `recordings` rosbag2 `.db3` bags and libpcap captures in
//! `io`.

// The README's examples run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
mod readme {}

pub use vltgs_candidates as candidates;
pub use vltgs_core as core;
pub use vltgs_core::draw;
pub use vltgs_cvae as cvae;
pub use vltgs_dwa as dwa;
pub use vltgs_eval as eval;
pub use vltgs_husky as husky;
pub use vltgs_io as io;
pub use vltgs_metrics as metrics;
pub use vltgs_overlay as overlay;
pub use vltgs_sim as sim;
pub use vltgs_vlm as vlm;
pub use vltgs_walkable as walkable;
