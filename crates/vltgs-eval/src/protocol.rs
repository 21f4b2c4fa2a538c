//! The protocol: which scenes, which frames, and what a frame holds.
//!
//! - A **scene** is scenario `k` with seed `first_seed + r` for scene `r`
//!   (`vltgs_sim::generate`). Benchmark seeds are below [`TRAINING_SEED_START`]; the CVAE's
//!   training data uses seeds from there on, so training and benchmark scenes never coincide.
//! - A **repetition** re-queries every method on the same frame ([`Protocol::reps`]): a VLM
//!   at temperature > 0 answers differently, and the random generators draw anew (the
//!   repetition is part of their seed); the CVAE and the deterministic selectors repeat
//!   themselves.
//! - A **frame** is a robot pose on the scene's reference path (the human-like path from the
//!   start to the goal, world frame), heading to the point [`LOOK_AHEAD_M`] further on: frame
//!   `i` of `n` lies `i/(n−1)` of the way along the first `clamp(L − 10 m, 0, 10 m)` of the path
//!   of length `L`, so every frame still has the scenario's difficulty (and at least 10 m of
//!   path) ahead.
//! - The robot has been driving along the path at [`Protocol::speed_mps`]: its odometry (19
//!   samples at 10 Hz) is read off the path, the last 10 go with the frame, the first 10 with the
//!   **previous generation** 0.9 s earlier. Its scans are sensed at the true pose then; the pose
//!   the robot believes it had comes from [`Protocol::odometry`] (by default a wheel/IMU
//!   odometry with drift and noise, [`crate::OdometryModel`]). That generation is what VL-TGS
//!   pools with (t = 2).

use vltgs_core::{Point2, Pose2, Twist2};
use vltgs_metrics::path::point_at;
use vltgs_sim::{FrameOptions, ODOMETRY_HZ, ScenarioKind, SimFrame, VELOCITY_HISTORY, World};

use crate::EvalError;
use crate::observation::{Observation, OdometryModel, PastGeneration, odometry_seed};

pub use vltgs_sim::TRAINING_SEED_START;

/// Which scenes and frames a benchmark covers.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// The scenarios (default: the paper's four, [`ScenarioKind::BENCHMARK`]).
    pub scenarios: Vec<ScenarioKind>,
    /// Frames per scene (the paper: 20).
    pub frames: usize,
    /// Scenes (seeds) per scenario.
    pub scenes: usize,
    /// Repetitions: how often every method is asked on each frame (the paper: 5).
    pub reps: usize,
    /// Seed of scene 0; scene `r` uses `first_seed + r`.
    pub first_seed: u64,
    /// Speed along the reference path that the odometry reports, m/s.
    pub speed_mps: f64,
    /// The odometry that pooling uses.
    pub odometry: OdometryModel,
    /// Run only these frame indices (of `frames`), for spot checks; `None`: all.
    pub only_frames: Option<Vec<usize>>,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            scenarios: ScenarioKind::BENCHMARK.to_vec(),
            frames: 20,
            scenes: 5,
            reps: 1,
            first_seed: 1,
            speed_mps: 0.8,
            odometry: OdometryModel::default(),
            only_frames: None,
        }
    }
}

impl Protocol {
    /// Checks the settings and the seed split.
    pub fn validate(&self) -> Result<(), EvalError> {
        if self.scenarios.is_empty() {
            return Err(EvalError::InvalidParameter { what: "scenario count", expected: "at least 1", value: 0.0 });
        }
        if self.frames == 0 || self.frames > 1000 {
            let value = self.frames as f64;
            return Err(EvalError::InvalidParameter { what: "frames per scene", expected: "1..=1000", value });
        }
        if self.scenes == 0 || self.scenes > 1000 {
            let value = self.scenes as f64;
            return Err(EvalError::InvalidParameter { what: "scenes", expected: "1..=1000", value });
        }
        if self.reps == 0 || self.reps > 100 {
            let value = self.reps as f64;
            return Err(EvalError::InvalidParameter { what: "repetitions", expected: "1..=100", value });
        }
        if let Some(&bad) = self.only_frames.iter().flatten().find(|&&i| i >= self.frames) {
            let value = bad as f64;
            return Err(EvalError::InvalidParameter { what: "frame index", expected: "below --frames", value });
        }
        self.odometry.validate()?;
        if !(self.speed_mps > 0.0 && self.speed_mps <= 3.0) {
            return Err(EvalError::InvalidParameter {
                what: "speed (m/s)",
                expected: "in (0, 3]",
                value: self.speed_mps,
            });
        }
        let last = self.first_seed.saturating_add(self.scenes as u64 - 1);
        if last >= TRAINING_SEED_START {
            return Err(EvalError::TrainingSeed { seed: last, start: TRAINING_SEED_START });
        }
        Ok(())
    }

