//! [`SimFrame`]: everything the robot senses at one instant, plus the ground truth for it. This is
//! where the world and its sensors meet: the world's configured [`Vlp16`] and [`Camera`] measure
//! it, [`World::semantic_map`], [`World::geometric_map`] and [`crate::reference`] give the truth.

use crate::camera::Camera;
use crate::error::SimError;
use crate::lidar::{LidarScan, Vlp16};
use crate::truth::MapSpec;
use crate::world::{ScenarioKind, World};
use image::RgbImage;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vltgs_core::{GeoFix, GridMap, Path2, Point2, Pose2, Twist2};

/// Odometry rate, Hz (MTG uses velocity samples at 10 Hz).
pub const ODOMETRY_HZ: f64 = 10.0;
/// Velocity samples per frame.
pub const VELOCITY_HISTORY: usize = 10;
/// LiDAR scans per frame.
pub const SCANS_PER_FRAME: usize = 3;

/// The robot's recent motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    /// Velocity samples at [`ODOMETRY_HZ`], oldest first; the last is the current velocity.
    pub velocities: Vec<Twist2>,
    /// The pose at each sample's time, `world_from_robot`, oldest first; the last is now.
    pub poses: Vec<Pose2>,
}

/// What a frame should contain.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOptions {
    /// Extent of the two robot-frame maps.
    pub map: MapSpec,
    /// Render the camera image (otherwise an empty 0x0 image).
    pub image: bool,
    /// Plan the reference path (otherwise empty); planning fails with [`SimError::NoRoute`]
    /// when the goal cannot be reached on traversable ground.
    pub reference_path: bool,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions { map: MapSpec::default(), image: true, reference_path: true }
    }
}

/// One instant of a simulated run.
#[derive(Debug, Clone)]
pub struct SimFrame {
    /// The scenario of the world.
    pub scenario: ScenarioKind,
    /// The world's seed.
    pub seed: u64,
    /// Time of the frame, seconds on the simulation clock.
    pub stamp: f64,
    /// The robot's pose now, `world_from_robot`.
    pub world_from_robot: Pose2,
    /// The last [`SCANS_PER_FRAME`] scans, oldest first, at stamps `stamp - 0.2`, `stamp - 0.1`
    /// and `stamp` s; each in its sensor frame (see [`LidarScan`]).
    pub scans: Vec<LidarScan>,
    /// The camera image now.
    pub image: RgbImage,
    /// The camera that took it (intrinsics and mount).
    pub camera: Camera,
    /// The LiDAR model and mount.
    pub lidar: Vlp16,
    /// The last [`VELOCITY_HISTORY`] velocity samples and their poses.
    pub odometry: Odometry,
    /// The goal in the robot frame, metres.
    pub goal: Point2,
    /// The goal in the world frame, metres.
    pub goal_world: Point2,
    /// The goal as a GNSS fix.
    pub goal_fix: GeoFix,
    /// The robot's own GNSS fix (noise-free).
    pub robot_fix: GeoFix,
    /// Semantic traversability around the robot, robot frame ([`World::semantic_map`]).
    pub semantic_map: GridMap,
    /// Geometric traversability around the robot, robot frame ([`World::geometric_map`]).
    pub geometric_map: GridMap,
    /// The human-like reference path to the goal, robot frame, robot origin excluded, ending at
    /// the goal.
    pub reference_path: Path2,
}

impl World {
    /// One revolution of the world's LiDAR (`config().lidar`); see [`Vlp16::scan`].
    pub fn scan(&self, world_from_robot: &Pose2, twist: &Twist2, stamp: f64) -> LidarScan {
        self.config.lidar.scan(self, world_from_robot, twist, stamp)
    }

    /// The image of the world's camera (`config().camera`); see [`Camera::render`], which takes
    /// any other camera.
    pub fn render(&self, world_from_robot: &Pose2) -> RgbImage {
        self.config.camera.render(self, world_from_robot)
    }

