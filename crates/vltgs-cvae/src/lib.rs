#![doc = include_str!("../README.md")]

mod config;
mod error;
mod generator;
pub(crate) mod model;
mod range_image;
#[cfg(feature = "train")]
pub mod train;
mod weights;

pub use config::MtgConfig;
pub use error::CvaeError;
pub use generator::{Generator, LidarInput};
pub use range_image::{RangeImage, RangeImageConfig, RowSource};
pub use weights::{FORMAT_VERSION, PYTORCH_NAME_MAP};
