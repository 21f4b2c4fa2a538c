#![doc = include_str!("../README.md")]
// `!(x > 0.0)` is how this crate rejects NaN along with the out-of-range values; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod camera;
mod depth;
mod encode;
mod error;
mod inset;
mod labels;
mod overlay;
mod project;
mod rectified;
mod scene;
mod style;

pub use camera::OverlayCamera;
pub use depth::{ProjectedPoint, draw_depth_points, turbo};
pub use encode::{Chroma, EncodedImage, encode_jpeg, encode_jpeg_with, encode_png, resize, resize_to_width};
pub use error::OverlayError;
pub use inset::InsetStyle;
pub use overlay::{InViewOverlay, Label, Overlay, OverlayRenderer, draw_caption, draw_overlay};
pub use project::{GroundProjection, LabelAt, ProjectedPath};
pub use scene::synthetic_frame;
pub use style::OverlayStyle;
/// The workspace's one camera model, from `vltgs-core` (re-exported so overlay users need one import).
pub use vltgs_core::camera::{
    CameraInfo, CameraModel, Intrinsics, PlumbBob, camera_from_mount, optical_from_body, robot_from_camera_mount,
};
pub use vltgs_core::draw::FONT_BYTES;
