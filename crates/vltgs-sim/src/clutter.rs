//! Random geometry around chosen robot poses: walls and building corners at random angles,
//! hedges, parked cars, benches, trees, poles, bollard rows, people, narrow passages and dead
//! ends, raised steps at random offsets and angles. The generator's training data need free space
//! that the LiDAR shapes; the benchmark layouts alone are almost all open ground, where one fixed
//! fan of paths is nearly optimal whatever the scan shows.
//!
//! ```
//! use rand::SeedableRng;
//! use vltgs_core::Pose2;
//! use vltgs_sim::{ClutterSpec, ScenarioKind, WorldConfig, generate, scatter_clutter};
//!
//! let world = generate(ScenarioKind::Curb, 3, &WorldConfig::default())?;
//! let mut layout = world.layout().clone();
//! let anchors = [world.start_pose()];
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
//! let added = scatter_clutter(&mut layout, &mut rng, &anchors, &[world.goal()], &ClutterSpec::default());
//! assert!(added > 0);
//! // the anchor itself stays clear
//! assert!(layout.buildings.iter().all(|b| !b.rect.contains(&world.start_pose().translation())));
//! # Ok::<(), vltgs_sim::SimError>(())
//! ```

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Point2, Pose2, SemanticClass, Vector2};

use crate::layout::{Building, Layout, Obstacle, ObstacleKind, Patch, Rect};
use crate::texture::Material;

/// How much clutter, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ClutterSpec {
    /// Items per anchor pose, drawn uniformly from this range (inclusive); a passage counts as one.
    pub items_per_anchor: (usize, usize),
    /// Distance of an item from its anchor, metres.
    pub distance_m: (f64, f64),
    /// Bearing limit either side of the anchor's heading, radians (items behind the robot matter
    /// little to a generator that plans ahead).
    pub bearing: f64,
    /// No item comes closer than this to an anchor or a keep-clear point, metres.
    pub keep_clear_m: f64,
}

impl Default for ClutterSpec {
    fn default() -> Self {
        Self { items_per_anchor: (1, 6), distance_m: (1.8, 13.0), bearing: 110f64.to_radians(), keep_clear_m: 1.0 }
    }
}

/// Distance from a point to a rectangle (0 inside), metres.
fn rect_distance(r: &Rect, p: &Point2) -> f64 {
    let (u, v) = r.local(p);
    let (du, dv) = ((u.abs() - r.half_length).max(0.0), (v.abs() - r.half_width).max(0.0));
    du.hypot(dv)
}

/// Height of the ground under `p`: the top of the last patch painted there, else 0.
fn ground_at(layout: &Layout, p: &Point2) -> f64 {
    layout.patches.iter().rev().find(|pt| pt.rect.contains(p)).map_or(0.0, |pt| pt.height_at(p))
}

struct Placer<'a> {
    clear: Vec<Point2>,
    keep: f64,
    min: Point2,
    max: Point2,
    layout: &'a mut Layout,
    added: usize,
}

impl Placer<'_> {
    fn inside(&self, p: &Point2) -> bool {
        p.x > self.min.x && p.y > self.min.y && p.x < self.max.x && p.y < self.max.y
    }
    fn rect_ok(&self, r: &Rect) -> bool {
        r.corners().iter().all(|c| self.inside(c)) && self.clear.iter().all(|a| rect_distance(r, a) >= self.keep)
    }
    fn circle_ok(&self, p: &Point2, radius: f64) -> bool {
        self.inside(p) && self.clear.iter().all(|a| (a - p).norm() - radius >= self.keep)
    }
    fn building(&mut self, rect: Rect, height: f64, facade: [u8; 3]) -> bool {
        if !self.rect_ok(&rect) {
            return false;
        }
        self.layout.buildings.push(Building { rect, height, facade });
        self.added += 1;
        true
    }
    fn obstacle(&mut self, kind: ObstacleKind, p: Point2, radius: f64, height: f64, yaw: f64, colour: [u8; 3]) -> bool {
        if !self.circle_ok(&p, radius) {
            return false;
        }
        let base_z = ground_at(self.layout, &p);
        self.layout.obstacles.push(Obstacle { kind, position: p, base_z, radius, height, yaw, colour });
        self.added += 1;
        true
    }
}

