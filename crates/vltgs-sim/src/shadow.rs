//! The world's sunlight on the ground: a shadow map cast once when the world is built, so that
//! a camera shading ground pixels needs no shadow ray.

use crate::raster::Raster;
use crate::scene::Scene;
use glam::Vec3;
use rayon::prelude::*;
use vltgs_core::Point2;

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
    pub fn build(scene: &Scene, r: &Raster, sun: [f32; 3]) -> ShadowMap {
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
