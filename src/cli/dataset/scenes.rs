//! Training frames for the MTG generator from the simulator (`vltgs dataset`).
//!
//! Each scene is one procedural world (half of them the mixed campus, the rest the four
//! benchmark layouts with their parameters drawn from the seed). In it, robot poses are drawn on
//! semantically walkable ground (sidewalk, pavers, crosswalk), headed along the human route to
//! the scene's goal (70 %) or anywhere (30 %), with ±17° of noise; the robot "arrives" with a
//! random recent motion (0.3-1.1 m/s). A sample holds the three scans the network sees, the
//! velocities, the **geometric** traversability map (what LiDAR geometry can tell, MTG's label)
//! and up to four ground-truth paths: A* on that map from the robot to random targets 8-12 m
//! away within ±75° of the heading, with a clearance cost, resampled to the network's waypoints.
//! Scene seeds of the training split start at [`TRAIN_SEED_BASE`], of the validation split at
//! [`VALIDATION_SEED_BASE`]: the splits share no scene (MTG's split shared scenes), and the
//! benchmark (`vltgs bench-nav`) uses seeds below both.

use pathfinding::prelude::astar;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Path2, Point2, Pose2, Twist2};
use vltgs_cvae::RangeImage;
use vltgs_cvae::RangeImageConfig;
use vltgs_cvae::train::{DistanceField, SampleSource, TrainingSample};
use vltgs_sim::{FrameOptions, MapSpec, ScenarioKind, WorldConfig, generate};

/// First scene seed of the training split.
pub const TRAIN_SEED_BASE: u64 = 1_000_000;
/// First scene seed of the validation split.
pub const VALIDATION_SEED_BASE: u64 = 2_000_000;

/// What a sample contains.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetSpec {
    /// The label map around the robot (robot frame).
    pub map: MapSpec,
    /// Poses drawn per scene.
    pub poses_per_scene: usize,
    /// Ground-truth targets tried per pose (paths kept: those A* reaches).
    pub targets_per_pose: usize,
    /// Target distance from the robot, metres.
    pub target_distance_m: (f64, f64),
    /// Target bearing limit either side of the heading, radians.
    pub target_bearing: f64,
    /// Cells closer than this to a non-traversable cell are not entered by the ground-truth
    /// planner (about the Husky's half width), metres.
    pub min_clearance_m: f64,
    /// Waypoints per ground-truth path (the network's `N`).
    pub waypoints: usize,
}

impl Default for DatasetSpec {
    fn default() -> Self {
        Self {
            map: MapSpec { resolution: 0.1, x_min: -4.0, x_max: 16.0, y_min: -10.0, y_max: 10.0 },
            poses_per_scene: 12,
            targets_per_pose: 4,
            target_distance_m: (8.0, 12.0),
            target_bearing: 75f64.to_radians(),
            min_clearance_m: 0.3,
            waypoints: 16,
        }
    }
}

/// The scenario of a scene seed: half campus, the rest the four benchmark layouts.
pub fn scene_kind(seed: u64) -> ScenarioKind {
    match seed % 8 {
        0..=3 => ScenarioKind::Campus,
        4 => ScenarioKind::FlowerBed,
        5 => ScenarioKind::Curb,
        6 => ScenarioKind::Crosswalk,
        _ => ScenarioKind::Corner,
    }
}

