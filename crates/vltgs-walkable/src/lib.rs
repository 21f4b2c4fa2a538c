#![doc = include_str!("../README.md")]

mod config;
mod error;
mod footprint;
mod mask;
mod model;
mod net;
mod selector;
#[cfg(feature = "train")]
pub mod train;
mod weights;

pub use config::WalkableConfig;
pub use error::WalkableError;
pub use footprint::{Footprint, FootprintScore, footprint_score, footprint_score_from};
pub use mask::WalkableMask;
pub use model::WalkableModel;
pub use selector::{CandidateScore, DEFAULT_TOLERANCE, LearnedSelector, WalkableView, pick, pick_in_goal_order};
pub use weights::FORMAT_VERSION;
