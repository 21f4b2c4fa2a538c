//! The training frames: simulated camera images and their class labels.

use image::{GrayImage, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vltgs_core::camera::{D435I_ON_HUSKY_PITCH_DOWN_DEG, D435I_ON_HUSKY_XYZ, robot_from_camera_mount};
use vltgs_core::{Point2, Pose2};
use vltgs_sim::{ScenarioKind, TRAINING_SEED_START, WorldConfig, generate, is_walkable_label};

use crate::WalkableError;
use crate::error::in_range;

/// Which split a dataset belongs to; their scene seeds never overlap, and both lie above the
/// benchmarks' seeds ([`TRAINING_SEED_START`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// Scene seeds from 1,000,000 + 500,000 (beside the generator's training scenes).
    Train,
    /// Scene seeds from 2,000,000 + 500,000.
    Validation,
}

impl Split {
    /// The split's first scene seed.
    pub const fn first_seed(self) -> u64 {
        match self {
            Split::Train => TRAINING_SEED_START + 500_000,
            Split::Validation => 2 * TRAINING_SEED_START + 500_000,
        }
    }
}

/// How a dataset is made.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetSpec {
    /// Scene seeds (one world each).
    pub scenes: usize,
    /// Frames per scene.
    pub poses_per_scene: usize,
    /// The rendered image, pixels (the camera's field of view at this size).
    pub render_size: (u32, u32),
    /// The camera's height above the ground is drawn from this range, metres.
    pub camera_height_m: (f64, f64),
    /// And its downward pitch from this range, degrees.
    pub camera_pitch_deg: (f64, f64),
    /// Largest roll either way, degrees.
    pub camera_roll_deg: f64,
    /// Share of frames headed towards the scene's goal (±40°); the rest anywhere.
    pub towards_goal: f64,
}

impl Default for DatasetSpec {
    fn default() -> Self {
        let z = D435I_ON_HUSKY_XYZ[2];
        let pitch = D435I_ON_HUSKY_PITCH_DOWN_DEG;
        DatasetSpec {
            scenes: 800,
            poses_per_scene: 8,
            render_size: (256, 144),
            camera_height_m: (z - 0.2, z + 0.25),
            camera_pitch_deg: (pitch - 5.0, pitch + 5.0),
            camera_roll_deg: 2.0,
            towards_goal: 0.6,
        }
    }
}

impl DatasetSpec {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), WalkableError> {
        in_range("scenes", "in [1, 1000000]", self.scenes as f64, 1.0, 1e6)?;
        in_range("poses per scene", "in [1, 1000]", self.poses_per_scene as f64, 1.0, 1000.0)?;
        in_range("render width (px)", "in [16, 2048]", f64::from(self.render_size.0), 16.0, 2048.0)?;
        in_range("render height (px)", "in [16, 2048]", f64::from(self.render_size.1), 16.0, 2048.0)?;
        in_range("camera height (m)", "in [0.1, 3] m", self.camera_height_m.0, 0.1, 3.0)?;
        in_range("camera height (m)", "in [0.1, 3] m", self.camera_height_m.1, self.camera_height_m.0, 3.0)?;
        in_range("camera pitch (deg)", "in [-30, 60]", self.camera_pitch_deg.0, -30.0, 60.0)?;
        in_range("camera pitch (deg)", "in [-30, 60]", self.camera_pitch_deg.1, self.camera_pitch_deg.0, 60.0)?;
        in_range("camera roll (deg)", "in [0, 20]", self.camera_roll_deg, 0.0, 20.0)?;
        in_range("share towards the goal", "in [0, 1]", self.towards_goal, 0.0, 1.0)
    }
}

/// Where a frame came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSource {
    /// The scenario of its world.
    pub scenario: ScenarioKind,
    /// The world's seed.
    pub seed: u64,
    /// The robot's pose, `world_from_robot`.
    pub pose: Pose2,
}