/// Adds clutter around each anchor pose (`world_from_robot`) of `layout`, keeping every anchor and
/// every point of `keep_clear` (a goal, say) at least [`ClutterSpec::keep_clear_m`] from any
/// item, and every item inside the layout. Returns the number of items added.
pub fn scatter_clutter(
    layout: &mut Layout,
    rng: &mut ChaCha8Rng,
    anchors: &[Pose2],
    keep_clear: &[Point2],
    spec: &ClutterSpec,
) -> usize {
    let mut clear: Vec<Point2> = anchors.iter().map(|a| a.translation()).collect();
    clear.extend_from_slice(keep_clear);
    let (min, max) = (layout.min + Vector2::new(0.5, 0.5), layout.max - Vector2::new(0.5, 0.5));
    let mut placer = Placer { clear, keep: spec.keep_clear_m, min, max, layout, added: 0 };
    let (lo, hi) = (spec.items_per_anchor.0, spec.items_per_anchor.1.max(spec.items_per_anchor.0));
    for anchor in anchors {
        let items = rng.random_range(lo..=hi);
        for _ in 0..items {
            // a few tries per item: a rejected spot (too close to an anchor) is redrawn
            for _ in 0..6 {
                if place_one(&mut placer, rng, anchor, spec) {
                    break;
                }
            }
        }
    }
    placer.added
}

const FACADES: [[u8; 3]; 5] = [[165, 82, 62], [196, 180, 150], [150, 150, 150], [180, 120, 90], [120, 118, 112]];
const HEDGES: [[u8; 3]; 3] = [[46, 88, 40], [58, 100, 46], [38, 76, 36]];
const CARS: [[u8; 3]; 6] =
    [[190, 30, 35], [30, 60, 140], [220, 220, 220], [35, 35, 38], [150, 150, 155], [90, 110, 70]];

/// A box-shaped piece of clutter: sizes, how often it lies along the robot's heading, colours.
struct BoxKind {
    half_length: std::ops::Range<f64>,
    half_width: std::ops::Range<f64>,
    /// Probability of lying along the anchor's heading (± `jitter` rad) rather than at any yaw.
    aligned: f64,
    jitter: f64,
    height: std::ops::Range<f64>,
    colours: &'static [[u8; 3]],
}

/// A hedge or a flower-bed border.
const HEDGE: BoxKind = BoxKind {
    half_length: 1.0..4.5,
    half_width: 0.25..0.55,
    aligned: 0.5,
    jitter: 0.3,
    height: 0.5..1.4,
    colours: &HEDGES,
};
/// A parked car.
const CAR: BoxKind = BoxKind {
    half_length: 2.1..2.45,
    half_width: 0.85..0.95,
    aligned: 0.6,
    jitter: 0.2,
    height: 1.4..1.65,
    colours: &CARS,
};

/// Places one `kind` box at `at`. The draws keep their order (sizes, yaw, height, colour) so that
/// a seed gives the same scene whatever the kind table looks like.
fn place_box(p: &mut Placer<'_>, rng: &mut ChaCha8Rng, at: Point2, heading: f64, yaw_any: f64, kind: &BoxKind) -> bool {
    let rect = Rect {
        center: at,
        half_length: rng.random_range(kind.half_length.clone()),
        half_width: rng.random_range(kind.half_width.clone()),
        yaw: if rng.random_bool(kind.aligned) {
            heading + rng.random_range(-kind.jitter..kind.jitter)
        } else {
            yaw_any
        },
    };
    p.building(rect, rng.random_range(kind.height.clone()), kind.colours[rng.random_range(0..kind.colours.len())])
}

