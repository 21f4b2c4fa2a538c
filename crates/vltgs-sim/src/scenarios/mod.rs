//! Seeded generators for the paper's four benchmark scenarios, a mixed campus and the paper's
//! ~100 m real-robot route round a building.
//!
//! Every generator draws its parameters from a `ChaCha8Rng` seeded with the seed, builds a
//! [`Layout`], picks a start pose (`world_from_robot`, the robot facing roughly +x from near the
//! origin) and a goal, and checks the property that makes the scenario hard (e.g. the straight
//! line to the goal crosses the flower bed). The world frame is ENU (x east, y north), metres.

mod bench;
mod campus;
mod paper_route;
mod parts;

pub use bench::{CornerParams, CrosswalkParams, CurbParams, FlowerBedParams};
pub use campus::CampusParams;
pub use paper_route::{PaperRouteElements, PaperRouteParams};

use crate::config::WorldConfig;
use crate::error::SimError;
use crate::world::{ScenarioKind, World};
use vltgs_core::{Point2, SemanticClass};

/// The seed split, the one place it is set: scene seeds below this are the benchmark's and the
/// demo's; the generator's training scenes start here and its validation scenes at twice this
/// (`vltgs_cvae::train::dataset::Split`), so no scene is in two splits.
pub const TRAINING_SEED_START: u64 = 1_000_000;

/// Generates a world for a scenario from a seed, with parameters drawn from the seed.
///
/// ```
/// use vltgs_sim::{generate, ScenarioKind, WorldConfig};
/// let a = generate(ScenarioKind::Crosswalk, 7, &WorldConfig::default())?;
/// let b = generate(ScenarioKind::Crosswalk, 7, &WorldConfig::default())?;
/// assert_eq!(a.goal(), b.goal());
/// # Ok::<(), vltgs_sim::SimError>(())
/// ```
pub fn generate(kind: ScenarioKind, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    match kind {
        ScenarioKind::FlowerBed => FlowerBedParams::random(&mut rng).build(seed, config),
        ScenarioKind::Curb => CurbParams::random(&mut rng).build(seed, config),
        ScenarioKind::Crosswalk => CrosswalkParams::random(&mut rng).build(seed, config),
        ScenarioKind::Corner => CornerParams::random(&mut rng).build(seed, config),
        ScenarioKind::Campus => CampusParams::random(&mut rng).build(seed, config),
        ScenarioKind::PaperRoute => PaperRouteParams::random(&mut rng).build(seed, config),
        ScenarioKind::Custom => {
            Err(SimError::Generation { scenario: "custom", reason: "custom worlds are built with World::from_layout" })
        }
    }
}

/// The classes met along the straight segment from `a` to `b` (sampled every 5 cm).
pub fn classes_on_segment(world: &World, a: &Point2, b: &Point2) -> Vec<SemanticClass> {
    let n = ((b - a).norm() / 0.05).ceil().max(1.0) as usize;
    let mut out: Vec<SemanticClass> = Vec::new();
    for i in 0..=n {
        let p = a + (b - a) * (i as f64 / n as f64);
        let c = world.class_at(&p);
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// Fails generation unless the straight line start → goal crosses `class`.
pub(crate) fn require_crossing(
    world: &World,
    class: SemanticClass,
    scenario: &'static str,
    reason: &'static str,
) -> Result<(), SimError> {
    if classes_on_segment(world, &world.start_pose().translation(), &world.goal()).contains(&class) {
        Ok(())
    } else {
        Err(SimError::Generation { scenario, reason })
    }
}
