//! The generator's training frames, made by the simulator: the recipe of `vltgs dataset`, in
//! code so that a dataset is regenerated from its split and size alone.
//!
//! Each scene seed gives one procedural world (half of them the mixed campus, the rest the four
//! benchmark layouts with parameters drawn from the seed). Robot poses are drawn on semantically
//! walkable ground of that world, headed along the human route to the scene's goal (70 %) or
//! anywhere (30 %), with up to ±17° of noise. Then, in most scenes ([`DatasetSpec::clutter_share`]),
//! clutter is scattered around those poses ([`vltgs_sim::scatter_clutter`]: walls and building
//! corners at random angles, hedges, parked cars, benches, trees, poles, bollard rows, people,
//! narrow passages and dead ends, raised steps), so that the free space ahead is shaped by
//! geometry the VLP-16 sees. The LiDAR mount is drawn per scene ([`MountRange`]: 0.5-1.2 m up, a
//! few degrees of pitch and roll) so that the network does not learn one rig's ring geometry.
//!
//! A sample holds the three scans as the range image, the robot's recent velocities, the
//! **geometric** traversability map (what LiDAR geometry can tell, MTG's label) and up to
//! [`DatasetSpec::targets_per_pose`] ground-truth paths. Targets are drawn from the cells the
//! robot can *reach* with clearance (one Dijkstra from the robot, [`vltgs_core::CostField`]),
//! 8-12 m away, one per bearing sector chosen among the sectors that hold a reachable cell: a
//! blocked direction gets no label, a narrow passage counts as much as open ground. The path to
//! a target is the cheapest path of that search (cells under the clearance are not entered,
//! cost grows within 0.8 m of an obstacle), resampled to the network's waypoints.
//!
//! Scene seeds of the splits never overlap: [`Split::first_seed`]; the benchmark uses seeds
//! below [`TRAINING_SEED_START`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vltgs_core::{CostField, GridMap, Path2, Point2, Pose2, Twist2};
use vltgs_sim::{ClutterSpec, FrameOptions, MapSpec, ScenarioKind, World, WorldConfig, generate, scatter_clutter};

use super::field::DistanceField;
use super::sample::{SampleSource, TrainingSample};
use crate::{CvaeError, RangeImage, RangeImageConfig};

pub use vltgs_sim::TRAINING_SEED_START;

/// Which split a dataset belongs to; their scene seeds never overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Split {
    /// Scene seeds from 1,000,000.
    Train,
    /// Scene seeds from 2,000,000.
    Validation,
}

impl Split {
    /// The first scene seed of the split; a split's seeds run up from it.
    pub const fn first_seed(self) -> u64 {
        match self {
            Split::Train => TRAINING_SEED_START,
            Split::Validation => 2 * TRAINING_SEED_START,
        }
    }

    /// `"train"` or `"val"`.
    pub const fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "val",
        }
    }
}

/// The range the LiDAR mount is drawn from, per scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountRange {
    /// Sensor height above the ground, metres.
    pub height_m: (f64, f64),
    /// Largest pitch either way, radians.
    pub max_pitch: f64,
    /// Largest roll either way, radians.
    pub max_roll: f64,
}

impl Default for MountRange {
    fn default() -> Self {
        Self { height_m: (0.5, 1.2), max_pitch: 3f64.to_radians(), max_roll: 2f64.to_radians() }
    }
}

