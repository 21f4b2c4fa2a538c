//! Projection of LiDAR scans into the image, and depth-coloured drawing to check calibration.

use image::{Rgb, RgbImage};
use nalgebra::{Isometry3, Point2, Point3};
use vltgs_core::LidarPoint;

use crate::CameraModel;

/// A LiDAR point that landed on the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectedPoint {
    /// Pixel position (OpenCV convention).
    pub pixel: Point2<f64>,
    /// Depth along the optical axis, metres.
    pub depth: f64,
    /// Index of the point in the input slice.
    pub index: usize,
}

/// Projects LiDAR points (sensor frame, metres) into the image; `robot_from_lidar` places the
/// sensor on the robot (identity when the robot frame is the LiDAR's, as for KITTI). Points
/// nearer than the near plane or off the image are left out.
pub(crate) fn project_points(
    cam: &CameraModel,
    points: &[LidarPoint],
    robot_from_lidar: &Isometry3<f64>,
) -> Vec<ProjectedPoint> {
    let camera_from_lidar = cam.camera_from_robot() * robot_from_lidar;
    let mut out = Vec::with_capacity(points.len() / 4);
    for (index, p) in points.iter().enumerate() {
        let c = camera_from_lidar * Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
        if let Some(pixel) = cam.project_camera_point(&c)
            && cam.contains(&pixel)
        {
            out.push(ProjectedPoint { pixel, depth: c.z, index });
        }
    }
    out
}

/// A perceptual rainbow (Google's Turbo, polynomial fit) for `t` in [0, 1]: blue (near) to red (far).
pub fn turbo(t: f64) -> Rgb<u8> {
    let t = t.clamp(0.0, 1.0);
    let r =
        0.13572138 + t * (4.6153926 + t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
    let g = 0.09140261 + t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
    let b =
        0.1066733 + t * (12.64194608 + t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
    let q = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Rgb([q(r), q(g), q(b)])
}

/// Draws projected points as small squares of `size` pixels, coloured by depth from
/// `near` (blue) to `far` (red) metres. Far points are drawn first so near ones stay on top.
pub fn draw_depth_points(img: &mut RgbImage, points: &[ProjectedPoint], near: f64, far: f64, size: u32) {
    let mut order: Vec<&ProjectedPoint> = points.iter().collect();
    order.sort_by(|a, b| b.depth.total_cmp(&a.depth));
    let span = (far - near).max(1e-9);
    let (side, half) = (size.max(1), i64::from(size / 2));
    for p in order {
        let (cx, cy) = (p.pixel.x.round() as i64, p.pixel.y.round() as i64);
        vltgs_core::draw::fill_rect(img, cx - half, cy - half, side, side, turbo((p.depth - near) / span));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::OverlayCamera;

    #[test]
    fn only_points_in_front_and_on_the_image_are_kept() {
        let cam = CameraModel::d435i_on_husky();
        let pts = [
            LidarPoint::xyz(5.0, 0.0, 0.0),
            LidarPoint::xyz(-5.0, 0.0, 0.0),
            LidarPoint::xyz(5.0, 50.0, 0.0),
            LidarPoint::xyz(8.0, 1.0, 1.0),
        ];
        let out = cam.project_points(&pts, &Isometry3::identity());
        assert_eq!(out.iter().map(|p| p.index).collect::<Vec<_>>(), vec![0, 3]);
        assert!(out[0].depth > 4.0 && out[0].depth < 5.0);
        let mut img = RgbImage::new(1280, 720);
        draw_depth_points(&mut img, &out, 1.0, 20.0, 3);
        let p = out[0].pixel;
        assert_ne!(img.get_pixel(p.x.round() as u32, p.y.round() as u32).0, [0, 0, 0]);
    }

    #[test]
    fn turbo_runs_from_blue_to_red() {
        let (a, b) = (turbo(0.1), turbo(0.95));
        assert!(a.0[2] > a.0[0] && b.0[0] > b.0[2], "{a:?} {b:?}");
    }
}