/// One rendered frame: the camera image and the class of each of its pixels.
#[derive(Debug, Clone)]
pub struct LabelledFrame {
    /// The camera image (before augmentation).
    pub image: RgbImage,
    /// Class ids per pixel ([`vltgs_sim::Camera::render_labels`]).
    pub labels: GrayImage,
    /// Where it came from.
    pub source: FrameSource,
}

impl LabelledFrame {
    /// Whether each label pixel is walkable, row by row.
    pub fn walkable(&self) -> Vec<bool> {
        self.labels.as_raw().iter().map(|&l| is_walkable_label(l)).collect()
    }
}

/// The scenario of the `i`-th scene: half the mixed campus, the rest the benchmark layouts and
/// the paper's route in turn.
fn scenario_of(i: usize) -> ScenarioKind {
    const OTHERS: [ScenarioKind; 5] = [
        ScenarioKind::FlowerBed,
        ScenarioKind::Curb,
        ScenarioKind::Crosswalk,
        ScenarioKind::Corner,
        ScenarioKind::PaperRoute,
    ];
    if i.is_multiple_of(2) { ScenarioKind::Campus } else { OTHERS[(i / 2) % OTHERS.len()] }
}

/// Renders the frames of `spec` for `split`, scenes in parallel (deterministic per seed).
pub fn render_frames(spec: &DatasetSpec, split: Split) -> Result<Vec<LabelledFrame>, WalkableError> {
    spec.validate()?;
    let scenes: Vec<Result<Vec<LabelledFrame>, WalkableError>> = (0..spec.scenes)
        .into_par_iter()
        .map(|i| scene_frames(spec, split.first_seed() + i as u64, scenario_of(i)))
        .collect();
    let mut frames = Vec::new();
    for s in scenes {
        frames.extend(s?);
    }
    Ok(frames)
}

fn sim_error(e: vltgs_sim::SimError) -> WalkableError {
    WalkableError::Training(format!("simulator: {e}"))
}

fn scene_frames(spec: &DatasetSpec, seed: u64, kind: ScenarioKind) -> Result<Vec<LabelledFrame>, WalkableError> {
    let config = WorldConfig::default();
    let world = generate(kind, seed, &config).map_err(sim_error)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005E_ED0F_0A1C);
    let (lo, hi) = (world.layout().min, world.layout().max);
    let base = config.camera.resized(spec.render_size.0, spec.render_size.1).map_err(sim_error)?;
    let mut frames = Vec::with_capacity(spec.poses_per_scene);
    let mut tries = 0;
    while frames.len() < spec.poses_per_scene && tries < 200 * spec.poses_per_scene {
        tries += 1;
        let p = Point2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if !world.is_traversable(&p) {
            continue;
        }
        let to_goal = world.goal() - p;
        let theta = if rng.random_bool(spec.towards_goal) && to_goal.norm() > 1.0 {
            to_goal.y.atan2(to_goal.x) + rng.random_range(-40f64..40.0).to_radians()
        } else {
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
        };
        let pose = Pose2::new(p.x, p.y, theta);
        let z = rng.random_range(spec.camera_height_m.0..=spec.camera_height_m.1);
        let pitch = rng.random_range(spec.camera_pitch_deg.0..=spec.camera_pitch_deg.1).to_radians();
        let roll = rng.random_range(-spec.camera_roll_deg..=spec.camera_roll_deg).to_radians();
        let [x, y, _] = D435I_ON_HUSKY_XYZ;
        let mut camera = base;
        camera.model = base
            .model
            .with_mount(robot_from_camera_mount(x, y, z, roll, pitch, 0.0))
            .map_err(|e| WalkableError::Training(format!("camera mount: {e}")))?;
        let image = camera.render(&world, &pose);
        let labels = camera.render_labels(&world, &pose);
        frames.push(LabelledFrame { image, labels, source: FrameSource { scenario: kind, seed, pose } });
    }
    Ok(frames)
}
