//! The workspace's one camera model: pinhole intrinsics, plumb_bob distortion and the mount on
//! the robot. The simulator renders with it, the overlay projects with it, the evaluation and the
//! robot profile build theirs from it; [`CameraModel::d435i_on_husky`] is the one preset.
//!
//! Pixel convention (ROS `sensor_msgs/CameraInfo`, OpenCV): integer pixel coordinates are pixel
//! **centres**. The centre of the top-left pixel is `(0, 0)`, `u` grows to the right and `v`
//! downwards, so pixel `(i, j)` (column `i`, row `j`) covers `[i - 0.5, i + 0.5) x [j - 0.5, j + 0.5)`
//! and a `width x height` image covers `[-0.5, width - 0.5) x [-0.5, height - 0.5)`. A renderer
//! casts the ray of pixel `(i, j)` through `(u, v) = (i, j)`.
//!
//! Frames: the camera frame is the ROS optical frame (x right, y down, z forward, metres); the
//! robot frame is REP-103 (x forward, y left, z up, metres, origin on the ground under the axle
//! centre for the Husky). The mount is `robot_from_camera` (the optical frame's pose on the robot).

// `!(x > 0.0)` is how this module rejects NaN along with the out-of-range values; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod distortion;

use nalgebra::{Isometry3, Matrix3, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

pub use distortion::PlumbBob;

use crate::CoreError;

/// Pinhole intrinsics, pixels, in the convention of the [module docs](self): the centre of the
/// top-left pixel is `(0, 0)`; `u = fx·x/z + cx`, `v = fy·y/z + cy` for a point `(x, y, z)` in the
/// optical frame (before distortion). An image centred on the optical axis has
/// `cx = (width - 1) / 2`, `cy = (height - 1) / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Intrinsics {
    /// Focal length along `u`, pixels.
    pub fx: f64,
    /// Focal length along `v`, pixels.
    pub fy: f64,
    /// Principal point `u`, pixels.
    pub cx: f64,
    /// Principal point `v`, pixels.
    pub cy: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

impl Intrinsics {
    /// Horizontal field of view, radians, of an image centred on its principal point (the edges
    /// are half a pixel beyond the outer pixel centres).
    pub fn hfov(&self) -> f64 {
        2.0 * (0.5 * f64::from(self.width) / self.fx).atan()
    }

    /// Vertical field of view, radians (as [`Intrinsics::hfov`]).
    pub fn vfov(&self) -> f64 {
        2.0 * (0.5 * f64::from(self.height) / self.fy).atan()
    }
}

/// The part of ROS `sensor_msgs/CameraInfo` a monocular camera needs: the raw image's size,
/// `K` (row-major 3x3, pixels) and `D` with its model name. `R` and `P` describe rectification and
/// are not used: projection is onto the raw (distorted) image.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CameraInfo {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// `"plumb_bob"`, or empty when `d` is empty.
    pub distortion_model: String,
    /// Distortion coefficients `[k1, k2, p1, p2, k3]`.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major: `[fx, 0, cx, 0, fy, cy, 0, 0, 1]`, pixels.
    pub k: [f64; 9],
}

/// A calibrated camera mounted on the robot: [`Intrinsics`], [`PlumbBob`] distortion and the
/// mount `robot_from_camera` (optical frame to robot frame; its inverse `camera_from_robot` maps
/// robot coordinates into the camera frame).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CameraModel {
    intrinsics: Intrinsics,
    distortion: PlumbBob,
    camera_from_robot: Isometry3<f64>,
    robot_from_camera: Isometry3<f64>,
    near: f64,
    valid_radius: f64,
}

/// Rotation taking REP-103 body axes (x forward, y left, z up) to optical axes (x right, y down,
/// z forward): `optical = R * body`.
pub fn optical_from_body() -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0))
}

/// `robot_from_camera` (the optical frame's pose) of a camera whose body frame (REP-103 axes, lens
/// looking along its +x) sits at `(x, y, z)` metres in the robot frame, rotated by roll, pitch,
/// yaw radians (extrinsic X-Y-Z as in ROS `tf`; a positive pitch tilts the lens down).
pub fn robot_from_camera_mount(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
    let robot_from_body =
        Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, pitch, yaw));
    let body_from_optical = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&optical_from_body().inverse()),
    );
    robot_from_body * body_from_optical
}

