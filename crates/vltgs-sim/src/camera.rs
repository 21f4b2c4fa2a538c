//! The colour camera's model (RealSense D435i-like): intrinsics, mount on the robot, projection.
//! How it sees a world is in [`crate::render`] ([`Camera::render`]).

use crate::error::{SimError, in_range, positive};

/// Pinhole intrinsics: `u = fx·x/z + cx`, `v = fy·y/z + cy` in the optical frame (x right,
/// y down, z forward), pixels; the centre of the top-left pixel is (0.5, 0.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length along u, pixels.
    pub fx: f64,
    /// Focal length along v, pixels.
    pub fy: f64,
    /// Principal point u, pixels.
    pub cx: f64,
    /// Principal point v, pixels.
    pub cy: f64,
}

impl Pinhole {
    /// Square pixels, centred principal point, horizontal field of view `hfov` radians.
    pub fn from_hfov(width: u32, height: u32, hfov: f64) -> Pinhole {
        let f = 0.5 * width as f64 / (0.5 * hfov).tan();
        Pinhole { width, height, fx: f, fy: f, cx: 0.5 * width as f64, cy: 0.5 * height as f64 }
    }

    /// Horizontal field of view, radians.
    pub fn hfov(&self) -> f64 {
        2.0 * (0.5 * self.width as f64 / self.fx).atan()
    }

    /// Vertical field of view, radians.
    pub fn vfov(&self) -> f64 {
        2.0 * (0.5 * self.height as f64 / self.fy).atan()
    }
}

/// The colour camera: intrinsics, mount on the robot and rendering options.
///
/// Defaults: a RealSense D435i colour stream at 640x480 with a 69° horizontal field of view
/// (fx = fy ≈ 465.6 px, so 54.6° vertically), mounted on the front of a Husky 0.35 m ahead of the
/// base origin, 0.65 m above the ground, pitched 8° down so the ground from ~2 m on is in view.
/// [`Camera::d435i_1280x720`] gives the 16:9 mode (69.4° x 42.5°, fx ≈ 931 px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Intrinsics.
    pub intrinsics: Pinhole,
    /// Optical centre in the base frame (x forward, y left, z up from the ground), metres.
    pub base_from_camera_xyz: [f64; 3],
    /// Yaw of the optical axis in the base frame, radians (positive = left).
    pub yaw: f64,
    /// Downward pitch of the optical axis, radians (positive = looking down).
    pub pitch_down: f64,
    /// Cast a shadow ray towards the sun for every lit pixel.
    pub shadows: bool,
}

impl Default for Camera {
    fn default() -> Self {
        Camera::d435i_640x480()
    }
}

impl Camera {
    fn husky(intrinsics: Pinhole) -> Camera {
        Camera {
            intrinsics,
            base_from_camera_xyz: [0.35, 0.0, 0.65],
            yaw: 0.0,
            pitch_down: 8f64.to_radians(),
            shadows: true,
        }
    }

    /// 640x480, 69° horizontal field of view, Husky front mount.
    pub fn d435i_640x480() -> Camera {
        Camera::husky(Pinhole::from_hfov(640, 480, 69f64.to_radians()))
    }

    /// 1280x720, 69.4° x 42.5° (fx = fy = 931 px), Husky front mount.
    pub fn d435i_1280x720() -> Camera {
        Camera::husky(Pinhole { width: 1280, height: 720, fx: 931.0, fy: 931.0, cx: 640.0, cy: 360.0 })
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        let k = &self.intrinsics;
        in_range("image width (px)", "in [1, 8192]", k.width as f64, 1.0, 8192.0)?;
        in_range("image height (px)", "in [1, 8192]", k.height as f64, 1.0, 8192.0)?;
        positive("focal length fx (px)", k.fx)?;
        positive("focal length fy (px)", k.fy)?;
        for v in [k.cx, k.cy, self.yaw, self.pitch_down] {
            in_range("camera principal point / angle", "finite", v, -1e6, 1e6)?;
        }
        for v in self.base_from_camera_xyz {
            in_range("camera mount offset (m)", "in [-5, 5] m", v, -5.0, 5.0)?;
        }
        Ok(())
    }

    /// Rotation taking optical-frame vectors (x right, y down, z forward) to base-frame vectors,
    /// as three columns (the optical x, y and z axes in the base frame).
    pub fn base_from_optical(&self) -> [[f64; 3]; 3] {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch_down.sin_cos();
        // body axes (x forward, y left, z up) after yaw about z and pitch about y (down positive)
        let fwd = [cp * cy, cp * sy, -sp];
        let left = [-sy, cy, 0.0];
        let up = [sp * cy, sp * sy, cp];
        // optical x = right = -left, y = down = -up, z = forward
        [[-left[0], -left[1], -left[2]], [-up[0], -up[1], -up[2]], fwd]
    }

    /// The pixel `(u, v)` where a point given in the base frame (metres, z up from the ground
    /// under the robot) appears; `None` behind the camera. May lie outside the image.
    pub fn project_base(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        let r = self.base_from_optical();
        let d = [
            p[0] - self.base_from_camera_xyz[0],
            p[1] - self.base_from_camera_xyz[1],
            p[2] - self.base_from_camera_xyz[2],
        ];
        let dot = |a: [f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
        let (x, y, z) = (dot(r[0]), dot(r[1]), dot(r[2]));
        if z <= 1e-6 {
            return None;
        }
        let k = &self.intrinsics;
        Some([k.fx * x / z + k.cx, k.fy * y / z + k.cy])
    }

    /// The unit direction, in the base frame, of the ray through pixel position `(u, v)`.
    pub fn ray_base(&self, u: f64, v: f64) -> [f64; 3] {
        let k = &self.intrinsics;
        let (x, y) = ((u - k.cx) / k.fx, (v - k.cy) / k.fy);
        let r = self.base_from_optical();
        let mut d = [0.0; 3];
        for (i, di) in d.iter_mut().enumerate() {
            *di = r[0][i] * x + r[1][i] * y + r[2][i];
        }
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        [d[0] / n, d[1] / n, d[2] / n]
    }
}
