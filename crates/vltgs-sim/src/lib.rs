#![doc = include_str!("../README.md")]

mod camera;
mod clutter;
mod config;
mod error;
mod frame;
mod labels;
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
pub use frame::{FrameOptions, ODOMETRY_HZ, Odometry, SCANS_PER_FRAME, SimFrame, VELOCITY_HISTORY};
pub use labels::{SKY_LABEL, is_walkable_label};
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