/// Every sample of one scene (poses where no ground-truth path exists are skipped).
pub fn scene_samples(seed: u64, spec: &DatasetSpec) -> anyhow::Result<Vec<TrainingSample>> {
    let kind = scene_kind(seed);
    let world = generate(kind, seed, &WorldConfig::default())?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0DA7_A5E7);
    let (lo, hi) = (world.layout().min, world.layout().max);
    let projection = RangeImageConfig::vlp16();
    let opts = FrameOptions { map: spec.map, image: false, reference_path: false };
    let mut out = Vec::new();
    let mut attempts = 0;
    while out.len() < spec.poses_per_scene && attempts < spec.poses_per_scene * 20 {
        attempts += 1;
        let p = Point2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if !world.is_traversable(&p) {
            continue;
        }
        let heading = if rng.random_bool(0.7) {
            match world.reference_path_world(&p) {
                Ok(route) => route_heading(&route, &p)
                    .unwrap_or_else(|| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)),
                Err(_) => continue,
            }
        } else {
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
        };
        let noise: f64 = rng.random_range(-0.3..0.3);
        let pose = Pose2::new(p.x, p.y, heading + noise);
        let v0 = rng.random_range(0.3..1.1);
        let w0 = rng.random_range(-0.25..0.25);
        let velocities: Vec<Twist2> = (0..10)
            .map(|_| Twist2::new(v0 + rng.random_range(-0.05..0.05), w0 + rng.random_range(-0.03..0.03)))
            .collect();
        let frame = world.frame(pose, &velocities, 0.0, &opts)?;
        let map = frame.geometric_map;
        let field = DistanceField::from_map(&map);
        let mut paths = Vec::new();
        for _ in 0..spec.targets_per_pose {
            let d = rng.random_range(spec.target_distance_m.0..spec.target_distance_m.1);
            let b = rng.random_range(-spec.target_bearing..spec.target_bearing);
            let target = Point2::new(d * b.cos(), d * b.sin());
            if let Some(path) = plan(&map, &field, &target, spec)? {
                paths.push(path);
            }
        }
        if paths.is_empty() {
            continue;
        }
        let clouds: Vec<_> = frame.scans.into_iter().map(|s| s.cloud).collect();
        let image = RangeImage::from_scans(&clouds, &projection)?;
        let source = SampleSource { scenario: kind.name().to_string(), seed, world_from_base: pose };
        out.push(TrainingSample { image, velocities, map, paths, source });
    }
    Ok(out)
}

/// Heading of the route about 3 m on from `p`.
fn route_heading(route: &[Point2], p: &Point2) -> Option<f64> {
    let ahead = route.iter().find(|q| (*q - p).norm() > 3.0).or(route.last())?;
    let d = ahead - p;
    (d.norm() > 0.5).then(|| d.y.atan2(d.x))
}

/// A* on the label map from the robot (origin) to `target`, 8-connected, cost = length x (1 +
/// 2 x how far inside 0.8 m of an obstacle the cell is), no cell under the minimum clearance
/// except near the start. `None` when the target is blocked or unreachable.
fn plan(
    map: &vltgs_core::GridMap,
    field: &DistanceField,
    target: &Point2,
    spec: &DatasetSpec,
) -> anyhow::Result<Option<Path2>> {
    let (Some(start), Some(goal)) = (map.cell_of(&Point2::origin()), map.cell_of(target)) else {
        return Ok(None);
    };
    let clearance = |c: (usize, usize)| f64::from(field.at(c.0, c.1));
    if clearance(goal) < spec.min_clearance_m + 0.1 {
        return Ok(None);
    }
    let (w, h) = (map.width() as i64, map.height() as i64);
    let r = map.resolution();
    let scale = 1000.0;
    let near_start = |c: (usize, usize)| {
        let (dx, dy) = (c.0 as i64 - start.0 as i64, c.1 as i64 - start.1 as i64);
        ((dx * dx + dy * dy) as f64).sqrt() * r < 0.6
    };
    let result = astar(
        &start,
        |&(x, y)| {
            let mut next = Vec::with_capacity(8);
            for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)] {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let c = (nx as usize, ny as usize);
                let d = clearance(c);
                if d < spec.min_clearance_m && !near_start(c) {
                    continue;
                }
                let len = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 } * r;
                let penalty = 1.0 + 2.0 * ((0.8 - d) / 0.8).clamp(0.0, 1.0);
                next.push((c, (len * penalty * scale) as u64));
            }
            next
        },
        |&(x, y)| {
            let (dx, dy) = (x as f64 - goal.0 as f64, y as f64 - goal.1 as f64);
            ((dx * dx + dy * dy).sqrt() * r * scale) as u64
        },
        |&c| c == goal,
    );
    let Some((cells, _)) = result else { return Ok(None) };
    let mut pts: Vec<Point2> = vec![Point2::origin()];
    pts.extend(cells.iter().skip(1).map(|&(x, y)| map.cell_center(x, y)));
    let path = Path2::new(pts)?;
    let resampled = vltgs_metrics::path::resample(&path, spec.waypoints + 1)?;
    Ok(Some(Path2::new(resampled.points()[1..].to_vec())?))
}
