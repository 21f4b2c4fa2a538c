//! What a method may use on a frame ([`Observation`]: what its robot would have) and the
//! odometry that pooling relies on ([`OdometryModel`]).
//!
//! A method (generator and selector) gets an [`Observation`]: the LiDAR scans, the camera
//! image and its model, the odometry and the goal. The simulator's ground truth (semantic and
//! geometric maps, reference path) is not in it; only the harness, which scores the chosen
//! path, and the oracle selector, labelled as a ceiling, read it ([`crate::EvalFrame`]).

use image::RgbImage;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vltgs_core::{Point2, PointCloud, Pose2, Twist2};
use vltgs_sim::{Camera, LidarScan, Vlp16};

use crate::EvalError;

/// The previous generation as the robot knows it (t = 2 pooling): where its odometry says it
/// was and what it sensed.
#[derive(Debug, Clone)]
pub struct PastGeneration {
    /// `odom_from_robot` then, from the (noisy or exact, [`OdometryModel`]) odometry, in the same
    /// odometry frame as [`crate::EvalFrame::odom_from_robot`].
    pub odom_from_robot: Pose2,
    /// Its stamp, seconds (the current frame's minus 0.9 s).
    pub stamp: f64,
    /// Its three scans, oldest first.
    pub scans: Vec<PointCloud>,
    /// Its ten velocity samples, oldest first.
    pub velocities: Vec<Twist2>,
}

/// Everything a method may read on one frame: its robot's sensors, odometry and goal.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// The last three LiDAR scans, oldest first, each in the sensor frame.
    pub scans: &'a [LidarScan],
    /// The LiDAR model and mount.
    pub lidar: &'a Vlp16,
    /// The camera image.
    pub image: &'a RgbImage,
    /// The camera (intrinsics and mount).
    pub camera: &'a Camera,
    /// The last ten velocity samples, oldest first.
    pub velocities: &'a [Twist2],
    /// The goal in the robot frame, metres.
    pub goal: Point2,
    /// The frame's stamp, seconds.
    pub stamp: f64,
    /// The odometry pose now, `odom_from_robot`.
    pub odom_from_robot: Pose2,
    /// The previous generation.
    pub previous: &'a PastGeneration,
}

impl Observation<'_> {
    /// The three scans as point clouds, oldest first (what the CVAE takes).
    pub fn clouds(&self) -> Vec<PointCloud> {
        self.scans.iter().map(|s| s.cloud.clone()).collect()
    }
}

/// Errors of a wheel/IMU odometry over one stretch, 1σ, drawn per frame.
///
/// Default figures (modelling choices, of the order reported for skid-steer wheel odometry with
/// an IMU heading on paved ground): a scale error of 1.5 % of the distance driven, a lateral
/// error of 0.5 % of it, and a heading drift of 0.5 °/s (an uncompensated MEMS gyro bias; the
/// 0.9 s between two generations turn it into about 0.45°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryNoise {
    /// Scale error of the distance driven, fraction (1σ).
    pub scale_sd: f64,
    /// Lateral error, fraction of the distance driven (1σ).
    pub lateral_sd: f64,
    /// Heading drift, radians per second (1σ).
    pub yaw_drift_sd_rad_s: f64,
}

impl Default for OdometryNoise {
    fn default() -> Self {
        OdometryNoise { scale_sd: 0.015, lateral_sd: 0.005, yaw_drift_sd_rad_s: 0.5f64.to_radians() }
    }
}

/// How the odometry that moves the previous generation into the current frame is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OdometryModel {
    /// The simulator's exact poses.
    Exact,
    /// The exact motion with wheel/IMU errors (the default).
    Noisy(OdometryNoise),
}

impl Default for OdometryModel {
    fn default() -> Self {
        OdometryModel::Noisy(OdometryNoise::default())
    }
}

impl OdometryModel {
    /// Checks the figures.
    pub fn validate(&self) -> Result<(), EvalError> {
        if let OdometryModel::Noisy(n) = self {
            for (what, v) in [
                ("odometry scale error", n.scale_sd),
                ("odometry lateral error", n.lateral_sd),
                ("odometry yaw drift", n.yaw_drift_sd_rad_s),
            ] {
                if !(v.is_finite() && (0.0..=0.5).contains(&v)) {
                    return Err(EvalError::InvalidParameter { what, expected: "in [0, 0.5]", value: v });
                }
            }
        }
        Ok(())
    }

    /// Where the odometry puts the robot at the start of a stretch that ended at `now` (both
    /// exact, `world_from_robot`), `dt` seconds earlier, in the odometry frame that coincides
    /// with the world at `now`. `seed` makes the draw repeatable.
    pub fn earlier_pose(&self, then: &Pose2, now: &Pose2, dt: f64, seed: u64) -> Pose2 {
        let OdometryModel::Noisy(n) = self else { return *then };
        let motion = then.inverse() * *now; // then_from_now: what the odometry measures
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |sd: f64| Normal::new(0.0, sd.max(1e-300)).map_or(0.0, |d| d.sample(&mut rng));
        let dist = (motion.x * motion.x + motion.y * motion.y).sqrt();
        let scale = 1.0 + draw(n.scale_sd);
        let lateral = draw(n.lateral_sd) * dist;
        let yaw = draw(n.yaw_drift_sd_rad_s) * dt;
        // the lateral error is perpendicular to the direction of travel
        let (ux, uy) = if dist > 1e-12 { (motion.x / dist, motion.y / dist) } else { (1.0, 0.0) };
        let measured = Pose2::new(motion.x * scale - uy * lateral, motion.y * scale + ux * lateral, motion.theta + yaw);
        *now * measured.inverse()
    }
}

/// A seed from a frame's identity, for its odometry draw.
pub(crate) fn odometry_seed(scenario: &str, seed: u64, index: usize) -> u64 {
    // FNV-1a: stable across Rust versions, unlike the standard hasher
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scenario.bytes().chain(seed.to_le_bytes()).chain((index as u64).to_le_bytes()).chain(*b"odometry") {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_odometry_is_the_pose_and_noise_is_small_and_repeatable() {
        let then = Pose2::new(1.0, 2.0, 0.3);
        let now = then * Pose2::new(0.72, 0.0, 0.05);
        assert_eq!(OdometryModel::Exact.earlier_pose(&then, &now, 0.9, 1), then);
        let noisy = OdometryModel::default();
        let a = noisy.earlier_pose(&then, &now, 0.9, 1);
        assert_eq!(a, noisy.earlier_pose(&then, &now, 0.9, 1));
        let mut errors = Vec::new();
        for seed in 0..200 {
            let e = noisy.earlier_pose(&then, &now, 0.9, seed);
            errors.push(((e.x - then.x).hypot(e.y - then.y), (e.theta - then.theta).abs()));
        }
        let mean_pos = errors.iter().map(|e| e.0).sum::<f64>() / 200.0;
        let max_yaw = errors.iter().map(|e| e.1).fold(0.0, f64::max);
        // 1.5 % of 0.72 m is about 1 cm; the heading drift over 0.9 s stays within a few degrees
        assert!(mean_pos > 1e-3 && mean_pos < 0.03, "{mean_pos}");
        assert!(max_yaw > 1e-3 && max_yaw < 3f64.to_radians(), "{max_yaw}");
        let bad = OdometryModel::Noisy(OdometryNoise { scale_sd: f64::NAN, ..OdometryNoise::default() });
        assert!(bad.validate().is_err() && noisy.validate().is_ok());
    }
}
