//! A Velodyne VLP-16 model: 16 rings, 0.2° azimuth steps, range noise, dropouts, its mount on the
//! robot, and the scan it gives. How it sweeps a world (with the robot's motion during the 0.1 s
//! revolution) is in [`crate::scan`] ([`Vlp16::scan`]).

use crate::error::{SimError, in_range, non_negative, positive};
use vltgs_core::{PointCloud, Pose2};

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
    /// Sensor origin in the robot frame (x forward, y left, z up from the ground), metres.
    /// Default: on a Husky's top plate mast, 0.70 m above the ground, over the robot frame's origin.
    pub robot_from_lidar_xyz: [f64; 3],
    /// Sensor yaw in the robot frame, radians.
    pub robot_from_lidar_yaw: f64,
    /// Sensor pitch (positive tilts the front down, REP-103 rotation about y) and roll (about
    /// x), radians, applied after the yaw. Real mounts are a few degrees off level; the
    /// generator's training data draws them so that it does not rely on one rig's ring geometry.
    pub robot_from_lidar_pitch_roll: [f64; 2],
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
            robot_from_lidar_xyz: [0.0, 0.0, 0.70],
            robot_from_lidar_yaw: 0.0,
            robot_from_lidar_pitch_roll: [0.0, 0.0],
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
        for v in self.robot_from_lidar_xyz {
            in_range("lidar mount offset (m)", "in [-5, 5] m", v, -5.0, 5.0)?;
        }
        for v in self.robot_from_lidar_pitch_roll {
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

    /// The sensor's pose in the robot frame (planar part).
    pub fn robot_from_lidar(&self) -> Pose2 {
        Pose2::new(self.robot_from_lidar_xyz[0], self.robot_from_lidar_xyz[1], self.robot_from_lidar_yaw)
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
    /// The robot's pose at `stamp`, `world_from_robot`.
    pub world_from_robot: Pose2,
}

impl LidarScan {
    /// The range of one firing, metres; `None` when it gave no return.
    pub fn range(&self, ring: usize, column: usize) -> Option<f32> {
        let r = *self.ranges.get(ring * self.columns + column)?;
        r.is_finite().then_some(r)
    }
}
