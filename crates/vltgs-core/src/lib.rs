#![doc = include_str!("../README.md")]

pub mod camera;
mod cloud;
mod distance;
mod error;
mod gps;
mod grid;
mod id;
mod path;
mod pose;
mod range_image;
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
pub use range_image::{RangeImage, RangeImageConfig, RowSource};
pub use search::{Cell, CostField, grid_astar};
pub use twist::Twist2;

/// A 2-D point in metres, in whatever frame its owner documents.
pub type Point2 = nalgebra::Point2<f64>;
/// A 2-D vector in metres.
pub type Vector2 = nalgebra::Vector2<f64>;
