//! A campus mixing every element: a street with two zebra crossings and ramps, sidewalks,
//! lawns, a flower bed, a plaza, buildings, trees, benches, poles, bollards and pedestrians.

use super::parts::{self, CURB_WIDTH, Street};
use crate::config::WorldConfig;
use crate::error::{SimError, in_range};
use crate::layout::{Layout, Rect};
use crate::texture::Material;
use crate::world::{ScenarioKind, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Point2, Pose2, SemanticClass as C};

/// Parameters of a campus world.
#[derive(Debug, Clone, PartialEq)]
pub struct CampusParams {
    /// x of the street's near curb, metres.
    pub street_x: f64,
    /// Road width, metres.
    pub road_width: f64,
    /// Curb height, metres (0.10-0.20).
    pub curb_height: f64,
    /// y of the two crossings, metres.
    pub crossings: [f64; 2],
    /// Sidewalk width, metres.
    pub sidewalk_width: f64,
    /// Pedestrians scattered on the walkways.
    pub pedestrians: usize,
}

impl CampusParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        CampusParams {
            street_x: rng.random_range(9.0..14.0),
            road_width: rng.random_range(7.0..10.0),
            curb_height: rng.random_range(0.10..0.20),
            crossings: [rng.random_range(-16.0..-6.0), rng.random_range(6.0..16.0)],
            sidewalk_width: rng.random_range(2.0..3.2),
            pedestrians: rng.random_range(1..5),
        }
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("street x (m)", "in [6, 30] m", self.street_x, 6.0, 30.0)?;
        in_range("road width (m)", "in [3, 20] m", self.road_width, 3.0, 20.0)?;
        in_range("curb height (m)", "in [0.10, 0.20] m", self.curb_height, 0.10, 0.20)?;
        in_range("sidewalk width (m)", "in [1.5, 6] m", self.sidewalk_width, 1.5, 6.0)?;
        for y in self.crossings {
            in_range("crossing y (m)", "in [-25, 25] m", y, -25.0, 25.0)?;
        }
        if (self.crossings[0] - self.crossings[1]).abs() < 6.0 {
            return Err(SimError::InvalidParameter {
                what: "crossing spacing (m)",
                expected: "at least 6 m",
                value: (self.crossings[0] - self.crossings[1]).abs(),
            });
        }
        Ok(())
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xCA3);
        let h = self.curb_height;
        let sw = self.sidewalk_width;
        let st = Street {
            x0: self.street_x,
            width: self.road_width,
            curb_h: h,
            sidewalk: sw,
            verge: 40.0,
            y_min: -30.0,
            y_max: 30.0,
            crossings: self.crossings.iter().map(|&y| (y, rng.random_range(3.0..4.0))).collect(),
        };
        let back = st.near_walk() - 0.5 * sw;
        let far_back = st.far_walk() + 0.5 * sw;
        let mut l =
            Layout::new(Point2::new(-28.0, -30.0), Point2::new(far_back + 28.0, 30.0), C::Grass, Material::Grass);
        st.add(&mut l);
        // near side: approach path, a flower bed beside it, a building with a walkway
        l.patch(Rect::aabb(-28.0, -1.3, back, 1.3), C::Sidewalk, Material::Concrete, h);
        let bed_side: f64 = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let (a, b): (f64, f64) = (bed_side * 1.6, bed_side * (1.6 + rng.random_range(1.5..2.5)));
        let border = rng.random_range(0.06..0.15);
        parts::flower_bed(&mut l, &mut rng, Rect::aabb(-12.0, a.min(b), back - 1.0, a.max(b)), h, border);
        l.patch(Rect::aabb(-18.0, -bed_side * 1.0, -15.0, -bed_side * 14.0), C::Sidewalk, Material::Concrete, h);
        parts::building(&mut l, &mut rng, Rect::aabb(-27.0, -bed_side * 8.0, -19.0, -bed_side * 24.0));
        // far side: plaza in front of a building, reached by a walkway
        let plaza_y = rng.random_range(-4.0..4.0);
        l.patch(Rect::aabb(far_back, plaza_y - 1.3, far_back + 8.0, plaza_y + 1.3), C::Sidewalk, Material::Concrete, h);
        l.patch(
            Rect::aabb(far_back + 8.0, plaza_y - 6.0, far_back + 16.0, plaza_y + 6.0),
            C::Sidewalk,
            Material::Pavers,
            h,
        );
        parts::building(&mut l, &mut rng, Rect::aabb(far_back + 16.0, plaza_y - 14.0, far_back + 27.0, plaza_y + 10.0));
        parts::bench(&mut l, Point2::new(far_back + 12.0, plaza_y + 5.4), 0.0, h);
        parts::bench(&mut l, Point2::new(far_back + 12.0, plaza_y - 5.4), 0.0, h);
        for k in 0..3 {
            parts::bollard(
                &mut l,
                Point2::new(far_back + 8.3, plaza_y - 2.0 + 2.0 * k as f64 - 0.5 * (k as f64 - 1.0)),
                h,
            );
        }
        // street furniture and lawn trees
        for y in [-24.0, -12.0, 0.0, 12.0, 24.0] {
            if st.crossings.iter().all(|&(yc, w)| (y - yc).abs() > 0.5 * w + 1.0) {
                parts::pole(&mut l, Point2::new(st.near_curb() - CURB_WIDTH - 0.3, y + 2.0), h);
            }
        }
        let mut placed = 0;
        while placed < 10 {
            let p = Point2::new(rng.random_range(-26.0..far_back + 26.0), rng.random_range(-28.0..28.0));
            let clear = (-3i32..=3).all(|dx| {
                (-3i32..=3).all(|dy| {
                    let q = p + vltgs_core::Vector2::new(dx as f64, dy as f64);
                    let on = |r: &Rect| r.contains(&q);
                    !l.patches.iter().any(|pt| pt.class != C::Grass && on(&pt.rect))
                        && !l.buildings.iter().any(|b| on(&b.rect))
                })
            });
            if clear {
                parts::tree(&mut l, &mut rng, p, h);
            }
            placed += 1;
        }
        for _ in 0..self.pedestrians {
            let y = rng.random_range(-28.0..28.0);
            let x = if rng.random_bool(0.5) { st.near_walk() } else { st.far_walk() } + rng.random_range(-0.5..0.5);
            if st.crossings.iter().all(|&(yc, w)| (y - yc).abs() > 0.5 * w + 3.0) {
                parts::pedestrian(&mut l, &mut rng, Point2::new(x, y), h);
            }
        }
        let start = Pose2::new(rng.random_range(-14.0..-4.0), rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
        let goals = [
            Point2::new(st.far_walk(), rng.random_range(-26.0..26.0)),
            Point2::new(far_back + 12.0, plaza_y + rng.random_range(-3.0..3.0)),
            Point2::new(st.near_walk(), rng.random_range(-26.0..26.0)),
            Point2::new(-16.5, -bed_side * rng.random_range(4.0..13.0)),
        ];
        let first = rng.random_range(0..goals.len());
        let mut last_err = None;
        for k in 0..goals.len() {
            let goal = goals[(first + k) % goals.len()];
            match World::from_layout(l.clone(), start, goal, ScenarioKind::Campus, seed, config.clone()) {
                Ok(w) if w.reference_path_world(&start.translation()).is_ok() => return Ok(w),
                Ok(_) => last_err = Some(SimError::Generation { scenario: "campus", reason: "no route to the goal" }),
                Err(e) => last_err = Some(e),
            }
        }
        Err(last_err.unwrap_or(SimError::Generation { scenario: "campus", reason: "no goal" }))
    }
}
