//! A Velodyne VLP-16 model: 16 rings, 0.2° azimuth steps, range noise, dropouts, and the motion of
//! the robot during the 0.1 s sweep.

use crate::error::{SimError, in_range, non_negative, positive};
use crate::scene::Tag;
use crate::world::World;
use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use vltgs_core::{LidarPoint, Point2, PointCloud, Pose2, Twist2};

/// VLP-16 parameters (datasheet values by default) and its mount on the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Vlp16 {
    /// Number of lasers (rings), 16.
    pub rings: usize,
    /// Elevation of ring 0 (the lowest beam), degrees; -15°.
    pub lowest_elevation_deg: f64,
    /// Elevation step between rings, degrees; 2°.
    pub elevation_step_deg: f64,
    /// Firings per revolution; 1800 (0.2° at 10 Hz).
    pub columns: usize,
    /// Revolutions per second, Hz; 10.
    pub rotation_hz: f64,
    /// Farthest return, metres; 100.
    pub max_range: f64,
    /// Nearest return (closer hits are dropped), metres; 0.5.
    pub min_range: f64,
    /// Standard deviation of the Gaussian range noise, metres; 0.02 (datasheet: ±3 cm).
    pub range_noise_sigma: f64,
    /// Probability that a return is lost at random, [0, 1); 0.003.
    pub dropout: f64,
    /// Sensor origin in the robot base frame (x forward, y left, z up from the ground), metres.
    /// Default: on a Husky's top plate mast, 0.70 m above the ground, over the base origin.
    pub base_from_lidar_xyz: [f64; 3],
    /// Sensor yaw in the base frame, radians.
    pub base_from_lidar_yaw: f64,
    /// Sensor pitch (positive tilts the front down, REP-103 rotation about y) and roll (about
    /// x), radians, applied after the yaw. Real mounts are a few degrees off level; the
    /// generator's training data draws them so that it does not rely on one rig's ring geometry.
    pub base_from_lidar_pitch_roll: [f64; 2],
}

impl Default for Vlp16 {
    fn default() -> Self {
        Vlp16 {
            rings: 16,
            lowest_elevation_deg: -15.0,
            elevation_step_deg: 2.0,
            columns: 1800,
            rotation_hz: 10.0,
            max_range: 100.0,
            min_range: 0.5,
            range_noise_sigma: 0.02,
            dropout: 0.003,
            base_from_lidar_xyz: [0.0, 0.0, 0.70],
            base_from_lidar_yaw: 0.0,
            base_from_lidar_pitch_roll: [0.0, 0.0],
        }
    }
}

impl Vlp16 {
    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("lidar rings", "in [1, 128]", self.rings as f64, 1.0, 128.0)?;
        in_range("lidar columns", "in [1, 36000]", self.columns as f64, 1.0, 36000.0)?;
        in_range("lowest elevation (deg)", "in [-89, 89]", self.lowest_elevation_deg, -89.0, 89.0)?;
        non_negative("elevation step (deg)", self.elevation_step_deg)?;
        positive("rotation rate (Hz)", self.rotation_hz)?;
        positive("max range (m)", self.max_range)?;
        in_range("min range (m)", "in [0, max range)", self.min_range, 0.0, self.max_range)?;
        non_negative("range noise sigma (m)", self.range_noise_sigma)?;
        in_range("dropout probability", "in [0, 1)", self.dropout, 0.0, 0.999)?;
        for v in self.base_from_lidar_xyz {
            in_range("lidar mount offset (m)", "in [-5, 5] m", v, -5.0, 5.0)?;
        }
        for v in self.base_from_lidar_pitch_roll {
            in_range("lidar mount pitch/roll (rad)", "in [-0.5, 0.5] rad", v, -0.5, 0.5)?;
        }
        Ok(())
    }

    /// Elevation of a ring, radians.
    pub fn elevation(&self, ring: usize) -> f64 {
        (self.lowest_elevation_deg + self.elevation_step_deg * ring as f64).to_radians()
    }

    /// Azimuth of a column in the sensor frame, radians (counter-clockwise from x; the head
    /// spins clockwise seen from above, so it decreases with the column).
    pub fn azimuth(&self, column: usize) -> f64 {
        -(column as f64) * std::f64::consts::TAU / self.columns as f64
    }

    /// Time of a column's firing after the scan's stamp, seconds.
    pub fn column_time(&self, column: usize) -> f64 {
        column as f64 / (self.columns as f64 * self.rotation_hz)
    }

    /// The sensor's pose in the base frame (planar part).
    pub fn base_from_lidar(&self) -> Pose2 {
        Pose2::new(self.base_from_lidar_xyz[0], self.base_from_lidar_xyz[1], self.base_from_lidar_yaw)
    }
}

