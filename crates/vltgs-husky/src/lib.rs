#![doc = include_str!("../README.md")]

mod control;
mod error;
pub mod extrinsics;
pub mod latest;
pub mod live;
pub mod log;
mod perception;
mod profile;
mod records;
mod robot;
#[cfg(feature = "ros2")]
pub mod ros2;
mod runner;
mod selection;
pub mod sim;
pub mod watchdog;

pub use control::{Choice, ChoiceSource, Controller, Outcome, RecoveryPhase, Replan, resolve};
pub use error::HuskyError;
pub use perception::{
    Generation, Goal, GoalResolver, Offer, Perception, PlacedView, Prepared, SensorFrame, TrajectoryGenerator,
    WALKABLE_MAX_AGE_S,
};
pub use profile::{
    CameraProfile, CandidateProfile, DwaProfile, LidarModel, LidarProfile, PlannerProfile, Profile, SelectorFallback,
    SelectorProfile, SelectorProvider, TopicProfile, WatchdogProfile,
};
pub use robot::{ReplayRobot, Robot, Sensed};
pub use runner::{
    Collect, DecisionRecord, FrameSelector, Jitter, LoopConfig, LoopReport, LoopSink, NoSink, ReplanRecord,
    ThreadedSink, TickRecord, run_realtime, run_simulated,
};
pub use selection::{SelectorSetup, build_selector, learned_selector, selector_setup};
