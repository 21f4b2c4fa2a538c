//! The scenario scenes of `fixtures/scenes/`: one simulated frame per scenario as a ROS 2
//! recording, with its ground truth.
//!
//! A scene file holds what [`write_frame`] writes (3 VLP-16 scans, 10
//! odometry samples, the JPEG camera image and its calibration, the robot's and the goal's fixes,
//! the reference path on [`REFERENCE_PATH_TOPIC`]), plus the
//! semantic ground-truth map on [`SEMANTIC_MAP_TOPIC`] (class ids in a `nav_msgs/OccupancyGrid`,
//! `base_link`) and the scenario name and seed on [`SCENARIO_TOPIC`]. The ground truth is stored
//! rather than regenerated from the seed, so a scene stays valid when vltgs-sim's generator
//! changes. Regenerate the fixtures with `cargo run -p vltgs-io --features sim --example
//! make_scenes`.
//!
//! To keep each file well under 1 MB the scans are cropped to what the generator sees (the
//! front 200° of the range image) plus every return within [`CROP_KEEP_RADIUS_M`] of the
//! sensor all around (what the controller's footprint checks need).

use std::io::{Seek, Write};
use std::path::Path;

use vltgs_core::{ClassTable, GeoFix, GridMap, LidarPoint, Path2, PointCloud};
use vltgs_sim::{FrameOptions, ScenarioKind, SimFrame, WorldConfig};

use super::{GOAL_FIX_TOPIC, REFERENCE_PATH_TOPIC, sim_stamp_ns, write_frame};
use crate::msg::{Header, NavSatFix, OccupancyGrid, StringMsg};
use crate::{IoError, Recording, RecordingWriter, Result, TopicMap};

/// Topic of the semantic ground-truth map (class ids, `base_link`).
pub const SEMANTIC_MAP_TOPIC: &str = "/ground_truth/semantic_map";
/// Topic of the scenario name and seed, `"<scenario> seed <n>"`.
pub const SCENARIO_TOPIC: &str = "/scenario";
/// Returns within this distance of the sensor are kept in every direction, metres.
pub const CROP_KEEP_RADIUS_M: f32 = 3.0;
/// Half the generator's horizontal field of view, degrees.
pub const CROP_HALF_FOV_DEG: f32 = 100.0;
/// The four scenarios of the paper's evaluation, in the demo's order.
pub const SCENARIOS: [ScenarioKind; 4] =
    [ScenarioKind::FlowerBed, ScenarioKind::Curb, ScenarioKind::Crosswalk, ScenarioKind::Corner];

/// Keeps the front 200° and everything within [`CROP_KEEP_RADIUS_M`].
pub fn crop_scan(cloud: &PointCloud) -> PointCloud {
    let half = CROP_HALF_FOV_DEG.to_radians();
    let keep = |p: &LidarPoint| p.y.atan2(p.x).abs() <= half || p.x.hypot(p.y) <= CROP_KEEP_RADIUS_M;
    PointCloud::new(cloud.points().iter().filter(|p| keep(p)).copied().collect())
}

/// Simulates the start frame of `kind` with `seed` (default world, its 640x360 camera).
pub fn simulate_scene(kind: ScenarioKind, seed: u64) -> Result<SimFrame> {
    let world = vltgs_sim::generate(kind, seed, &WorldConfig::default())?;
    Ok(world.frame(world.start_pose(), &world.approach_velocities(), 0.0, &FrameOptions::default())?)
}

/// Writes a scene file from a simulated frame (scans cropped, see the module docs).
pub fn write_scene(path: impl AsRef<Path>, frame: &SimFrame) -> Result<()> {
    let mut w = RecordingWriter::create(path.as_ref())?;
    write_scene_into(&mut w, frame)?;
    w.finish()?;
    Ok(())
}

/// Writes a scene into an open recording (e.g. one in memory); [`write_scene`] for a file.
pub fn write_scene_into<W: Write + Seek>(w: &mut RecordingWriter<W>, frame: &SimFrame) -> Result<()> {
    let mut cropped = frame.clone();
    for scan in &mut cropped.scans {
        scan.cloud = crop_scan(&scan.cloud);
    }
    write_frame(w, &cropped, &TopicMap::husky())?;
    let t = sim_stamp_ns(frame.stamp);
    w.write(SEMANTIC_MAP_TOPIC, t, &OccupancyGrid::from_class_map(&frame.semantic_map, Header::new(t, "base_link")))?;
    w.write(SCENARIO_TOPIC, t, &StringMsg { data: format!("{} seed {}", frame.scenario.name(), frame.seed) })?;
    Ok(())
}

/// A scene's ground truth, as [`write_scene`] stored it (who reads it knows the truth: the
/// demo's and the benchmarks' scoring, never a selector).
#[derive(Debug, Clone)]
pub struct SceneTruth {
    /// `"<scenario> seed <n>"`, or `fallback_name` when the topic is missing.
    pub name: String,
    /// The goal's fix.
    pub goal_fix: GeoFix,
    /// Semantic ground truth in the first frame's robot frame ([`ClassTable::semantic`]).
    pub semantic_map: GridMap,
    /// The human-like reference path in the first frame's robot frame.
    pub reference_path: Path2,
}

impl SceneTruth {
    /// Reads the ground truth of a scene recording; `source` names it in errors (and is its name
    /// when the scenario topic is missing).
    pub fn read(rec: &Recording, source: &str) -> Result<Self> {
        let missing =
            |topic: &str| IoError::Recording { path: source.into(), reason: format!("no message on {topic}") };
        let name = rec
            .read_topic::<StringMsg>(SCENARIO_TOPIC)
            .ok()
            .and_then(|v| v.into_iter().next())
            .map(|(_, m)| m.data)
            .unwrap_or_else(|| source.to_string());
        let goal = rec.read_topic::<NavSatFix>(GOAL_FIX_TOPIC)?;
        let goal_fix =
            goal.first().map(|(_, m)| m.to_geo_fix()).transpose()?.flatten().ok_or_else(|| missing(GOAL_FIX_TOPIC))?;
        let map = rec.read_topic::<OccupancyGrid>(SEMANTIC_MAP_TOPIC)?;
        let semantic_map =
            map.first().ok_or_else(|| missing(SEMANTIC_MAP_TOPIC))?.1.to_class_map(ClassTable::semantic())?;
        let reference = rec.read_topic::<crate::msg::Path>(REFERENCE_PATH_TOPIC)?;
        let reference_path = reference.first().ok_or_else(|| missing(REFERENCE_PATH_TOPIC))?.1.to_path2()?;
        Ok(SceneTruth { name, goal_fix, semantic_map, reference_path })
    }
}