    /// A plausible recent motion for a robot arriving at the start pose: about 0.8 m/s with
    /// small seeded variations, [`VELOCITY_HISTORY`] samples, oldest first.
    pub fn approach_velocities(&self) -> Vec<Twist2> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ 0xA11CE);
        let v0 = rng.random_range(0.6..1.0);
        (0..VELOCITY_HISTORY)
            .map(|_| Twist2::new(v0 + rng.random_range(-0.05..0.05), rng.random_range(-0.06..0.06)))
            .collect()
    }

    /// The frame at the start pose after the approach motion, at stamp 0 s, default options.
    pub fn initial_frame(&self) -> Result<SimFrame, SimError> {
        self.frame(self.start, &self.approach_velocities(), 0.0, &FrameOptions::default())
    }

    /// Senses the world from `world_from_robot` at time `stamp` (seconds). `velocities` are the
    /// latest odometry samples at [`ODOMETRY_HZ`], oldest first, the last being the current
    /// one (at least [`SCANS_PER_FRAME`]); past poses are recovered by integrating them
    /// backwards from the current pose, as a closed loop that moved the robot would have them.
    pub fn frame(
        &self,
        world_from_robot: Pose2,
        velocities: &[Twist2],
        stamp: f64,
        opts: &FrameOptions,
    ) -> Result<SimFrame, SimError> {
        if !world_from_robot.is_finite() || !stamp.is_finite() {
            return Err(SimError::InvalidParameter { what: "robot pose / stamp", expected: "finite", value: f64::NAN });
        }
        if velocities.len() < SCANS_PER_FRAME {
            return Err(SimError::InvalidParameter {
                what: "velocity samples",
                expected: "at least 3 (one per scan)",
                value: velocities.len() as f64,
            });
        }
        if let Some(bad) = velocities.iter().find(|t| !t.is_finite()) {
            return Err(SimError::InvalidParameter {
                what: "velocity sample (m/s, rad/s)",
                expected: "finite",
                value: bad.v + bad.omega,
            });
        }
        let dt = 1.0 / ODOMETRY_HZ;
        let n = velocities.len();
        let mut poses = vec![world_from_robot; n];
        for k in (0..n - 1).rev() {
            // velocity k was held from sample k to sample k + 1
            poses[k] = poses[k + 1].compose(&velocities[k].integrate(dt).inverse());
        }
        let scans = (0..SCANS_PER_FRAME)
            .map(|j| {
                let k = n - SCANS_PER_FRAME + j;
                let t = stamp - (n - 1 - k) as f64 * dt;
                self.config.lidar.scan(self, &poses[k], &velocities[k], t)
            })
            .collect();
        let image = if opts.image { self.config.camera.render(self, &world_from_robot) } else { RgbImage::new(0, 0) };
        let semantic_map = self.semantic_map(&world_from_robot, &opts.map)?;
        let geometric_map = self.geometric_map(&world_from_robot, &opts.map)?;
        let robot_from_world = world_from_robot.inverse();
        let reference_path = if opts.reference_path {
            let world_pts = self.plan.plan(&world_from_robot.translation(), &self.goal)?;
            Path2::new(world_pts.iter().skip(1).map(|p| robot_from_world.transform_point(p)).collect())?
        } else {
            Path2::empty()
        };
        let keep = VELOCITY_HISTORY.min(n);
        Ok(SimFrame {
            scenario: self.kind,
            seed: self.seed,
            stamp,
            world_from_robot,
            scans,
            image,
            camera: self.config.camera,
            lidar: self.config.lidar.clone(),
            odometry: Odometry { velocities: velocities[n - keep..].to_vec(), poses: poses[n - keep..].to_vec() },
            goal: robot_from_world.transform_point(&self.goal),
            goal_world: self.goal,
            goal_fix: self.goal_fix(),
            robot_fix: self.fix_of(&world_from_robot.translation()),
            semantic_map,
            geometric_map,
            reference_path,
        })
    }

    /// The human-like reference path from a world point to the goal, world frame, both ends
    /// included (see [`crate::reference`] for the cost model).
    pub fn reference_path_world(&self, from: &Point2) -> Result<Vec<Point2>, SimError> {
        self.plan.plan(from, &self.goal)
    }
}
