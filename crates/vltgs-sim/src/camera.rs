//! A pinhole colour camera (RealSense D435i-like) that ray-casts every pixel into the scene.

use crate::error::{SimError, in_range, positive};
use crate::scene::Tag;
use crate::world::World;
use glam::Vec3;
use image::{Rgb, RgbImage};
use rayon::prelude::*;
use vltgs_core::{Point2, Pose2};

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

fn sky(dir: Vec3) -> [f32; 3] {
    let t = dir.z.clamp(0.0, 1.0).sqrt();
    [200.0 + (95.0 - 200.0) * t, 214.0 + (145.0 - 214.0) * t, 228.0 + (215.0 - 228.0) * t]
}

const HORIZON: [f32; 3] = [200.0, 212.0, 224.0];

impl World {
    /// The camera image seen from `world_from_base`, using the world's camera settings.
    pub fn render(&self, world_from_base: &Pose2) -> RgbImage {
        self.render_with(world_from_base, &self.config.camera)
    }

    /// The camera image seen from `world_from_base` by a given camera.
    pub fn render_with(&self, world_from_base: &Pose2, cam: &Camera) -> RgbImage {
        let k = cam.intrinsics;
        let (w, h) = (k.width as usize, k.height as usize);
        let base_z = self.base_height(&world_from_base.translation());
        let o = world_from_base.transform_point(&Point2::new(cam.base_from_camera_xyz[0], cam.base_from_camera_xyz[1]));
        let origin = Vec3::new(o.x as f32, o.y as f32, (base_z + cam.base_from_camera_xyz[2]) as f32);
        let (s, c) = world_from_base.theta.sin_cos();
        let sun = Vec3::from(self.sun);
        let mut buf = vec![0u8; w * h * 3];
        // the optical-to-world rotation once, so each pixel costs a few multiply-adds
        let r = cam.base_from_optical();
        let rot = |v: [f64; 3]| Vec3::new((c * v[0] - s * v[1]) as f32, (s * v[0] + c * v[1]) as f32, v[2] as f32);
        let (ex, ey, ez) = (rot(r[0]), rot(r[1]), rot(r[2]));
        let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
        buf.par_chunks_mut(w * 3).enumerate().for_each(|(row, out)| {
            let y = (row as f32 + 0.5 - cy) / fy;
            let base = ey * y + ez;
            for col in 0..w {
                let x = (col as f32 + 0.5 - cx) / fx;
                let dir = (ex * x + base).normalize();
                let px = self.shade(origin, dir, sun, cam.shadows);
                for ch in 0..3 {
                    out[col * 3 + ch] = px[ch].clamp(0.0, 255.0) as u8;
                }
            }
        });
        RgbImage::from_raw(k.width, k.height, buf)
            .unwrap_or_else(|| RgbImage::from_pixel(k.width, k.height, Rgb([0, 0, 0])))
    }

    fn shade(&self, origin: Vec3, dir: Vec3, sun: Vec3, shadows: bool) -> [f32; 3] {
        let Some(hit) = self.scene.cast(origin, dir, 400.0) else {
            return sky(dir);
        };
        let p = origin + dir * hit.toi;
        let n = hit.normal;
        let albedo = match hit.tag {
            Tag::Ground { side } => {
                if n.z > 0.7 {
                    self.raster.albedo_at(p.x as f64, p.y as f64)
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
            lambert * self.shadow.light_at(p.x, p.y)
        } else if shadows && lambert > 0.0 {
            let from = p + n * 0.01;
            if self.scene.cast_toi(from, sun, 40.0).is_some() { 0.0 } else { lambert }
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

/// Cell size of the ground shadow map, metres.
pub(crate) const SHADOW_RES: f32 = 0.1;

/// Which ground is in the sun: one ray towards the sun per cell, cast when the world is built,
/// so rendering ground pixels needs no shadow ray (soft edges come from bilinear filtering).
#[derive(Debug, Clone)]
pub(crate) struct ShadowMap {
    x0: f32,
    y0: f32,
    w: usize,
    h: usize,
    light: Vec<u8>,
}

impl ShadowMap {
    pub fn build(scene: &crate::scene::Scene, r: &crate::raster::Raster, sun: [f32; 3]) -> ShadowMap {
        let (x0, y0) = (r.x0 as f32, r.y0 as f32);
        let w = ((r.w as f64 * r.res) as f32 / SHADOW_RES).ceil() as usize;
        let h = ((r.h as f64 * r.res) as f32 / SHADOW_RES).ceil() as usize;
        let sun = Vec3::from(sun);
        let light = (0..w * h)
            .into_par_iter()
            .map(|i| {
                let (ix, iy) = (i % w, i / w);
                let x = x0 + (ix as f32 + 0.5) * SHADOW_RES;
                let y = y0 + (iy as f32 + 0.5) * SHADOW_RES;
                let z = r.index(&Point2::new(x as f64, y as f64)).map_or(0.0, |j| r.height[j]);
                let from = Vec3::new(x, y, z + 0.03);
                if scene.cast_toi(from, sun, 40.0).is_some() { 0 } else { 255 }
            })
            .collect();
        ShadowMap { x0, y0, w, h, light }
    }

    /// Sunlit fraction in [0, 1] at a world point, bilinearly filtered; 1 outside the map.
    pub fn light_at(&self, x: f32, y: f32) -> f32 {
        let fx = (x - self.x0) / SHADOW_RES - 0.5;
        let fy = (y - self.y0) / SHADOW_RES - 0.5;
        if fx < 0.0 || fy < 0.0 || fx >= (self.w - 1) as f32 || fy >= (self.h - 1) as f32 {
            return 1.0;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        let (tx, ty) = (fx - ix as f32, fy - iy as f32);
        let i = iy * self.w + ix;
        let l = |j: usize| self.light[j] as f32 / 255.0;
        let top = l(i) + (l(i + 1) - l(i)) * tx;
        let bot = l(i + self.w) + (l(i + self.w + 1) - l(i + self.w)) * tx;
        top + (bot - top) * ty
    }
}
