//! Candidate trajectories between the CVAE and the VLM: the paper's Algorithm 1 pools the last
//! t = 2 generations, drops near-duplicates by Hausdorff distance, sorts by the distance from each
//! path's last waypoint to the goal and numbers them from 0 (closest).
//!
//! ```
//! use vltgs_candidates::{CandidateBuffer, ShortlistConfig};
//! use vltgs_core::{Path2, Point2, Pose2};
//!
//! // Straight ahead and a left bend, 10 m long, waypoints every 0.625 m (origin excluded).
//! let straight = Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64, 0.0)).collect())?;
//! let left = Path2::new((1..=16).map(|i| {
//!     let s = 0.625 * i as f64;
//!     Point2::new(s, 0.04 * s * s)
//! }).collect())?;
//!
//! let mut buffer = CandidateBuffer::default(); // t = 2, 8 s age limit
//! buffer.push(0.0, Pose2::IDENTITY, vec![straight.clone(), left.clone()])?;
//! // 2 s later the robot has driven 0.8 m ahead and the CVAE proposes the same two again.
//! let world_from_current = Pose2::new(0.8, 0.0, 0.0);
//! buffer.push(2.0, world_from_current, vec![straight, left])?;
//!
//! let pool = buffer.candidates(2.0, &world_from_current)?;
//! assert_eq!(pool.len(), 4); // newest generation first
//! // The old straight path, 0.8 m back now: its first waypoint (0.625 m) has been passed.
//! assert_eq!(pool.paths[2].len(), 15);
//! assert!((pool.paths[2].points()[0] - Point2::new(0.45, 0.0)).norm() < 1e-12);
//!
//! // The goal is 30 m ahead and 3 m left of the robot.
//! let numbered = pool.shortlist(Point2::new(30.0, 3.0), &ShortlistConfig::default())?;
//! assert_eq!(numbered.len(), 2); // each old path is within 1 m of its new twin
//! assert_eq!((numbered[0].id.index(), numbered[1].id.index()), (0, 1));
//! assert!(numbered[0].goal_distance <= numbered[1].goal_distance);
//! assert_eq!(pool.sources[numbered[0].input_index].generation, 0); // the newer twin survives
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Frames and units
//! Paths are [`vltgs_core::Path2`] in the robot frame of their generation (REP-103: x forward,
//! y left, metres), waypoints only. [`CandidateBuffer::candidates`] moves older generations into
//! the current frame with `current_from_past = world_from_current⁻¹ · world_from_past` from
//! odometry poses; the paper does not say so, but without it pooled candidates point the wrong way
//! as soon as the robot turns. The goal is given in the current robot frame.
//!
//! # Dedup: what is compared
//! [`dedup`] and [`shortlist`] use the symmetric vertex-to-segment Hausdorff distance of
//! `vltgs-metrics` (shapely/GEOS convention) on the waypoints alone, **without the robot's
//! origin**. Adding a point common to both paths can only lower their Hausdorff distance, and only
//! near the robot, where every candidate starts and the overlay draws them on top of each other
//! anyway; what makes two candidates confusable is their far part, where the numbers are drawn
//! (at the last waypoint). For pooled paths the current origin is not even on the path: an older
//! path starts where the robot was, so prepending the current origin would invent a segment the
//! CVAE never proposed, and prepending its own origin would add a point behind the robot that is
//! not drawn. Comparing waypoints treats every generation alike. The default `d_t` = 1 m is
//! argued in [`DedupConfig::threshold_m`].
//!
//! A limit of the paper's rule once poses are compensated: an older twin of a new path reaches
//! only as far ahead as its own horizon, so it ends short by the distance driven since, and the
//! symmetric Hausdorff distance of the twins is about that distance. Twins made more than `d_t`
//! apart in travel both survive, although on the image they overlap along their whole length and
//! their numbers are only a few pixels apart (perspective compresses depth). This crate follows
//! the paper's symmetric rule; size `d_t` (or the pooling rate) with it in mind.
//!
//! Dedup is greedy in the order given and [`shortlist`] gives it goal order, so of a group of
//! near-duplicates the one ending closest to the goal survives; ties in goal distance keep pool
//! order, newest generation first. Every kept pair is more than `d_t` apart and, without a cap,
//! every dropped path is within `d_t` of a kept one that ends at least as close to the goal.
//!
//! # Keeping clear of what the LiDAR shows
//! [`keep_clear`] pushes a generation's waypoints off obstacles along a distance field the caller
//! gives (e.g. `vltgs_dwa::ObstacleField::interpolated_distance_at` on the newest scan); a path
//! that still comes within the robot's half width of one is replanned round it (the core grid
//! A*, within [`ClearanceConfig::max_detour`]) or else cut there. It is measured in
//! docs/TRAINING.md ("The LiDAR clearance step") and off by default in the live loop.
//!
//! # Cost
//! A bounding-box lower bound of the Hausdorff distance settles most distinct pairs in O(1); the
//! rest go to `vltgs_metrics::hausdorff_exceeds` (early exit). The paper case (2 × 5 paths of 16
//! waypoints, pool + dedup + order) is benchmarked in `benches/dedup.rs`.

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