/// `camera_from_robot` of the same mount: the inverse of [`robot_from_camera_mount`].
pub fn camera_from_mount(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
    robot_from_camera_mount(x, y, z, roll, pitch, yaw).inverse()
}

/// Where [`CameraModel::d435i_on_husky`] puts the lens: `[x, y, z]` in the robot frame, metres
/// (0.35 m ahead of the axle centre, centred, 0.65 m above the ground). A robot profile that
/// states its mount as numbers starts from these.
pub const D435I_ON_HUSKY_XYZ: [f64; 3] = [0.35, 0.0, 0.65];
/// How far [`CameraModel::d435i_on_husky`] looks down, degrees (no roll, no yaw).
pub const D435I_ON_HUSKY_PITCH_DOWN_DEG: f64 = 8.0;

fn positive(what: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::OutOfRange { what, expected: "finite and > 0", value })
    }
}

fn finite(what: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() { Ok(value) } else { Err(CoreError::NonFinite { what, value }) }
}

fn image_size(what: &'static str, width: u32, height: u32) -> Result<(), CoreError> {
    for v in [width, height] {
        if v == 0 {
            return Err(CoreError::OutOfRange { what, expected: "width and height > 0 px", value: 0.0 });
        }
    }
    Ok(())
}

impl CameraModel {
    /// Default near plane, metres: points closer to the camera plane than this are cut.
    pub const DEFAULT_NEAR: f64 = 0.05;

    /// A camera from its intrinsics, distortion and `camera_from_robot` (robot to optical frame).
    pub fn new(
        intrinsics: Intrinsics,
        distortion: PlumbBob,
        camera_from_robot: Isometry3<f64>,
    ) -> Result<Self, CoreError> {
        positive("camera fx (px)", intrinsics.fx)?;
        positive("camera fy (px)", intrinsics.fy)?;
        finite("camera cx (px)", intrinsics.cx)?;
        finite("camera cy (px)", intrinsics.cy)?;
        image_size("camera intrinsics image size", intrinsics.width, intrinsics.height)?;
        for (what, v) in [
            ("distortion k1", distortion.k1),
            ("distortion k2", distortion.k2),
            ("distortion p1", distortion.p1),
            ("distortion p2", distortion.p2),
            ("distortion k3", distortion.k3),
        ] {
            finite(what, v)?;
        }
        let t = camera_from_robot.translation.vector;
        let q = camera_from_robot.rotation.coords;
        for v in t.iter().chain(q.iter()) {
            finite("camera_from_robot component", *v)?;
        }
        Ok(Self {
            intrinsics,
            distortion,
            camera_from_robot,
            robot_from_camera: camera_from_robot.inverse(),
            near: Self::DEFAULT_NEAR,
            valid_radius: distortion.valid_radius(),
        })
    }

    /// A camera from its intrinsics, distortion and mount `robot_from_camera` (optical frame to
    /// robot frame, e.g. [`robot_from_camera_mount`] or a `base_link → camera_optical_frame` TF).
    pub fn mounted(
        intrinsics: Intrinsics,
        distortion: PlumbBob,
        robot_from_camera: Isometry3<f64>,
    ) -> Result<Self, CoreError> {
        Self::new(intrinsics, distortion, robot_from_camera.inverse())
    }

