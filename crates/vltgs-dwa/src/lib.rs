#![doc = include_str!("../README.md")]

mod config;
mod critic;
pub mod critics;
mod error;
mod field;
mod footprint;
mod lidar;
mod memory;
mod path;
mod planner;
mod rollout;
mod step;
mod tracker;
mod window;

pub use config::{CriticWeights, DwaConfig, Footprint, LidarFilter, VelocityLimits};
pub use critic::{Critic, CycleContext, Rejection, Score};
pub use error::DwaError;
pub use field::{FieldStats, ObstacleField};
pub use footprint::PoseClearance;
pub use memory::ObstacleMemory;
pub use path::{LocalPath, Nearest};
pub use planner::{CriticScore, Decision, DwaPlanner, RolloutSet, ScoredRollout, Verdict};
pub use rollout::Rollout;
pub use step::StepFilter;
pub use tracker::{PathTracker, TrackStatus};
pub use window::DynamicWindow;
