//! How the VLP-16 sweeps a world: [`Vlp16::scan`] casts every firing into the scene from where
//! the moving robot is at that firing's time. The LiDAR model itself is in `lidar.rs`; the world
//! knows nothing of it.

use crate::lidar::{LidarScan, Vlp16};
use crate::scene::Tag;
use crate::world::World;
use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use vltgs_core::{LidarPoint, Point2, PointCloud, Pose2, Twist2};

fn mix_seed(a: u64, b: u64) -> u64 {
    let mut h = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h ^= h >> 31;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^ (h >> 29)
}

impl Vlp16 {
    /// One revolution through `world`, starting at time `stamp` (seconds) with the robot at
    /// `world_from_robot` and moving with `twist` during the sweep. The noise is seeded from the
    /// world's seed and `stamp`, so the same call gives the same scan.
    pub fn scan(&self, world: &World, world_from_robot: &Pose2, twist: &Twist2, stamp: f64) -> LidarScan {
        let ground_z = world.robot_ground_height(&world_from_robot.translation());
        let scan_seed = mix_seed(world.seed, stamp.to_bits());
        let noise = Normal::new(0.0, self.range_noise_sigma.max(0.0))
            .unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero sigma is valid"));
        let [pitch, roll] = self.robot_from_lidar_pitch_roll;
        let (sp, cp, sr, cr) = (pitch.sin() as f32, pitch.cos() as f32, roll.sin() as f32, roll.cos() as f32);
        let elev: Vec<(f32, f32)> = (0..self.rings)
            .map(|r| {
                let e = self.elevation(r);
                (e.cos() as f32, e.sin() as f32)
            })
            .collect();
        let columns: Vec<Vec<(f32, LidarPoint)>> = (0..self.columns)
            .into_par_iter()
            .map(|c| {
                let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(scan_seed, c as u64));
                let t = self.column_time(c);
                let world_from_lidar = world_from_robot.compose(&twist.integrate(t)).compose(&self.robot_from_lidar());
                let origin = Vec3::new(
                    world_from_lidar.x as f32,
                    world_from_lidar.y as f32,
                    (ground_z + self.robot_from_lidar_xyz[2]) as f32,
                );
                let az = self.azimuth(c);
                let (sa, ca) = (az.sin() as f32, az.cos() as f32);
                let (sw, cw) = (world_from_lidar.theta.sin() as f32, world_from_lidar.theta.cos() as f32);
                let mut out = Vec::with_capacity(self.rings);
                for (ring, &(ce, se)) in elev.iter().enumerate() {
                    let local = Vec3::new(ce * ca, ce * sa, se);
                    // sensor frame -> level frame: roll about x, then pitch about y
                    let rolled = Vec3::new(local.x, cr * local.y - sr * local.z, sr * local.y + cr * local.z);
                    let level = Vec3::new(cp * rolled.x + sp * rolled.z, rolled.y, -sp * rolled.x + cp * rolled.z);
                    let dir = Vec3::new(cw * level.x - sw * level.y, sw * level.x + cw * level.y, level.z);
                    let drop = rng.random::<f64>() < self.dropout;
                    let n = noise.sample(&mut rng) as f32;
                    let hit = world.scene.cast(origin, dir, self.max_range as f32);
                    let point = match hit {
                        Some(h) if !drop && (h.toi as f64) >= self.min_range => {
                            let r = (h.toi + n).max(0.0);
                            let p = origin + dir * h.toi;
                            let reflect = match h.tag {
                                Tag::Ground { .. } if h.normal.z > 0.7 => {
                                    world.raster.reflect_at(&Point2::new(p.x as f64, p.y as f64))
                                }
                                Tag::Ground { .. } => 0.3,
                                Tag::Object { reflect, .. } => reflect,
                                Tag::Building { .. } => 0.25,
                            };
                            let cos_inc = (-dir.dot(h.normal)).clamp(0.05, 1.0);
                            let intensity = (255.0 * reflect * cos_inc.sqrt()).clamp(0.0, 255.0);
                            (
                                r,
                                LidarPoint {
                                    x: local.x * r,
                                    y: local.y * r,
                                    z: local.z * r,
                                    intensity,
                                    ring: Some(ring as u16),
                                    time: t as f32,
                                },
                            )
                        }
                        _ => (
                            f32::NAN,
                            LidarPoint {
                                x: f32::NAN,
                                ring: Some(ring as u16),
                                time: t as f32,
                                ..LidarPoint::default()
                            },
                        ),
                    };
                    out.push(point);
                }
                out
            })
            .collect();
        let mut ranges = vec![f32::NAN; self.rings * self.columns];
        let mut points = Vec::with_capacity(self.rings * self.columns);
        for (c, col) in columns.into_iter().enumerate() {
            for (ring, (r, p)) in col.into_iter().enumerate() {
                ranges[ring * self.columns + c] = r;
                if r.is_finite() {
                    points.push(p);
                }
            }
        }
        LidarScan {
            cloud: PointCloud::new(points),
            ranges,
            rings: self.rings,
            columns: self.columns,
            stamp,
            world_from_robot: *world_from_robot,
        }
    }
}
