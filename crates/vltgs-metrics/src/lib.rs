//! Trajectory metrics: how every claim of vltgs is judged.
//!
//! ```
//! use vltgs_core::Path2;
//! use vltgs_metrics::{discrete_frechet, frechet, hausdorff_segment};
//!
//! // shapely's documented example: a straight line against a tent.
//! let line = Path2::from_xy(&[(0.0, 0.0), (100.0, 0.0)])?;
//! let tent = Path2::from_xy(&[(0.0, 0.0), (50.0, 50.0), (100.0, 0.0)])?;
//! assert!((discrete_frechet(&line, &tent)? - 70.710678118654755).abs() < 1e-9); // vertices only
//! assert!((frechet(&line, &tent)? - 50.0).abs() < 1e-9); // continuous: apex against (50, 0)
//! assert_eq!(hausdorff_segment(&line, &tent)?, 50.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! All distances are metres; fractions are in 0..1. An empty path is an error
//! ([`MetricsError::EmptyPath`]), never NaN; a one-point path is valid.
//!
//! | function | what | cost |
//! |---|---|---|
//! | [`discrete_frechet`] | Eiter & Mannila coupling distance of the vertices | O(nm) time, O(min(n,m)) memory |
//! | [`frechet`] | continuous Fréchet distance (Alt & Godau), exact to ~1e-12 relative | O(nm log(1/tol)) |
//! | [`hausdorff_vertex`], [`directed_hausdorff_vertex`] | vertex-to-vertex (scipy, geo) | O(nm) |
//! | [`hausdorff_segment`], [`directed_hausdorff_segment`] | vertex-to-segment (shapely/GEOS) | O(nm) |
//! | [`traversability`] | fraction of waypoints on traversable cells (the paper's metric) | O(n) |
//! | [`traversability_length`] | fraction of the length on traversable cells | O(length / resolution) |
//! | [`score_path`], [`oracle_pick`], [`stopped_score`] | a chosen path against the ground truth over the same arc length; the ground-truth oracle (what demo and benchmark score and rank by) | O(nm) per path |
//!
//! For any two paths: discrete Fréchet ≥ continuous Fréchet ≥ vertex-to-segment Hausdorff.

mod error;
mod frechet;
mod geometry;
mod hausdorff;
pub mod path;
mod score;
mod traversability;

pub use error::MetricsError;
pub use frechet::{discrete_frechet, frechet, frechet_at_most};
pub use geometry::{point_polyline_distance, point_segment_distance};
pub use hausdorff::{
    HausdorffKind, directed_hausdorff_segment, directed_hausdorff_vertex, hausdorff, hausdorff_exceeds,
    hausdorff_segment, hausdorff_vertex,
};
pub use path::{arc_length, resample, truncate};
pub use score::{SCORE_SAMPLES, Score, oracle_pick, score_path, stopped_score, traversability_over};
pub use traversability::{traversability, traversability_length};
