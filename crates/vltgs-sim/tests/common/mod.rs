//! Small hand-made worlds for the tests.
#![allow(dead_code)]

use vltgs_core::{Point2, Pose2, SemanticClass as C};
use vltgs_sim::{Camera, Layout, Material, Rect, ScenarioKind, World, WorldConfig};

/// A small camera so rendering tests stay quick in the dev profile.
pub fn small_config() -> WorldConfig {
    WorldConfig { camera: Camera::default().resized(160, 90).expect("a positive size"), ..WorldConfig::default() }
}

/// Flat pavement everywhere, robot at the origin facing +x.
pub fn flat_world(config: WorldConfig) -> World {
    let l = Layout::new(Point2::new(-30.0, -30.0), Point2::new(30.0, 30.0), C::Sidewalk, Material::Concrete);
    World::from_layout(l, Pose2::IDENTITY, Point2::new(10.0, 0.0), ScenarioKind::Custom, 5, config).unwrap()
}

/// A sidewalk (top `curb` m) for x < 4 m and road beyond, robot at the origin facing +x.
pub fn curb_world(curb: f64, config: WorldConfig) -> World {
    let mut l = Layout::new(Point2::new(-20.0, -20.0), Point2::new(20.0, 20.0), C::Road, Material::Asphalt);
    l.patch(Rect::aabb(-20.0, -20.0, 3.85, 20.0), C::Sidewalk, Material::Concrete, curb);
    l.patch(Rect::aabb(3.85, -20.0, 4.0, 20.0), C::Curb, Material::CurbStone, curb);
    World::from_layout(l, Pose2::IDENTITY, Point2::new(-5.0, 0.0), ScenarioKind::Custom, 9, config).unwrap()
}