/// What a sample contains and how scenes are made.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetSpec {
    /// The label map around the robot (robot frame).
    pub map: MapSpec,
    /// Poses drawn per scene.
    pub poses_per_scene: usize,
    /// Ground-truth paths per pose, at most (one per bearing sector).
    pub targets_per_pose: usize,
    /// Target distance from the robot, metres.
    pub target_distance_m: (f64, f64),
    /// Target bearing limit either side of the heading, radians.
    pub target_bearing: f64,
    /// Width of a bearing sector, radians.
    pub sector: f64,
    /// Cells closer than this to a non-traversable cell are not entered by the ground-truth
    /// planner (about the Husky's half width), metres.
    pub min_clearance_m: f64,
    /// A target is dropped when its path costs more than this times its straight distance.
    pub max_detour: f64,
    /// Waypoints per ground-truth path (the network's `N`).
    pub waypoints: usize,
    /// Share of scenes that get clutter around their poses.
    pub clutter_share: f64,
    /// How much clutter.
    pub clutter: ClutterSpec,
    /// The LiDAR mount's range; `None` keeps the simulator's default mount (0.70 m, level).
    pub mount: Option<MountRange>,
}

impl Default for DatasetSpec {
    fn default() -> Self {
        Self {
            map: MapSpec { resolution: 0.1, x_min: -4.0, x_max: 16.0, y_min: -10.0, y_max: 10.0 },
            poses_per_scene: 12,
            targets_per_pose: 5,
            target_distance_m: (8.0, 12.0),
            target_bearing: 90f64.to_radians(),
            sector: 10f64.to_radians(),
            min_clearance_m: 0.3,
            max_detour: 1.8,
            waypoints: 16,
            clutter_share: 0.85,
            clutter: ClutterSpec::default(),
            mount: Some(MountRange::default()),
        }
    }
}

impl DatasetSpec {
    /// The recipe before clutter, reachable targets and random mounts (the first shipped
    /// weights' data): 4 targets within ±75°, open scenes, the default mount.
    pub fn open_scenes() -> Self {
        Self {
            targets_per_pose: 4,
            target_bearing: 75f64.to_radians(),
            clutter_share: 0.0,
            mount: None,
            ..Self::default()
        }
    }

    /// The label map's extent and cells, all free pavement (robot frame): a canvas for drawing
    /// obstacles into, for tests and pictures of frames that have no simulated map.
    pub fn blank_map(&self) -> Result<GridMap, CvaeError> {
        let m = &self.map;
        let (w, h) = (((m.x_max - m.x_min) / m.resolution).round(), ((m.y_max - m.y_min) / m.resolution).round());
        GridMap::filled(
            m.resolution,
            Pose2::new(m.x_min, m.y_min, 0.0),
            w as usize,
            h as usize,
            vltgs_core::SemanticClass::Sidewalk.id(),
            vltgs_core::ClassTable::geometric(),
        )
        .map_err(|e| CvaeError::Dataset(format!("label map: {e}")))
    }

