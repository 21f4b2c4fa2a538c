//! What this crate adds to the workspace's one camera model ([`vltgs_core::camera`]): projection of
//! polylines and ground paths clipped to the image, LiDAR points on the image, and cameras of
//! rectified images given as projection matrices. The model itself (intrinsics with the pixel
//! centre convention, plumb_bob distortion, the mount, the D435i-on-Husky preset) lives in
//! `vltgs-core` and is re-exported here.

use nalgebra::{Isometry3, Matrix3x4, Matrix4, Point2, Point3};
use vltgs_core::{LidarPoint, Path2};

use crate::{CameraModel, GroundProjection, OverlayError, ProjectedPath, ProjectedPoint, depth, project, rectified};

/// Overlay operations on a [`CameraModel`]; bring the trait into scope
/// (`use vltgs_overlay::OverlayCamera;`) to call them as methods.
pub trait OverlayCamera: Sized {
    /// The camera of a rectified image: `image_from_rect` is its 3x4 projection
    /// `P = K [I | K⁻¹ p]` (pixels; `p` the stereo baseline term, e.g. KITTI's `P2`), and
    /// `rect_from_robot` the 4x4 rigid transform from the robot frame into the rectified frame
    /// (metres; KITTI: `R0_rect · Tr_velo_to_cam`, with the Velodyne frame as the robot frame).
    /// Rectified images have no distortion. The matrices do not hold the image size, which
    /// differs per drive (e.g. 1242 x 375 px for KITTI).
    ///
    /// A point `X` of the robot frame lands where the homogeneous product
    /// `image_from_rect · rect_from_robot · X` says.
    fn from_projection(
        image_from_rect: &Matrix3x4<f64>,
        rect_from_robot: &Matrix4<f64>,
        width: u32,
        height: u32,
    ) -> Result<Self, OverlayError>;

    /// Projects a polyline given in the robot frame (metres) into pixel runs clipped to the
    /// image grown by `margin` pixels. Segments crossing the near plane are cut at it, not
    /// dropped; points behind the camera never reach the image.
    fn project_polyline(&self, robot_points: &[Point3<f64>], max_step: f64, margin: f64) -> Vec<Vec<Point2<f64>>>;

    /// Projects a ground path (robot frame, metres) into the image; see [`GroundProjection`].
    fn project_ground_path(&self, path: &Path2, opts: &GroundProjection) -> Result<ProjectedPath, OverlayError>;

    /// Projects LiDAR points (sensor frame, metres) into the image; `robot_from_lidar` places the
    /// sensor on the robot (identity when the robot frame is the LiDAR's, as for KITTI). Points
    /// nearer than the near plane or off the image are left out.
    fn project_points(&self, points: &[LidarPoint], robot_from_lidar: &Isometry3<f64>) -> Vec<ProjectedPoint>;
}

impl OverlayCamera for CameraModel {
    fn from_projection(
        image_from_rect: &Matrix3x4<f64>,
        rect_from_robot: &Matrix4<f64>,
        width: u32,
        height: u32,
    ) -> Result<Self, OverlayError> {
        rectified::from_projection(image_from_rect, rect_from_robot, width, height)
    }

    fn project_polyline(&self, robot_points: &[Point3<f64>], max_step: f64, margin: f64) -> Vec<Vec<Point2<f64>>> {
        project::project_polyline(self, robot_points, max_step, margin)
    }

    fn project_ground_path(&self, path: &Path2, opts: &GroundProjection) -> Result<ProjectedPath, OverlayError> {
        project::project_ground_path(self, path, opts)
    }

    fn project_points(&self, points: &[LidarPoint], robot_from_lidar: &Isometry3<f64>) -> Vec<ProjectedPoint> {
        depth::project_points(self, points, robot_from_lidar)
    }
}