/// One revolution of the LiDAR.
#[derive(Debug, Clone, PartialEq)]
pub struct LidarScan {
    /// The returns, each in the sensor frame at its own firing time (as a Velodyne driver
    /// reports them, without motion compensation), with ring and time after `stamp`.
    pub cloud: PointCloud,
    /// Organised ranges, metres, row-major `ring * columns + column`; NaN = no return.
    pub ranges: Vec<f32>,
    /// Rings (rows of `ranges`).
    pub rings: usize,
    /// Columns of `ranges`.
    pub columns: usize,
    /// Time of the first firing, seconds on the simulation clock.
    pub stamp: f64,
    /// The robot's pose at `stamp`, `world_from_base`.
    pub world_from_base: Pose2,
}

impl LidarScan {
    /// The range of one firing, metres; `None` when it gave no return.
    pub fn range(&self, ring: usize, column: usize) -> Option<f32> {
        let r = *self.ranges.get(ring * self.columns + column)?;
        r.is_finite().then_some(r)
    }
}

fn mix_seed(a: u64, b: u64) -> u64 {
    let mut h = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h ^= h >> 31;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^ (h >> 29)
}

impl World {
    /// Height of the ground the robot stands on at a world point, metres.
    pub(crate) fn base_height(&self, p: &Point2) -> f64 {
        match self.raster.index(p) {
            Some(i) if !self.raster.object[i] => self.raster.height[i] as f64,
            _ => 0.0,
        }
    }

    /// One VLP-16 revolution starting at time `stamp` (seconds) with the robot at
    /// `world_from_base` and moving with `twist` during the sweep. The noise is seeded from the
    /// world's seed and `stamp`, so the same call gives the same scan.
    pub fn scan(&self, world_from_base: &Pose2, twist: &Twist2, stamp: f64) -> LidarScan {
        let l = &self.config.lidar;
        let base_z = self.base_height(&world_from_base.translation());
        let scan_seed = mix_seed(self.seed, stamp.to_bits());
        let noise = Normal::new(0.0, l.range_noise_sigma.max(0.0))
            .unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero sigma is valid"));
        let [pitch, roll] = l.base_from_lidar_pitch_roll;
        let (sp, cp, sr, cr) = (pitch.sin() as f32, pitch.cos() as f32, roll.sin() as f32, roll.cos() as f32);
        let elev: Vec<(f32, f32)> = (0..l.rings)
            .map(|r| {
                let e = l.elevation(r);
                (e.cos() as f32, e.sin() as f32)
            })
            .collect();
        let columns: Vec<Vec<(f32, LidarPoint)>> = (0..l.columns)
            .into_par_iter()
            .map(|c| {
                let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(scan_seed, c as u64));
                let t = l.column_time(c);
                let world_from_lidar = world_from_base.compose(&twist.integrate(t)).compose(&l.base_from_lidar());
                let origin = Vec3::new(
                    world_from_lidar.x as f32,
                    world_from_lidar.y as f32,
                    (base_z + l.base_from_lidar_xyz[2]) as f32,
                );
                let az = l.azimuth(c);
                let (sa, ca) = (az.sin() as f32, az.cos() as f32);
                let (sw, cw) = (world_from_lidar.theta.sin() as f32, world_from_lidar.theta.cos() as f32);
                let mut out = Vec::with_capacity(l.rings);
                for (ring, &(ce, se)) in elev.iter().enumerate() {
                    let local = Vec3::new(ce * ca, ce * sa, se);
                    // sensor frame -> level frame: roll about x, then pitch about y
                    let rolled = Vec3::new(local.x, cr * local.y - sr * local.z, sr * local.y + cr * local.z);
                    let level = Vec3::new(cp * rolled.x + sp * rolled.z, rolled.y, -sp * rolled.x + cp * rolled.z);
                    let dir = Vec3::new(cw * level.x - sw * level.y, sw * level.x + cw * level.y, level.z);
                    let drop = rng.random::<f64>() < l.dropout;
                    let n = noise.sample(&mut rng) as f32;
                    let hit = self.scene.cast(origin, dir, l.max_range as f32);
                    let point = match hit {
                        Some(h) if !drop && (h.toi as f64) >= l.min_range => {
                            let r = (h.toi + n).max(0.0);
                            let p = origin + dir * h.toi;
                            let reflect = match h.tag {
                                Tag::Ground { .. } if h.normal.z > 0.7 => {
                                    self.raster.reflect_at(&Point2::new(p.x as f64, p.y as f64))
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
        let mut ranges = vec![f32::NAN; l.rings * l.columns];
        let mut points = Vec::with_capacity(l.rings * l.columns);
        for (c, col) in columns.into_iter().enumerate() {
            for (ring, (r, p)) in col.into_iter().enumerate() {
                ranges[ring * l.columns + c] = r;
                if r.is_finite() {
                    points.push(p);
                }
            }
        }
        LidarScan {
            cloud: PointCloud::new(points),
            ranges,
            rings: l.rings,
            columns: l.columns,
            stamp,
            world_from_base: *world_from_base,
        }
    }
}
