//! A procedural camera frame, for demos, examples and benchmarks when no real image is at hand.

use image::{Rgb, RgbImage};
use nalgebra::Point2;

use crate::CameraModel;

/// What `camera` would see of a flat world: sky above the horizon, and on the ground plane
/// `z = ground_z` (robot frame, metres) a 5 m wide paved path along the robot's x axis with
/// dashed edge lines, grass beside it, and a 1 m checker that makes the perspective readable.
pub fn synthetic_frame(camera: &CameraModel, ground_z: f64) -> RgbImage {
    let i = camera.intrinsics();
    RgbImage::from_fn(i.width, i.height, |u, v| {
        let uv = Point2::new(f64::from(u), f64::from(v));
        match camera.unproject_to_ground(&uv, ground_z) {
            Some(p) if p.x.abs() < 200.0 && p.y.abs() < 200.0 => {
                let checker = ((p.x.floor() + p.y.floor()) as i64).rem_euclid(2) == 0;
                let fade = (1.0 - p.x.hypot(p.y) / 120.0).clamp(0.35, 1.0);
                let base = if p.y.abs() < 2.5 {
                    let edge = (p.y.abs() - 2.35).abs() < 0.08 && p.x.rem_euclid(2.0) < 1.2;
                    if edge {
                        [235.0, 235.0, 225.0]
                    } else if checker {
                        [128.0, 126.0, 122.0]
                    } else {
                        [112.0, 110.0, 106.0]
                    }
                } else if checker {
                    [70.0, 130.0, 55.0]
                } else {
                    [60.0, 115.0, 48.0]
                };
                let haze = [170.0, 190.0, 210.0];
                let c = |k: usize| (base[k] * fade + haze[k] * (1.0 - fade)).round() as u8;
                Rgb([c(0), c(1), c(2)])
            }
            _ => {
                let t = (f64::from(v) / f64::from(i.height)).min(1.0);
                Rgb([(120.0 + 60.0 * t) as u8, (160.0 + 40.0 * t) as u8, (215.0 + 20.0 * t) as u8])
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sky_on_top_ground_at_the_bottom() {
        let cam = CameraModel::d435i_on_husky().resized(320, 180).unwrap();
        let img = synthetic_frame(&cam, 0.0);
        let top = img.get_pixel(160, 2).0;
        let bottom = img.get_pixel(160, 178).0;
        assert!(top[2] > 200, "sky is blue: {top:?}");
        assert!(bottom[2] < 140, "paved ground is grey: {bottom:?}");
    }
}