fn place_one(p: &mut Placer<'_>, rng: &mut ChaCha8Rng, anchor: &Pose2, spec: &ClutterSpec) -> bool {
    let d = rng.random_range(spec.distance_m.0..spec.distance_m.1);
    // bearings bunch ahead (the sum of two uniforms), where the generator's paths go
    let b = 0.5 * (rng.random_range(-spec.bearing..spec.bearing) + rng.random_range(-spec.bearing..spec.bearing));
    let heading = anchor.theta + b;
    let at = anchor.translation() + Vector2::new(heading.cos(), heading.sin()) * d;
    let yaw_any = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    match rng.random_range(0..100) {
        // a wall at a random angle
        0..=13 => {
            let rect = Rect {
                center: at,
                half_length: rng.random_range(1.0..5.0),
                half_width: rng.random_range(0.1..0.18),
                yaw: yaw_any,
            };
            p.building(rect, rng.random_range(1.0..3.0), FACADES[rng.random_range(0..FACADES.len())])
        }
        // a building whose corner is near the drawn point
        14..=23 => {
            let (hl, hw) = (rng.random_range(2.0..7.0), rng.random_range(2.0..7.0));
            let yaw = anchor.theta + rng.random_range(-0.8..0.8);
            let (s, c) = yaw.sin_cos();
            let (su, sv) = (if rng.random_bool(0.5) { 1.0 } else { -1.0 }, if b > 0.0 { 1.0 } else { -1.0 });
            let offset = Vector2::new(c * su * hl - s * sv * hw, s * su * hl + c * sv * hw);
            let rect = Rect { center: at + offset, half_length: hl, half_width: hw, yaw };
            p.building(rect, rng.random_range(5.0..12.0), FACADES[rng.random_range(0..FACADES.len())])
        }
        24..=35 => place_box(p, rng, at, anchor.theta, yaw_any, &HEDGE),
        36..=45 => place_box(p, rng, at, anchor.theta, yaw_any, &CAR),
        46..=52 => p.obstacle(ObstacleKind::Bench, at, 0.9, 0.9, yaw_any, [150, 105, 60]),
        53..=59 => {
            let g = HEDGES[rng.random_range(0..HEDGES.len())];
            p.obstacle(ObstacleKind::Tree, at, rng.random_range(0.8..2.0), rng.random_range(4.0..8.0), 0.0, g)
        }
        60..=65 => p.obstacle(ObstacleKind::Pole, at, rng.random_range(0.06..0.15), 4.0, 0.0, [70, 74, 80]),
        // a row of bollards across or along the way
        66..=72 => {
            let n = rng.random_range(3..7);
            let gap = rng.random_range(1.1..2.0);
            let dir = Vector2::new(yaw_any.cos(), yaw_any.sin());
            let mut any = false;
            for k in 0..n {
                let q = at + dir * (gap * (k as f64 - 0.5 * (n - 1) as f64));
                any |= p.obstacle(ObstacleKind::Bollard, q, 0.1, 0.9, 0.0, [150, 150, 145]);
            }
            any
        }
        73..=78 => {
            let mut any = false;
            for _ in 0..rng.random_range(1..4) {
                let q = at + Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                let shirt = CARS[rng.random_range(0..CARS.len())];
                any |= p.obstacle(ObstacleKind::Pedestrian, q, 0.25, rng.random_range(1.6..1.85), 0.0, shirt);
            }
            any
        }
        // a raised step (a platform 12-20 cm up) at a random offset and angle
        79..=86 => {
            let rect = Rect {
                center: at,
                half_length: rng.random_range(1.0..5.0),
                half_width: rng.random_range(1.0..4.0),
                yaw: yaw_any,
            };
            if !p.rect_ok(&rect) {
                return false;
            }
            let top = ground_at(p.layout, &rect.center) + rng.random_range(0.12..0.2);
            p.layout.patches.push(Patch::flat(rect, SemanticClass::Sidewalk, Material::Concrete, top));
            p.added += 1;
            true
        }
        // a narrow passage between two walls or hedges, sometimes a dead end
        _ => {
            let gap = rng.random_range(0.9..1.7);
            let len = rng.random_range(2.0..7.0);
            let yaw = anchor.theta + b * 0.5 + rng.random_range(-0.3..0.3);
            let (along, across) = (Vector2::new(yaw.cos(), yaw.sin()), Vector2::new(-yaw.sin(), yaw.cos()));
            let start = anchor.translation() + Vector2::new(heading.cos(), heading.sin()) * d.min(6.0);
            let centre = start + along * (0.5 * len);
            let (h, colour) = if rng.random_bool(0.5) {
                (rng.random_range(1.0..2.5), FACADES[rng.random_range(0..FACADES.len())])
            } else {
                (rng.random_range(0.7..1.4), HEDGES[rng.random_range(0..HEDGES.len())])
            };
            let t = rng.random_range(0.12..0.35);
            let mut any = false;
            for side in [-1.0, 1.0] {
                let rect = Rect {
                    center: centre + across * side * (0.5 * gap + t),
                    half_length: 0.5 * len,
                    half_width: t,
                    yaw,
                };
                any |= p.building(rect, h, colour);
            }
            if any && rng.random_bool(0.3) {
                let rect = Rect {
                    center: centre + along * (0.5 * len + t),
                    half_length: t,
                    half_width: 0.5 * gap + 2.0 * t,
                    yaw,
                };
                p.building(rect, h, colour);
            }
            any
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ScenarioKind, World, WorldConfig, generate};
    use rand::SeedableRng;

    #[test]
    fn cluttered_worlds_build_and_keep_the_anchors_clear() {
        for (k, kind) in [ScenarioKind::Campus, ScenarioKind::Corner].into_iter().enumerate() {
            let base = generate(kind, 11 + k as u64, &WorldConfig::default()).unwrap();
            let mut layout = base.layout().clone();
            let start = base.start_pose();
            let anchors = [start, Pose2::new(start.x + 3.0, start.y, start.theta)];
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let spec = ClutterSpec { items_per_anchor: (6, 6), ..ClutterSpec::default() };
            let n = scatter_clutter(&mut layout, &mut rng, &anchors, &[base.goal()], &spec);
            assert!(n >= 6, "{n} items");
            let world =
                World::from_layout(layout, start, base.goal(), kind, base.seed(), WorldConfig::default()).unwrap();
            for a in &anchors {
                assert!(world.is_geometrically_traversable(&a.translation()));
            }
        }
    }
}
