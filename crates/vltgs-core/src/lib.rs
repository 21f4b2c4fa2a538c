//! The shared vocabulary of vltgs: the small types every other crate speaks.
//!
//! ```
//! use vltgs_core::{Path2, Point2, Pose2};
//!
//! // A candidate path in the robot frame (REP-103: x forward, y left, metres).
//! let path = Path2::from_xy(&[(1.0, 0.0), (2.0, 0.5), (3.0, 1.0)])?;
//! assert!((path.length() - 2.0 * 1.25f64.sqrt()).abs() < 1e-12);
//!
//! // The robot has since driven 1 m forward and turned left by 90°.
//! let past_from_current = Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2);
//! let current_from_past = past_from_current.inverse();
//! let moved = current_from_past.transform_path(&path);
//! let p = moved.points()[0];
//! assert!((p - Point2::new(0.0, 0.0)).norm() < 1e-12); // (1, 0) is where the robot now stands
//! # Ok::<(), vltgs_core::CoreError>(())
//! ```
//!
//! Conventions (see `docs/ARCHITECTURE.md`): frames follow REP-103 (x forward, y left, z up);
//! quantities are metres, seconds and radians; a transform named `target_from_source` maps
//! coordinates expressed in `source` into `target`; waypoints exclude the robot's own origin
//! unless a function says otherwise. Nothing here does I/O.

pub mod camera;
mod cloud;
mod distance;
mod error;
mod gps;
mod grid;
mod id;
mod path;
mod pose;
mod search;
mod twist;

#[cfg(feature = "draw")]
pub mod draw;
pub use camera::{CameraInfo, CameraModel, Intrinsics, PlumbBob};
pub use cloud::{LidarPoint, PointCloud};
pub use distance::{DistanceTransform, squared_distance_transform};
pub use error::CoreError;
pub use gps::{EnuPoint, GeoFix, LocalTangentPlane};
pub use grid::{ClassInfo, ClassTable, GridMap, SemanticClass};
pub use id::CandidateId;
pub use path::Path2;
pub use pose::Pose2;
pub use search::{Cell, CostField, grid_astar};
pub use twist::Twist2;

/// A 2-D point in metres, in whatever frame its owner documents.
pub type Point2 = nalgebra::Point2<f64>;
/// A 2-D vector in metres.
pub type Vector2 = nalgebra::Vector2<f64>;