    /// The seeds of the scenes.
    pub fn seeds(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.scenes as u64).map(|r| self.first_seed + r)
    }

    /// Whether frame `index` is run.
    pub fn runs_frame(&self, index: usize) -> bool {
        self.only_frames.as_ref().is_none_or(|f| f.contains(&index))
    }
}

/// One benchmark frame: the simulator's frame (camera image, LiDAR scans, odometry, goal, and
/// the ground truth: maps and reference path) plus the previous generation. Methods see only
/// its [`EvalFrame::observation`]; the harness scores with the ground truth.
#[derive(Debug, Clone)]
pub struct EvalFrame {
    /// SimFrame index within its scene.
    pub index: usize,
    /// The current frame (with the ground truth).
    pub frame: SimFrame,
    /// The odometry pose now: the odometry frame is taken to coincide with the world now (only
    /// the motion since the previous generation matters for pooling).
    pub odom_from_robot: Pose2,
    /// The generation 0.9 s earlier.
    pub previous: PastGeneration,
}

impl EvalFrame {
    /// What a method may read: sensors, odometry and goal, no ground truth.
    pub fn observation(&self) -> Observation<'_> {
        let f = &self.frame;
        Observation {
            scans: &f.scans,
            lidar: &f.lidar,
            image: &f.image,
            camera: &f.camera,
            velocities: &f.odometry.velocities,
            goal: f.goal,
            stamp: f.stamp,
            odom_from_robot: self.odom_from_robot,
            previous: &self.previous,
        }
    }
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// Arc lengths (metres from the start) of the `frames` frame poses on a path of length `length_m`.
pub fn frame_arc_lengths(length_m: f64, frames: usize) -> Vec<f64> {
    let span = (length_m - 10.0).clamp(0.0, 10.0);
    (0..frames).map(|i| if frames > 1 { span * i as f64 / (frames - 1) as f64 } else { 0.0 }).collect()
}

/// How far ahead on the path the robot heads, metres (a pure-pursuit look-ahead: it irons out
/// the planner's grid-scale wiggles, which a driven robot would not copy).
pub const LOOK_AHEAD_M: f64 = 3.0;

/// The pose at arc length `s` on `path`, heading towards the point [`LOOK_AHEAD_M`] further
/// on; before the start the path is extended straight back along the first heading.
fn pose_on(path: &vltgs_core::Path2, s: f64) -> Result<Pose2, EvalError> {
    let at = |s: f64| point_at(path, s);
    let heading_at = |s: f64| -> Result<Option<f64>, EvalError> {
        let d = at(s + LOOK_AHEAD_M)? - at(s)?;
        Ok((d.norm() > 1e-6).then(|| d.y.atan2(d.x)))
    };
    let heading0 = heading_at(0.0)?.unwrap_or(0.0);
    if s < 0.0 {
        let p = at(0.0)? + vltgs_core::Vector2::new(heading0.cos(), heading0.sin()) * s;
        return Ok(Pose2::new(p.x, p.y, heading0));
    }
    let p = at(s)?;
    Ok(Pose2::new(p.x, p.y, heading_at(s)?.unwrap_or(heading0)))
}

/// The `frames` benchmark frames of one scene (see the module docs), with camera images.
pub fn scene_frames(world: &World, protocol: &Protocol) -> Result<Vec<EvalFrame>, EvalError> {
    let path = world.reference_path_world(&world.start_pose().translation())?;
    let path = vltgs_core::Path2::new(path)?;
    frame_arc_lengths(path.length(), protocol.frames)
        .iter()
        .enumerate()
        .filter(|&(i, _)| protocol.runs_frame(i))
        .map(|(i, &s)| scene_frame(world, &path, i, s, protocol.speed_mps, &protocol.odometry))
        .collect()
}

