//! How the colour camera sees a world: [`Camera::render`] casts a ray per pixel into the scene
//! and shades what it hits under the world's sun. The camera model itself is in `camera.rs`;
//! the world knows nothing of it.

use crate::camera::Camera;
use crate::scene::Tag;
use crate::world::World;
use glam::Vec3;
use image::{Rgb, RgbImage};
use nalgebra::Point3;
use rayon::prelude::*;
use vltgs_core::{CameraModel, Point2, Pose2};

fn sky(dir: Vec3) -> [f32; 3] {
    let t = dir.z.clamp(0.0, 1.0).sqrt();
    [200.0 + (95.0 - 200.0) * t, 214.0 + (145.0 - 214.0) * t, 228.0 + (215.0 - 228.0) * t]
}

const HORIZON: [f32; 3] = [200.0, 212.0, 224.0];

/// The rays of a camera placed in a world: pixel `(i, j)` looks along the model's ray through
/// `(u, v) = (i, j)` (pixel centres are integers, `vltgs_core::camera`), rotated by the robot's
/// heading. Built once per image, so each pixel costs a few multiply-adds.
pub(crate) struct Rays<'a> {
    model: &'a CameraModel,
    pub(crate) origin: Vec3,
    /// The optical x, y and z axes in the world frame.
    axes: [Vec3; 3],
    /// `[fx, fy, cx, cy]`, used directly when the lens has no distortion.
    k: [f32; 4],
    undistorted: bool,
}

impl<'a> Rays<'a> {
    pub(crate) fn new(model: &'a CameraModel, world: &World, world_from_robot: &Pose2) -> Rays<'a> {
        let ground_z = world.robot_ground_height(&world_from_robot.translation());
        let mount = model.robot_from_camera();
        let t = mount.translation.vector;
        let o = world_from_robot.transform_point(&Point2::new(t.x, t.y));
        let origin = Vec3::new(o.x as f32, o.y as f32, (ground_z + t.z) as f32);
        let (s, c) = world_from_robot.theta.sin_cos();
        let r = mount.rotation.to_rotation_matrix();
        let axis = |i: usize| {
            let v = r.matrix().column(i);
            Vec3::new((c * v[0] - s * v[1]) as f32, (s * v[0] + c * v[1]) as f32, v[2] as f32)
        };
        let i = model.intrinsics();
        Rays {
            model,
            origin,
            axes: [axis(0), axis(1), axis(2)],
            k: [i.fx as f32, i.fy as f32, i.cx as f32, i.cy as f32],
            undistorted: model.distortion().is_none(),
        }
    }

    /// The unit direction (world frame) of pixel `(col, row)`; `None` where the lens model has
    /// no ray.
    pub(crate) fn dir(&self, col: u32, row: u32) -> Option<Vec3> {
        let (x, y) = if self.undistorted {
            let [fx, fy, cx, cy] = self.k;
            ((col as f32 - cx) / fx, (row as f32 - cy) / fy)
        } else {
            let (x, y) = self.model.pixel_to_normalized(&nalgebra::Point2::new(f64::from(col), f64::from(row)))?;
            (x as f32, y as f32)
        };
        let [ex, ey, ez] = self.axes;
        Some((ex * x + ey * y + ez).normalize())
    }
}

impl Camera {
    /// The image this camera takes of `world` with the robot at `world_from_robot`: one ray per
    /// pixel centre into the scene, Lambert shading under the world's sun, shadows (from the
    /// world's shadow map on the ground, a shadow ray elsewhere) when [`Camera::shadows`] is set,
    /// sky and distance haze. A pixel the lens model has no ray for is black.
    pub fn render(&self, world: &World, world_from_robot: &Pose2) -> RgbImage {
        let k = self.model.intrinsics();
        let (w, h) = (k.width as usize, k.height as usize);
        let rays = Rays::new(&self.model, world, world_from_robot);
        let sun = Vec3::from(world.sun);
        let mut buf = vec![0u8; w * h * 3];
        buf.par_chunks_mut(w * 3).enumerate().for_each(|(row, out)| {
            for col in 0..w {
                let Some(dir) = rays.dir(col as u32, row as u32) else { continue };
                let px = shade(world, rays.origin, dir, sun, self.shadows);
                for ch in 0..3 {
                    out[col * 3 + ch] = px[ch].clamp(0.0, 255.0) as u8;
                }
            }
        });
        RgbImage::from_raw(k.width, k.height, buf)
            .unwrap_or_else(|| RgbImage::from_pixel(k.width, k.height, Rgb([0, 0, 0])))
    }

