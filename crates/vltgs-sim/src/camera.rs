//! The colour camera: the workspace's one camera model ([`vltgs_core::camera::CameraModel`]:
//! intrinsics with pixel centres at integer coordinates, distortion, mount `robot_from_camera`)
//! plus how the simulator renders it. How it sees a world is in [`crate::render`]
//! ([`Camera::render`]).

use vltgs_core::CameraModel;

use crate::error::{SimError, in_range};

/// Image width the simulator renders by default, pixels (see [`Camera::d435i_on_husky`]).
pub const SIM_IMAGE_WIDTH: u32 = 640;
/// Image height the simulator renders by default, pixels.
pub const SIM_IMAGE_HEIGHT: u32 = 360;

/// The colour camera: the camera model (intrinsics, distortion, mount on the robot, with the
/// robot frame's origin on the ground under the robot) and rendering options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Intrinsics, distortion and `robot_from_camera`. The renderer casts the ray of pixel
    /// `(i, j)` through `(u, v) = (i, j)` of this model, so projecting what it hit with the same
    /// model lands on the pixel centre.
    pub model: CameraModel,
    /// Cast a shadow ray towards the sun for every lit pixel.
    pub shadows: bool,
}

impl Default for Camera {
    fn default() -> Self {
        Camera::d435i_on_husky()
    }
}

impl Camera {
    /// The workspace's preset ([`CameraModel::d435i_on_husky`], 1280x720, 69.6° x 42.7°)
    /// resized to [`SIM_IMAGE_WIDTH`] x [`SIM_IMAGE_HEIGHT`] (640x360: the same field of view and
    /// square pixels, a quarter of the rays), with shadows.
    pub fn d435i_on_husky() -> Camera {
        let preset = CameraModel::d435i_on_husky();
        // A positive size cannot be refused; fall back on the full-size preset all the same.
        let model = preset.resized(SIM_IMAGE_WIDTH, SIM_IMAGE_HEIGHT).unwrap_or(preset);
        Camera { model, shadows: true }
    }

    /// The same camera rendering `width` x `height` pixels (the same field of view).
    pub fn resized(&self, width: u32, height: u32) -> Result<Camera, SimError> {
        Ok(Camera { model: self.model.resized(width, height)?, ..*self })
    }

    /// Checks what the renderer needs beyond what the model checked when it was built: an image
    /// of at most 8192 px a side, the lens within 5 m of the robot frame's origin.
    pub fn validate(&self) -> Result<(), SimError> {
        let k = self.model.intrinsics();
        in_range("image width (px)", "in [1, 8192]", f64::from(k.width), 1.0, 8192.0)?;
        in_range("image height (px)", "in [1, 8192]", f64::from(k.height), 1.0, 8192.0)?;
        for v in self.model.robot_from_camera().translation.vector.iter() {
            in_range("camera mount offset (m)", "in [-5, 5] m", *v, -5.0, 5.0)?;
        }
        Ok(())
    }
}
