//! A Dynamic Window Approach controller (Fox, Burgard & Thrun 1997) that tracks the trajectory
//! the vision-language model selected, at a much higher rate than the model answers, reacting
//! to obstacles the trajectory generator missed.
//!
//! ```
//! use vltgs_core::{Path2, Point2, Pose2};
//! use vltgs_dwa::{DwaConfig, PathTracker, TrackStatus};
//!
//! let mut tracker = PathTracker::new(DwaConfig::husky())?;
//! tracker.update_odometry(Pose2::IDENTITY)?;
//! // A path selected now, in the robot frame (x forward, y left, metres; origin excluded).
//! let path = Path2::from_xy(&[(2.0, 0.0), (4.0, 1.0), (6.0, 1.0)])?;
//! tracker.set_path(&path, Pose2::IDENTITY)?;
//! // A box 3 m ahead and 1.5 m to the right, as obstacle points in the robot frame.
//! let obstacles = [Point2::new(3.0, -1.5), Point2::new(3.2, -1.5)];
//! let status = tracker.step_with_points(&obstacles)?;
//! let TrackStatus::Drive { command, best } = status else { panic!("{status:?}") };
//! assert!(command.v > 0.0 && command.v <= 0.25 + 1e-12); // one period of 2.5 m/s² from rest
//! // Every scored rollout is there for drawing, with its per-critic breakdown.
//! let chosen = tracker.rollouts().get(best).unwrap();
//! for part in chosen.breakdown().unwrap() {
//!     println!("{:>14}: {:.3} x {:.2}", part.critic, part.cost, part.weight);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Pieces, each usable alone:
//! - [`DwaConfig`]: limits, footprint, sampling, horizon, weights; [`DwaConfig::husky`] cites
//!   where each Husky number comes from.
//! - [`DynamicWindow`]: the `(v, ω)` reachable within one control period.
//! - [`ObstacleField`]: this cycle's LiDAR points (height band, self-returns dropped) binned on
//!   a grid with a distance field, built once per cycle.
//! - [`Critic`]: the scoring interface; [`critics`] holds the built-in ones. The planner holds
//!   the weights; a rollout a critic forbids is [`Score::Reject`], never a sentinel cost.
//! - [`DwaPlanner`]: one cycle: sample, roll out, score, pick ([`Decision::NoValidRollout`]
//!   when every rollout collides).
//! - [`PathTracker`]: keeps a selected path in the odometry frame and runs the planner on it.
//!
//! Frames follow REP-103 (x forward, y left); everything the planner sees is in the current
//! robot frame. Quantities are metres, seconds and radians. Nothing here does I/O.

mod config;
mod critic;
pub mod critics;
mod error;
mod field;
mod footprint;
mod lidar;
mod path;
mod planner;
mod rollout;
mod tracker;
mod window;

pub use config::{CriticWeights, DwaConfig, Footprint, LidarFilter, VelocityLimits};
pub use critic::{Critic, CycleContext, Rejection, Score};
pub use error::DwaError;
pub use field::{FieldStats, ObstacleField};
pub use footprint::PoseClearance;
pub use path::{LocalPath, Nearest};
pub use planner::{CriticScore, Decision, DwaPlanner, RolloutSet, ScoredRollout, Verdict};
pub use rollout::Rollout;
pub use tracker::{PathTracker, TrackStatus};
pub use window::DynamicWindow;