    /// What pixel `(col, row)` of [`Camera::render`]'s image shows: the point its ray hits
    /// first, in the robot frame (x forward, y left, z up from the ground under the robot,
    /// metres), or `None` for sky and pixels without a ray. Ground truth for checking a camera
    /// model against the renderer.
    pub fn hit_robot(&self, world: &World, world_from_robot: &Pose2, col: u32, row: u32) -> Option<Point3<f64>> {
        let rays = Rays::new(&self.model, world, world_from_robot);
        let dir = rays.dir(col, row)?;
        let hit = world.scene.cast(rays.origin, dir, 400.0)?;
        let p = rays.origin + dir * hit.toi;
        let xy = world_from_robot.inverse().transform_point(&Point2::new(f64::from(p.x), f64::from(p.y)));
        let ground_z = world.robot_ground_height(&world_from_robot.translation());
        Some(Point3::new(xy.x, xy.y, f64::from(p.z) - ground_z))
    }
}

fn shade(world: &World, origin: Vec3, dir: Vec3, sun: Vec3, shadows: bool) -> [f32; 3] {
    let Some(hit) = world.scene.cast(origin, dir, 400.0) else {
        return sky(dir);
    };
    let p = origin + dir * hit.toi;
    let n = hit.normal;
    let albedo = match hit.tag {
        Tag::Ground { side } => {
            if n.z > 0.7 {
                world.raster.albedo_at(p.x as f64, p.y as f64)
            } else {
                side
            }
        }
        Tag::Object { colour, .. } => colour,
        Tag::Building { facade, yaw } => facade_colour(p, n, facade, yaw),
    };
    let lambert = n.dot(sun).max(0.0);
    let ground_top = matches!(hit.tag, Tag::Ground { .. }) && n.z > 0.7;
    let lit = if shadows && ground_top {
        lambert * world.shadow.light_at(p.x, p.y)
    } else if shadows && lambert > 0.0 {
        let from = p + n * 0.01;
        if world.scene.cast_toi(from, sun, 40.0).is_some() { 0.0 } else { lambert }
    } else {
        lambert
    };
    let k = 0.48 + 0.62 * lit;
    let haze = 1.0 - (-hit.toi / 220.0).exp();
    let mut out = [0.0; 3];
    for ch in 0..3 {
        out[ch] = albedo[ch] * k * (1.0 - haze) + HORIZON[ch] * haze;
    }
    out
}

/// A facade with storeys of windows; the roof is grey.
fn facade_colour(p: Vec3, n: Vec3, facade: [f32; 3], _yaw: f32) -> [f32; 3] {
    if n.z > 0.7 {
        return [118.0, 116.0, 112.0];
    }
    let t = Vec3::new(-n.y, n.x, 0.0);
    let u = p.x * t.x + p.y * t.y;
    let z = p.z;
    let storey = 3.4;
    let bay = 2.6;
    let zs = z.rem_euclid(storey);
    let us = u.rem_euclid(bay);
    if z < 0.35 {
        return [facade[0] * 0.6, facade[1] * 0.6, facade[2] * 0.6]; // plinth
    }
    if (1.0..2.6).contains(&zs) && (0.5..2.0).contains(&us) {
        if (1.72..1.8).contains(&zs) || (1.2..1.28).contains(&us) {
            return [210.0, 210.0, 205.0]; // window frame bars
        }
        return [70.0, 92.0, 112.0]; // glass
    }
    facade
}
