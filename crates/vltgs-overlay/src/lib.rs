//! Camera model, projection of ground trajectories into the camera image, and the numbered
//! overlays a vision-language model chooses from.
//!
//! ```
//! use vltgs_core::Path2;
//! use vltgs_overlay::{encode_jpeg, CameraModel, OverlayRenderer};
//!
//! // A RealSense D435i on a Husky; candidates are ground paths in the robot frame (metres).
//! let camera = CameraModel::d435i_on_husky();
//! let candidates = vec![
//!     Path2::from_xy(&[(2.0, 0.0), (5.0, 0.3), (9.0, 1.0)])?,
//!     Path2::from_xy(&[(2.0, 0.0), (5.0, -0.5), (8.0, -2.5)])?,
//! ];
//! let frame = image::RgbImage::from_pixel(1280, 720, image::Rgb([120, 120, 120]));
//! let overlay = OverlayRenderer::new(camera).render(&frame, &candidates, Some(0))?;
//! assert_eq!(overlay.image.dimensions(), (1024, 576)); // the size sent to the VLM
//! assert_eq!(overlay.visible_numbers(), vec![0, 1]);
//!
//! let jpeg = encode_jpeg(&overlay.image, 85)?;
//! assert!(jpeg.data_url().starts_with("data:image/jpeg;base64,"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Frames: the robot frame is REP-103 (x forward, y left, z up, metres); the camera frame is the
//! ROS optical frame (x right, y down, z forward). Pixels follow OpenCV: the centre of the
//! top-left pixel is `(0, 0)`. Nothing here does I/O: images come in as `image::RgbImage` and
//! leave as bytes.
//!
//! - [`CameraModel`]: the workspace's one camera model, defined in [`vltgs_core::camera`] and
//!   re-exported here: pinhole + plumb_bob distortion + mount, from a ROS [`CameraInfo`] or the
//!   D435i-on-Husky preset ([`CameraModel::d435i_on_husky`]); projection with near-plane cutting,
//!   [`CameraModel::unproject_to_ground`].
//! - [`OverlayCamera`], what this crate adds to it: a rectified projection matrix as a camera
//!   ([`OverlayCamera::from_projection`]: KITTI's `P2` and `R0_rect · Tr_velo_to_cam`, parsed by
//!   `vltgs_io::kitti`); [`OverlayCamera::project_ground_path`]: a path on the ground as image
//!   polylines clipped to the image, with where its label goes.
//! - [`draw_overlay`] / [`OverlayRenderer`]: anti-aliased outlined lines, numbered discs that
//!   stay inside the image and off each other, in the paper's style ([`OverlayStyle`]).
//! - [`encode_jpeg`], [`encode_png`], [`EncodedImage::data_url`], [`resize_to_width`].
//! - [`synthetic_frame`]: a procedural road scene for demos when no camera frame is at hand.
//! - [`OverlayCamera::project_points`], [`draw_depth_points`]: LiDAR-on-image, to check a
//!   calibration by eye.
//!
//! Lines, discs and digits are drawn by `vltgs_core::draw`, the workspace's one drawing module (the
//! same primitives draw the simulator's maps and the benchmark figures); the label font is its
//! embedded DejaVu Sans Bold ([`FONT_BYTES`]).

// `!(x > 0.0)` is how this crate rejects NaN along with the out-of-range values; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod camera;
mod depth;
mod encode;
mod error;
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
pub use overlay::{InViewOverlay, Label, Overlay, OverlayRenderer, draw_caption, draw_overlay};
pub use project::{GroundProjection, LabelAt, ProjectedPath};
pub use scene::synthetic_frame;
pub use style::OverlayStyle;
/// The workspace's one camera model, from `vltgs-core` (re-exported so overlay users need one import).
pub use vltgs_core::camera::{
    CameraInfo, CameraModel, Intrinsics, PlumbBob, camera_from_mount, optical_from_body, robot_from_camera_mount,
};
pub use vltgs_core::draw::FONT_BYTES;