    fn validate(&self) -> Result<(), CvaeError> {
        let bad = |what: &str| Err(CvaeError::Dataset(format!("dataset spec: {what}")));
        if self.poses_per_scene == 0 || self.targets_per_pose == 0 {
            return bad("poses per scene and targets per pose must be at least 1");
        }
        let (lo, hi) = self.target_distance_m;
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return bad("target distance must be 0 < min < max");
        }
        if !(self.sector > 0.0 && self.target_bearing > 0.0 && self.target_bearing <= std::f64::consts::PI) {
            return bad("bearing sector and limit must be positive, the limit at most π");
        }
        if !(0.0..=1.0).contains(&self.clutter_share)
            || self.waypoints < 2
            || self.max_detour.is_nan()
            || self.max_detour < 1.0
        {
            return bad("clutter share in [0, 1], at least 2 waypoints, detour factor at least 1");
        }
        Ok(())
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

/// The world of a scene seed as the dataset sees it (the LiDAR mount drawn, clutter scattered)
/// and the robot poses drawn in it, in sample order (a pose whose frame has no ground-truth path
/// gives no sample). For pictures and for checking a sample against its scene.
pub fn scene_world(seed: u64, spec: &DatasetSpec) -> Result<(World, Vec<Pose2>), CvaeError> {
    scene_world_rng(seed, spec).map(|(w, p, _)| (w, p))
}

fn scene_world_rng(seed: u64, spec: &DatasetSpec) -> Result<(World, Vec<Pose2>, ChaCha8Rng), CvaeError> {
    spec.validate()?;
    let sim = |e: vltgs_sim::SimError| CvaeError::Dataset(format!("scene {seed}: {e}"));
    let kind = scene_kind(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0DA7_A5E7);
    let mut config = WorldConfig::default();
    if let Some(m) = spec.mount {
        config.lidar.robot_from_lidar_xyz[2] = rng.random_range(m.height_m.0..=m.height_m.1);
        config.lidar.robot_from_lidar_pitch_roll =
            [rng.random_range(-m.max_pitch..=m.max_pitch), rng.random_range(-m.max_roll..=m.max_roll)];
    }
    let base = generate(kind, seed, &config).map_err(sim)?;
    let poses = draw_poses(&base, &mut rng, spec);
    let world = if rng.random_bool(spec.clutter_share) {
        let mut layout = base.layout().clone();
        scatter_clutter(&mut layout, &mut rng, &poses, &[base.goal(), base.start_pose().translation()], &spec.clutter);
        World::from_layout(layout, base.start_pose(), base.goal(), kind, seed, config).map_err(sim)?
    } else {
        base
    };
    Ok((world, poses, rng))
}

/// Every sample of one scene (poses where no ground-truth path exists are skipped).
pub fn scene_samples(seed: u64, spec: &DatasetSpec) -> Result<Vec<TrainingSample>, CvaeError> {
    let sim = |e: vltgs_sim::SimError| CvaeError::Dataset(format!("scene {seed}: {e}"));
    let kind = scene_kind(seed);
    let (world, poses, mut rng) = scene_world_rng(seed, spec)?;
    let projection = RangeImageConfig::vlp16();
    let opts = FrameOptions { map: spec.map, image: false, reference_path: false };
    let mut out = Vec::new();
    for pose in poses {
        let v0 = rng.random_range(0.3..1.1);
        let w0 = rng.random_range(-0.25..0.25);
        let velocities: Vec<Twist2> = (0..10)
            .map(|_| Twist2::new(v0 + rng.random_range(-0.05..0.05), w0 + rng.random_range(-0.03..0.03)))
            .collect();
        let frame = world.frame(pose, &velocities, 0.0, &opts).map_err(sim)?;
        let map = frame.geometric_map;
        let paths = label_paths(&map, spec, &mut rng)?;
        if paths.is_empty() {
            continue;
        }
        let clouds: Vec<_> = frame.scans.into_iter().map(|s| s.cloud).collect();
        let image = RangeImage::from_scans(&clouds, &projection)?;
        let source = SampleSource { scenario: kind.name().to_string(), seed, world_from_robot: pose };
        out.push(TrainingSample { image, velocities, map, paths, source });
    }
    Ok(out)
}

/// Robot poses on walkable ground of the (uncluttered) world.
fn draw_poses(world: &World, rng: &mut ChaCha8Rng, spec: &DatasetSpec) -> Vec<Pose2> {
    let (lo, hi) = (world.layout().min, world.layout().max);
    let mut out = Vec::new();
    let mut attempts = 0;
    while out.len() < spec.poses_per_scene && attempts < spec.poses_per_scene * 20 {
        attempts += 1;
        let p = Point2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if !world.is_traversable(&p) || !world.is_geometrically_traversable(&p) {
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
        out.push(Pose2::new(p.x, p.y, heading + noise));
    }
    out
}

/// Heading of the route about 3 m on from `p`.
fn route_heading(route: &[Point2], p: &Point2) -> Option<f64> {
    let ahead = route.iter().find(|q| (*q - p).norm() > 3.0).or(route.last())?;
    let d = ahead - p;
    (d.norm() > 0.5).then(|| d.y.atan2(d.x))
}

/// The ground-truth paths of one frame on its robot-frame label map (see the module docs).
pub fn label_paths(map: &GridMap, spec: &DatasetSpec, rng: &mut ChaCha8Rng) -> Result<Vec<Path2>, CvaeError> {
    let Some(start) = map.cell_of(&Point2::origin()) else { return Ok(Vec::new()) };
    let field = DistanceField::from_map(map);
    let r = map.resolution();
    let clearance = |c: (usize, usize)| f64::from(field.at(c.0, c.1));
    let near_start = |c: (usize, usize)| {
        let (dx, dy) = (c.0 as f64 - start.0 as f64, c.1 as f64 - start.1 as f64);
        dx.hypot(dy) * r < 0.6
    };
    let costs = CostField::from_start(map.width(), map.height(), start, |c| {
        let d = clearance(c);
        (d >= spec.min_clearance_m || near_start(c)).then(|| 1.0 + 2.0 * ((0.8 - d) / 0.8).clamp(0.0, 1.0))
    });
    // reachable target cells, by bearing sector
    let sectors = (2.0 * spec.target_bearing / spec.sector).ceil() as usize;
    let mut by_sector: Vec<Vec<(usize, usize)>> = vec![Vec::new(); sectors.max(1)];
    let (dmin, dmax) = spec.target_distance_m;
    for iy in 0..map.height() {
        for ix in 0..map.width() {
            let q = map.cell_center(ix, iy);
            let (d, b) = (q.coords.norm(), q.y.atan2(q.x));
            if d < dmin || d > dmax || b.abs() > spec.target_bearing {
                continue;
            }
            let c = (ix, iy);
            if clearance(c) < spec.min_clearance_m + 0.1 || costs.cost(c) * r > spec.max_detour * d {
                continue;
            }
            let s = (((b + spec.target_bearing) / spec.sector) as usize).min(by_sector.len() - 1);
            by_sector[s].push(c);
        }
    }
    let mut open: Vec<usize> = (0..by_sector.len()).filter(|&s| !by_sector[s].is_empty()).collect();
    let mut paths = Vec::new();
    while paths.len() < spec.targets_per_pose && !open.is_empty() {
        let s = open.swap_remove(rng.random_range(0..open.len()));
        let cells = &by_sector[s];
        let goal = cells[rng.random_range(0..cells.len())];
        let Some(route) = costs.path_to(goal) else { continue };
        let mut pts: Vec<Point2> = vec![Point2::origin()];
        pts.extend(route.iter().skip(1).map(|&(x, y)| map.cell_center(x, y)));
        let path = Path2::new(pts).map_err(|e| CvaeError::Dataset(format!("ground-truth path: {e}")))?;
        paths.push(resample_excluding_origin(&path, spec.waypoints)?);
    }
    Ok(paths)
}

/// `n` points evenly spaced by arc length along `path`, after its first point (the robot's
/// origin, which waypoints exclude).
fn resample_excluding_origin(path: &Path2, n: usize) -> Result<Path2, CvaeError> {
    let bad = |e: String| CvaeError::Dataset(format!("resampled path: {e}"));
    let even = vltgs_metrics::path::resample(path, n + 1).map_err(|e| bad(e.to_string()))?;
    Path2::new(even.points()[1..].to_vec()).map_err(|e| bad(e.to_string()))
}

/// Generates a split's samples, scenes in parallel (rayon) in waves of consecutive seeds;
/// `sink` gets each wave's samples in seed order, `progress` the running sample count. Stops at
/// `samples` (the last wave is cut). Scenes that fail to generate are skipped and reported; more
/// than a tenth of them (plus two) failing is an error.
pub fn generate_split(
    split: Split,
    samples: usize,
    spec: &DatasetSpec,
    mut sink: impl FnMut(Vec<TrainingSample>) -> Result<(), CvaeError>,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SplitReport, CvaeError> {
    spec.validate()?;
    let mut report = SplitReport { first_seed: split.first_seed(), ..SplitReport::default() };
    let mut next = split.first_seed();
    let done = std::sync::atomic::AtomicUsize::new(0);
    while report.samples < samples {
        let missing = samples - report.samples;
        let wave = (missing.div_ceil(spec.poses_per_scene) + 1).clamp(2, 16) as u64;
        let seeds: Vec<u64> = (next..next + wave).collect();
        next += wave;
        let results: Vec<(u64, Result<Vec<TrainingSample>, CvaeError>)> = seeds
            .par_iter()
            .map(|&seed| {
                let r = scene_samples(seed, spec);
                if let Ok(s) = &r {
                    progress(done.fetch_add(s.len(), std::sync::atomic::Ordering::Relaxed) + s.len());
                }
                (seed, r)
            })
            .collect();
        let mut batch = Vec::new();
        for (seed, r) in results {
            report.scenes += 1;
            match r {
                Ok(s) => batch.extend(s),
                Err(e) => report.failed.push(format!("scene {seed}: {e}")),
            }
        }
        batch.truncate(samples - report.samples);
        report.samples += batch.len();
        report.paths += batch.iter().map(|s| s.paths.len()).sum::<usize>();
        sink(batch)?;
        if report.failed.len() > report.scenes / 10 + 2 {
            return Err(CvaeError::Dataset(format!("too many scenes failed: {:?}", report.failed)));
        }
    }
    report.last_seed = next - 1;
    Ok(report)
}

/// What [`generate_split`] made.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct SplitReport {
    /// Samples written.
    pub samples: usize,
    /// Ground-truth paths over them.
    pub paths: usize,
    /// Scenes generated (including failed ones).
    pub scenes: usize,
    /// First scene seed.
    pub first_seed: u64,
    /// Last scene seed tried.
    pub last_seed: u64,
    /// Scenes that failed, with their errors.
    pub failed: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::SemanticClass;

    fn open_map() -> GridMap {
        let map = DatasetSpec::default().blank_map().unwrap();
        assert_eq!((map.width(), map.height()), (200, 200));
        map
    }

    #[test]
    fn blocked_directions_get_no_label() {
        // a wall along y = 0.5-0.6 m, behind and ahead: nothing on the left is reachable
        let mut map = open_map();
        for ix in 0..200 {
            map.set(ix, 105, SemanticClass::Building.id());
        }
        let spec = DatasetSpec { targets_per_pose: 20, ..DatasetSpec::default() };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let paths = label_paths(&map, &spec, &mut rng).unwrap();
        assert!(!paths.is_empty());
        for p in &paths {
            assert_eq!(p.len(), 16);
            // every path stays right of the wall at y = 0.55 m, with clearance
            assert!(p.points().iter().all(|q| q.y < 0.3), "{:?}", p.points());
            let end = p.points().last().unwrap();
            let d = end.coords.norm();
            assert!((7.9..=12.1).contains(&d), "{d}");
        }
    }

    #[test]
    fn open_ground_spreads_labels_over_sectors() {
        let spec = DatasetSpec::default();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let paths = label_paths(&open_map(), &spec, &mut rng).unwrap();
        assert_eq!(paths.len(), spec.targets_per_pose);
        let mut bearings: Vec<f64> = paths.iter().map(|p| p.points()[15].y.atan2(p.points()[15].x)).collect();
        bearings.sort_by(f64::total_cmp);
        assert!(bearings.windows(2).all(|w| w[1] - w[0] > 0.05), "{bearings:?}");
    }

    #[test]
    fn resampling_is_even_and_excludes_the_origin() {
        let path = Path2::from_xy(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)]).unwrap();
        let r = resample_excluding_origin(&path, 8).unwrap();
        assert_eq!(r.len(), 8);
        assert!((r.points()[0] - Point2::new(1.0, 0.0)).norm() < 1e-9);
        assert!((r.points()[7] - Point2::new(4.0, 4.0)).norm() < 1e-9);
    }
}