    /// A camera from a ROS `CameraInfo` (raw image, `K` and `D`) and its `camera_from_robot`.
    pub fn from_camera_info(info: &CameraInfo, camera_from_robot: Isometry3<f64>) -> Result<Self, CoreError> {
        let distortion = match (info.distortion_model.as_str(), info.d.len()) {
            (_, 0) => PlumbBob::NONE,
            ("plumb_bob", 5) => PlumbBob { k1: info.d[0], k2: info.d[1], p1: info.d[2], p2: info.d[3], k3: info.d[4] },
            (model, n) => {
                return Err(CoreError::UnsupportedDistortion { model: model.to_string(), coefficients: n });
            }
        };
        let k = &info.k;
        if k[1] != 0.0 {
            return Err(CoreError::OutOfRange { what: "CameraInfo K skew (K[1])", expected: "0", value: k[1] });
        }
        if k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
            return Err(CoreError::OutOfRange {
                what: "CameraInfo K bottom-left / last row",
                expected: "[*, 0, *, 0, *, *, 0, 0, 1]",
                value: k[8],
            });
        }
        let intrinsics = Intrinsics { fx: k[0], fy: k[4], cx: k[2], cy: k[5], width: info.width, height: info.height };
        Self::new(intrinsics, distortion, camera_from_robot)
    }

    /// The one preset: an Intel RealSense D435i colour stream at 1280x720 px on the front of a
    /// Clearpath Husky. Every default in the workspace (the simulator's camera, the robot
    /// profile, the overlay examples) is this camera, or this camera [`resized`](Self::resized).
    ///
    /// - Intrinsics: fx = fy = 920 px, principal point on the image centre `(639.5, 359.5)`
    ///   (centre convention of the module docs), no distortion. Factory calibrations of the
    ///   D435i's colour sensor at 1280x720 report fx ≈ fy ≈ 905–935 px (69.4° x 42.5° nominal
    ///   field of view; 920 px gives 69.6° x 42.7°) and plumb_bob coefficients of zero (the colour
    ///   stream is delivered undistorted).
    /// - Mount: the lens 0.35 m ahead of the robot origin (on the ground under the axle centre),
    ///   centred, 0.65 m above the ground, pitched 8° down, so the ground from ~1.5 m ahead is in
    ///   view and the horizon sits in the upper third.
    ///
    /// Replace both with your unit's `CameraInfo` and `tf` when you have them.
    pub fn d435i_on_husky() -> Self {
        let intrinsics = Intrinsics { fx: 920.0, fy: 920.0, cx: 639.5, cy: 359.5, width: 1280, height: 720 };
        let [x, y, z] = D435I_ON_HUSKY_XYZ;
        let robot_from_camera = robot_from_camera_mount(x, y, z, 0.0, D435I_ON_HUSKY_PITCH_DOWN_DEG.to_radians(), 0.0);
        Self {
            intrinsics,
            distortion: PlumbBob::NONE,
            camera_from_robot: robot_from_camera.inverse(),
            robot_from_camera,
            near: Self::DEFAULT_NEAR,
            valid_radius: PlumbBob::NONE.valid_radius(),
        }
    }

    /// The same camera with another near plane, metres (> 0).
    pub fn with_near_plane(mut self, near: f64) -> Result<Self, CoreError> {
        self.near = positive("camera near plane (m)", near)?;
        Ok(self)
    }

    /// The same camera on another mount `robot_from_camera`.
    pub fn with_mount(&self, robot_from_camera: Isometry3<f64>) -> Result<Self, CoreError> {
        Ok(Self { near: self.near, ..Self::mounted(self.intrinsics, self.distortion, robot_from_camera)? })
    }

    /// The same camera for the image resized to `width` x `height` pixels (same field of view
    /// per axis; pixels stay square only when the aspect ratio is kept).
    pub fn resized(&self, width: u32, height: u32) -> Result<Self, CoreError> {
        image_size("resized camera image size", width, height)?;
        let sx = f64::from(width) / f64::from(self.intrinsics.width);
        let sy = f64::from(height) / f64::from(self.intrinsics.height);
        let i = self.intrinsics;
        // Pixel centres sit at integer coordinates, so the image edge is at -0.5.
        let intrinsics = Intrinsics {
            fx: i.fx * sx,
            fy: i.fy * sy,
            cx: (i.cx + 0.5) * sx - 0.5,
            cy: (i.cy + 0.5) * sy - 0.5,
            width,
            height,
        };
        Ok(Self { intrinsics, ..*self })
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The distortion.
    pub fn distortion(&self) -> &PlumbBob {
        &self.distortion
    }

    /// The extrinsics, robot frame to optical camera frame.
    pub fn camera_from_robot(&self) -> &Isometry3<f64> {
        &self.camera_from_robot
    }

    /// The mount, optical camera frame to robot frame: where the lens is (translation, metres)
    /// and how the optical axes lie (the rotation's columns are x right, y down, z forward).
    pub fn robot_from_camera(&self) -> &Isometry3<f64> {
        &self.robot_from_camera
    }

    /// The near plane, metres.
    pub fn near(&self) -> f64 {
        self.near
    }

    /// Largest normalised radius the distortion model is trusted at (see [`PlumbBob::valid_radius`]).
    pub fn valid_radius(&self) -> f64 {
        self.valid_radius
    }

    /// Normalised, undistorted coordinates to pixels (applies distortion). `None` beyond the
    /// distortion's valid radius.
    pub fn normalized_to_pixel(&self, x: f64, y: f64) -> Option<Point2<f64>> {
        if x * x + y * y > self.valid_radius * self.valid_radius {
            return None;
        }
        let (xd, yd) = self.distortion.distort(x, y);
        let i = &self.intrinsics;
        Some(Point2::new(i.fx * xd + i.cx, i.fy * yd + i.cy))
    }

    /// Pixels to normalised, undistorted coordinates (removes distortion). `None` where the
    /// lens model has no inverse or the result lies beyond the valid radius.
    pub fn pixel_to_normalized(&self, uv: &Point2<f64>) -> Option<(f64, f64)> {
        let i = &self.intrinsics;
        let (x, y) = self.distortion.undistort((uv.x - i.cx) / i.fx, (uv.y - i.cy) / i.fy)?;
        (x * x + y * y <= self.valid_radius * self.valid_radius).then_some((x, y))
    }

    /// Projects a point in the camera (optical) frame, metres, to pixels. `None` when it lies
    /// nearer than the near plane (or behind the camera) or outside the distortion's valid radius.
    /// The pixel may lie outside the image: see [`CameraModel::contains`].
    pub fn project_camera_point(&self, p: &Point3<f64>) -> Option<Point2<f64>> {
        if !(p.z >= self.near) {
            return None;
        }
        self.normalized_to_pixel(p.x / p.z, p.y / p.z)
    }

    /// Projects a point in the robot frame, metres, to pixels (see [`CameraModel::project_camera_point`]).
    pub fn project(&self, robot_point: &Point3<f64>) -> Option<Point2<f64>> {
        self.project_camera_point(&(self.camera_from_robot * robot_point))
    }

    /// True when the pixel coordinate lies on the image (`[-0.5, width - 0.5)` and likewise in `v`).
    pub fn contains(&self, uv: &Point2<f64>) -> bool {
        let (w, h) = (f64::from(self.intrinsics.width), f64::from(self.intrinsics.height));
        uv.x >= -0.5 && uv.x < w - 0.5 && uv.y >= -0.5 && uv.y < h - 0.5
    }

    /// The viewing ray through a pixel position, as a unit vector in the robot frame (`None` as
    /// for [`CameraModel::pixel_to_normalized`]). The ray of pixel `(i, j)` is the one through
    /// `(i as f64, j as f64)` (pixel centres are integers).
    pub fn pixel_ray(&self, uv: &Point2<f64>) -> Option<Vector3<f64>> {
        let (x, y) = self.pixel_to_normalized(uv)?;
        Some(self.robot_from_camera.transform_vector(&Vector3::new(x, y, 1.0).normalize()))
    }

    /// Intersects the viewing ray through a pixel with the horizontal plane `z = ground_z`
    /// (robot frame, metres). `None` when the ray points at or above the horizon, or when the
    /// hit is nearer to the camera than the near plane, or the pixel has no ray.
    pub fn unproject_to_ground(&self, uv: &Point2<f64>, ground_z: f64) -> Option<Point3<f64>> {
        let origin = Point3::from(self.robot_from_camera.translation.vector);
        let ray = self.pixel_ray(uv)?;
        if !(ray.z < -1e-12) {
            return None;
        }
        let t = (ground_z - origin.z) / ray.z;
        if !(t > 0.0) || !t.is_finite() {
            return None;
        }
        let hit = origin + ray * t;
        let depth = (self.camera_from_robot * hit).z;
        (depth >= self.near).then_some(hit)
    }
}

#[cfg(test)]
mod tests;
