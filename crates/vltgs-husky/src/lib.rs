//! (being written)

mod control;
pub mod demo;
mod error;
pub mod msgs;
mod perception;
mod profile;
mod robot;
mod runner;
pub mod scene;
mod selection;

pub use control::{Choice, ChoiceSource, Controller, Outcome, resolve};
pub use error::HuskyError;
pub use perception::{Goal, GoalResolver, Perception, Prepared, SensorFrame};
pub use profile::{CameraProfile, CandidateProfile, DwaProfile, LidarProfile, Profile, SelectorProfile, TopicProfile};
pub use robot::{ReplayRobot, Robot, Sensed};
pub use runner::{DecisionRecord, LoopConfig, LoopReport, LoopSink, NoSink, TickRecord, run_realtime, run_simulated};
pub use selection::build_selector;
