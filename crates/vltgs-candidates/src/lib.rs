#![doc = include_str!("../README.md")]

mod buffer;
mod clearance;
mod dedup;
mod error;
pub mod marks;
mod order;
pub mod planner;
mod reroute;

pub use buffer::{BufferConfig, CandidateBuffer, DEFAULT_GENERATIONS, DEFAULT_MAX_AGE_S, Pool, Source};
pub use clearance::{ClearanceConfig, Cleared, keep_clear};
pub use dedup::{DEFAULT_DEDUP_THRESHOLD_M, DedupConfig, dedup, dedup_indices};
pub use error::CandidateError;
pub use order::{Candidate, DEFAULT_MAX_CANDIDATES, ShortlistConfig, order_by_goal, shortlist};
pub use vltgs_metrics::HausdorffKind;
