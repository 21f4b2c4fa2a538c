#![doc = include_str!("../README.md")]

mod config;
mod error;
mod generator;
pub(crate) mod model;
#[cfg(feature = "train")]
pub mod train;
mod weights;

pub use config::MtgConfig;
pub use error::CvaeError;
pub use generator::{Generator, LidarInput};
// The range image is pure geometry in vltgs-core (no burn needed to build one); re-exported
// here because it is the network's input.
pub use vltgs_core::{RangeImage, RangeImageConfig, RowSource};
pub use weights::{FORMAT_VERSION, PYTORCH_NAME_MAP};