/// The frame at arc length `s` metres along the world-frame `path`, the previous generation's
/// pose from `odometry`.
pub fn scene_frame(
    world: &World,
    path: &vltgs_core::Path2,
    index: usize,
    s: f64,
    speed_mps: f64,
    odometry: &OdometryModel,
) -> Result<EvalFrame, EvalError> {
    let dt = 1.0 / ODOMETRY_HZ;
    let n = 2 * VELOCITY_HISTORY - 1;
    let poses: Vec<Pose2> =
        (0..n).map(|k| pose_on(path, s - (n - 1 - k) as f64 * speed_mps * dt)).collect::<Result<_, _>>()?;
    let mut velocities: Vec<Twist2> = poses
        .windows(2)
        .map(|w| {
            let d: Point2 = w[0].inverse().transform_point(&w[1].translation());
            Twist2::new(d.coords.norm() / dt, wrap(w[1].theta - w[0].theta) / dt)
        })
        .collect();
    velocities.push(*velocities.last().expect("n >= 2"));
    let now = poses[n - 1];
    let stamp = 10.0 + s / speed_mps;
    let frame = world.frame(now, &velocities[n - VELOCITY_HISTORY..], stamp, &FrameOptions::default())?;
    let prev_pose = frame.odometry.poses[0];
    let gap = (VELOCITY_HISTORY - 1) as f64 * dt;
    let prev_stamp = stamp - gap;
    let quick = FrameOptions { image: false, reference_path: false, ..FrameOptions::default() };
    let prev_velocities = velocities[..VELOCITY_HISTORY].to_vec();
    // sensed where the robot was; remembered where its odometry says it was
    let prev = world.frame(prev_pose, &prev_velocities, prev_stamp, &quick)?;
    let believed =
        odometry.earlier_pose(&prev_pose, &now, gap, odometry_seed(world.scenario().name(), world.seed(), index));
    let previous = PastGeneration {
        odom_from_robot: believed,
        stamp: prev_stamp,
        scans: prev.scans.into_iter().map(|s| s.cloud).collect(),
        velocities: prev_velocities,
    };
    Ok(EvalFrame { index, frame, odom_from_robot: now, previous })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_stay_below_the_training_split() {
        let p = Protocol { first_seed: 999_998, scenes: 2, ..Protocol::default() };
        assert!(p.validate().is_ok());
        assert!(Protocol { only_frames: Some(vec![20]), ..p.clone() }.validate().is_err());
        assert!(Protocol { reps: 0, ..p.clone() }.validate().is_err());
        let p = Protocol { first_seed: 999_998, scenes: 3, ..Protocol::default() };
        assert!(matches!(p.validate(), Err(EvalError::TrainingSeed { seed: 1_000_000, .. })));
        assert!(Protocol { frames: 0, ..Protocol::default() }.validate().is_err());
        assert_eq!(Protocol::default().seeds().collect::<Vec<_>>(), vec![1, 2, 3, 4, 5]);
    }

    #[test]
    fn frames_spread_over_the_path_leaving_ten_metres() {
        assert_eq!(frame_arc_lengths(30.0, 3), vec![0.0, 5.0, 10.0]);
        assert_eq!(frame_arc_lengths(15.0, 2), vec![0.0, 5.0]);
        assert_eq!(frame_arc_lengths(8.0, 4), vec![0.0; 4]);
        assert_eq!(frame_arc_lengths(30.0, 1), vec![0.0]);
    }

    #[test]
    fn a_frame_and_its_previous_generation_follow_the_path() {
        let world = vltgs_sim::generate(ScenarioKind::Curb, 3, &vltgs_sim::WorldConfig::default()).unwrap();
        let path =
            vltgs_core::Path2::new(world.reference_path_world(&world.start_pose().translation()).unwrap()).unwrap();
        let f = scene_frame(&world, &path, 0, 4.0, 0.8, &OdometryModel::Exact).unwrap();
        // on the path, 4 m from its start
        let d = (f.frame.world_from_robot.translation() - point_at(&path, 4.0).unwrap()).norm();
        assert!(d < 1e-6, "{d}");
        // 0.9 s earlier at 0.8 m/s: about 0.72 m back, still near the path
        let back = (f.previous.odom_from_robot.translation() - f.frame.world_from_robot.translation()).norm();
        assert!((back - 0.72).abs() < 0.1, "{back}");
        assert_eq!(f.previous.odom_from_robot, f.frame.odometry.poses[0]);
        // the default odometry is off by a little, not by much
        let noisy = scene_frame(&world, &path, 0, 4.0, 0.8, &OdometryModel::default()).unwrap();
        let off = (noisy.previous.odom_from_robot.translation() - f.previous.odom_from_robot.translation()).norm();
        assert!(off > 1e-5 && off < 0.1, "{off}");
        assert_eq!(f.previous.scans.len(), 3);
        assert_eq!(f.frame.odometry.velocities.len(), 10);
        assert!(f.frame.odometry.velocities.iter().all(|v| (v.v - 0.8).abs() < 0.1));
        assert!(f.frame.image.width() > 0 && !f.frame.reference_path.is_empty());
    }
}
