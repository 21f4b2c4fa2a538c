//! The running VL-TGS system: a robot profile, the loop of Algorithm 1 and its schedules, and
//! the sources it runs on (recordings, the simulator in closed loop). Wiring only: the
//! algorithms live in the other vltgs crates.
//!
//! ```
//! use std::sync::Arc;
//! use std::time::Duration;
//! use vltgs_husky::scene::Scene;
//! use vltgs_husky::{Controller, Goal, GoalResolver, Outcome, Perception, Profile, Robot, resolve};
//! use vltgs_vlm::{Heuristic, PromptTemplate, Selector};
//!
//! // The Husky with one override; a typo or a bad value is an error naming the key.
//! let profile = Profile::from_toml_str("[dwa]\nv_max = 0.8\n")?;
//! assert!(Profile::from_toml_str("[dwa]\nv_max = -1\n").unwrap_err().to_string().contains("dwa.v_max"));
//!
//! // One fixture scene: 3 LiDAR scans, odometry, the camera image, the goal as a GPS fix.
//! let mut scene = Scene::open(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes/curb.mcap"))?;
//! let frame = scene.replay.sense(0.0)?.frame.expect("the scene's frame");
//! let goal = GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame)?;
//!
//! // generator → pool → dedup/order/number → overlay → query
//! let generator = Arc::new(vltgs_cvae::Generator::embedded()?);
//! let mut perception = Perception::new(generator, &profile, PromptTemplate::default())?;
//! perception.push(&frame)?;
//! let prepared = perception.prepare(&frame, goal)?;
//! assert_eq!(prepared.candidates[0].id, 0); // numbered from the one ending closest to the goal
//!
//! // The selector's answer becomes the path the 20 Hz controller tracks.
//! let answer = Heuristic.select_within(&prepared.query, Duration::from_secs(1));
//! let outcome = resolve(&prepared, &answer, Duration::ZERO, Duration::from_secs(10), false);
//! let Outcome::Applied(choice) = &outcome else { panic!("{outcome:?}") };
//! let mut controller = Controller::new(&profile)?;
//! controller.apply(choice)?;
//! let status = controller.tick(frame.odom_from_robot, frame.scans.last().unwrap())?;
//! assert!(status.command().v <= 0.8 + 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Pieces
//! - [`Profile`]: TOML with Husky defaults (VLP-16 mount, D435i intrinsics and mount, DWA limits
//!   at 20 Hz, topics, `cmd_vel` as Twist or TwistStamped, selector, t and d_t).
//! - [`Perception`]: per LiDAR frame the generator runs and its K paths are pooled
//!   ([`vltgs_candidates::CandidateBuffer`], moved into the current frame by odometry); on
//!   demand the pool is de-duplicated, ordered and numbered, drawn on the camera image and
//!   turned into a [`vltgs_vlm::SelectionQuery`] with the paper's prompt. Only candidates whose
//!   number is visible in the image are offered (all of them when none is).
//! - [`GoalResolver`]: a goal in odometry metres, or a GPS fix through a local tangent plane.
//! - [`Controller`] and [`resolve`]: the newest answer replaces the tracked path (kept in the
//!   odometry frame by [`vltgs_dwa::PathTracker`]); a failed or late answer keeps the current
//!   path, or falls back to the shortest-to-goal candidate when there is none.
//! - [`run_realtime`]: the control thread ticks at the profile's rate on absolute deadlines, a
//!   perception thread runs the generator, the selector runs on [`vltgs_vlm::AsyncSelection`]
//!   (one request in flight, the next prompted as soon as an answer returns).
//!   [`run_simulated`]: the same loop on a simulated clock with a modelled selector latency.
//! - [`Robot`]: the source/sink trait; [`ReplayRobot`] (MCAP recordings), [`sim::SimRobot`]
//!   (closed loop in vltgs-sim, with failure detection), and, with the cargo feature `ros2`,
//!   `ros2::Ros2Robot` (a live robot over pure-Rust DDS: the profile's topics in, `cmd_vel` out).
//! - [`watchdog`]: every input's age against the profile's `[watchdog]` limits; stale odometry,
//!   LiDAR or GPS brakes the robot ([`vltgs_dwa::PathTracker::halt`]) until fresh data arrive,
//!   a lasting fault ends the run; undecodable messages are dropped and counted. Every exit
//!   calls [`Robot::stop`]. [`live::LiveInputs`]: a live robot's ROS messages → what the loop
//!   senses (used by `ros2::Ros2Robot` and by the fault-injection tests).
//! - [`ThreadedSink`]: any [`LoopSink`] on its own thread behind a bounded queue, so that log
//!   writes never run on the control thread; [`Collect`] keeps every record in memory.
//! - [`TrajectoryGenerator`]: what proposes the K paths ([`vltgs_cvae::Generator`], or a
//!   stand-in such as a constant fan).
//! - [`extrinsics::Extrinsics`]: the LiDAR and camera mounts from a recording's `/tf_static` /
//!   `/tf` when it has them, from the profile otherwise, and which was used.
//! - [`log::DecisionLog`]: the decision log as MCAP (with `/tf_static` and the odometry `/tf`); [`scene`]: the fixture scenes;
//!   [`demo`] and [`drive`]: what `vltgs demo` and `vltgs drive` run. With feature `ros2`,
//!   `ros2::SimPeer` is a simulated Husky on ROS 2 (`vltgs sim-robot`) for `vltgs run`.

pub mod bench_drive;
mod control;
pub mod demo;
pub mod drive;
mod error;
pub mod extrinsics;
pub mod live;
pub mod log;
pub mod msgs;
mod perception;
mod profile;
mod robot;
#[cfg(feature = "ros2")]
pub mod ros2;
mod runner;
pub mod scene;
mod selection;
pub mod sim;
pub mod watchdog;

pub use control::{Choice, ChoiceSource, Controller, Outcome, resolve};
pub use error::HuskyError;
pub use perception::{Goal, GoalResolver, Offer, Perception, Prepared, SensorFrame, TrajectoryGenerator};
pub use profile::{
    CameraProfile, CandidateProfile, DwaProfile, LidarModel, LidarProfile, Profile, SelectorProfile, SelectorProvider,
    TopicProfile, WatchdogProfile,
};
pub use robot::{ReplayRobot, Robot, Sensed};
pub use runner::{
    Collect, DecisionRecord, FrameSelector, Jitter, LoopConfig, LoopReport, LoopSink, NoSink, ThreadedSink, TickRecord,
    run_realtime, run_simulated,
};
pub use selection::build_selector;
