//! Procedural campus scenes for vltgs: a VLP-16 LiDAR, an RGB camera, odometry, ground-truth
//! traversability maps and human-like reference paths, all deterministic from a seed.
//!
//! ```
//! use vltgs_sim::{generate, FrameOptions, MapSpec, ScenarioKind, WorldConfig};
//! use vltgs_core::SemanticClass;
//!
//! let world = generate(ScenarioKind::FlowerBed, 42, &WorldConfig::default())?;
//! // The straight line to the goal cuts through the flower bed: that is the scenario.
//! let line = vltgs_sim::classes_on_segment(&world, &world.start_pose().translation(), &world.goal());
//! assert!(line.contains(&SemanticClass::FlowerBed));
//!
//! // Sense it from the start pose (no image here, to keep the doctest quick).
//! let opts = FrameOptions { image: false, map: MapSpec { x_max: 20.0, ..MapSpec::default() }, ..FrameOptions::default() };
//! let frame = world.frame(world.start_pose(), &world.approach_velocities(), 0.0, &opts)?;
//! assert_eq!(frame.scans.len(), 3);
//! assert!(frame.scans[2].cloud.has_rings());
//! assert_eq!(frame.odometry.velocities.len(), 10);
//! // The reference path ends at the goal and never leaves semantically traversable ground.
//! let end = frame.reference_path.last().unwrap();
//! assert!((end - frame.goal).norm() < 1e-6);
//! # Ok::<(), vltgs_sim::SimError>(())
//! ```
//!
//! # Model
//! - **World** ([`World`]): a [`Layout`] of oriented rectangles (sidewalk, pavers, road, zebra
//!   crossing, grass, flower bed, curb), obstacles and buildings is painted into a 5 cm ground
//!   raster (class, height, colour, geometric step flag) and built into parry primitives
//!   (cuboid slabs, tilted cuboid ramps, capsules, balls) under one `Bvh`. Curbs are 0.10-0.20 m
//!   steps with ramps at crossings; flower beds have ≤ 0.15 m borders and irregular plants;
//!   grass is flush with the pavement. The world frame is ENU (x east, y north, z up), metres,
//!   around [`WorldConfig::geo_origin`].
//! - **Scenarios** ([`generate`], [`ScenarioKind`]): flower bed, curb, crosswalk, corner, a
//!   mixed campus and the paper's ~100 m real-robot route round a building
//!   ([`PaperRouteParams`]); parameters drawn from the seed, or set by hand (`*Params::build`).
//! - **Sensors**: [`Vlp16`] (16 rings -15..+15°, 1800 columns, 100 m, σ = 2 cm, dropouts,
//!   per-point ring and time, sweep motion), [`Camera`] (the workspace's one camera model, `vltgs_core::camera`,
//!   the D435i-on-Husky preset at 640x360 by default; sun shading with shadows;
//!   [`Camera::hit_robot`] says what a pixel shows), odometry at 10 Hz ([`Odometry`]). The world holds data only; a sensor takes
//!   it: [`Vlp16::scan`]`(&world, ..)`, [`Camera::render`]`(&world, ..)`. [`World::scan`],
//!   [`World::render`] and [`World::frame`] use the sensors in [`WorldConfig`].
//! - **Ground truth** ([`Frame`]): semantic and geometric [`vltgs_core::GridMap`]s in the robot
//!   frame, the goal in the robot frame and as a [`vltgs_core::GeoFix`], and a human-like
//!   reference path ([`reference`](mod@reference) documents its cost model).
//!
//! Frames are REP-103 (robot: x forward, y left, z up), units metres, seconds, radians. The crate
//! does no I/O: [`render_frame`], [`render_map_layers`] (several paths and a legend) and
//! [`render_range_image`] give images for a caller to save, drawn with `vltgs_core::draw` (the
//! workspace's one drawing module: anti-aliased lines, markers and text in its embedded font).

mod camera;
mod clutter;
mod config;
mod error;
mod frame;
mod layout;
mod lidar;
mod raster;
pub mod reference;
mod render;
mod scan;
mod scenarios;
mod scene;
mod shadow;
mod texture;
mod topdown;
mod truth;
mod world;

pub use camera::{Camera, SIM_IMAGE_HEIGHT, SIM_IMAGE_WIDTH};
pub use clutter::{ClutterSpec, scatter_clutter};
pub use config::WorldConfig;
pub use error::SimError;
pub use frame::{Frame, FrameOptions, ODOMETRY_HZ, Odometry, SCANS_PER_FRAME, VELOCITY_HISTORY};
pub use layout::{Building, Layout, Obstacle, ObstacleKind, Patch, Rect, offset_polyline};
pub use lidar::{LidarScan, Vlp16};
pub use raster::STEP_THRESHOLD;
pub use scenarios::{
    CampusParams, CornerParams, CrosswalkParams, CurbParams, FlowerBedParams, PaperRouteElements, PaperRouteParams,
    TRAINING_SEED_START, classes_on_segment, generate,
};
pub use texture::Material;
pub use topdown::{MapLayer, class_colour, render_frame, render_map, render_map_layers, render_range_image};
pub use truth::MapSpec;
pub use world::{ScenarioKind, World};
