#![doc = include_str!("../README.md")]

mod error;
mod frechet;
mod geometry;
mod hausdorff;
pub mod path;
mod score;
mod stats;
mod traversability;

pub use error::MetricsError;
pub use frechet::{discrete_frechet, frechet, frechet_at_most};
pub use geometry::{point_polyline_distance, point_segment_distance};
pub use hausdorff::{
    HausdorffKind, directed_hausdorff_segment, directed_hausdorff_vertex, hausdorff, hausdorff_exceeds,
    hausdorff_segment, hausdorff_vertex,
};
pub use path::{arc_length, resample, truncate};
pub use score::{PathScore, SCORE_SAMPLES, oracle_pick, score_path, stopped_score, traversability_over};
pub use stats::Summary;
pub use traversability::{traversability, traversability_length};
