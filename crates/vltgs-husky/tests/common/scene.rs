//! The fixture scenes of `fixtures/scenes/` as replays, with the ground truth the tests check
//! against (written by `vltgs_io::sim::scene`).

use vltgs_core::{GeoFix, Path2};
use vltgs_husky::ReplayRobot;
use vltgs_io::sim::scene::SceneTruth;
use vltgs_io::{Recording, TopicMap};

/// A scene's frames and what the simulator knew.
pub struct Scene {
    pub replay: ReplayRobot,
    pub goal_fix: GeoFix,
    pub reference_path: Path2,
}

impl Scene {
    /// A scene from a recording (a fixture file, or one written in memory).
    pub fn from_recording(rec: &Recording, name: &str) -> Scene {
        let truth = SceneTruth::read(rec, name).expect("the scene's ground truth");
        let replay = ReplayRobot::from_recording(rec, &TopicMap::husky(), name).expect("a replay");
        Scene { replay, goal_fix: truth.goal_fix, reference_path: truth.reference_path }
    }
}

/// `fixtures/scenes/<name>.mcap`.
pub fn fixture(name: &str) -> Scene {
    let path = format!("{}/../../fixtures/scenes/{name}.mcap", env!("CARGO_MANIFEST_DIR"));
    Scene::from_recording(&Recording::open(&path).expect("fixture scene"), name)
}
