//! The paper's four benchmark scenarios.

use super::parts::{self, CURB_WIDTH, Street};
use super::require_crossing;
use crate::config::WorldConfig;
use crate::error::{SimError, in_range, positive};
use crate::layout::{Layout, Rect};
use crate::texture::Material;
use crate::world::{ScenarioKind, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vltgs_core::{Point2, Pose2, SemanticClass as C};

fn rng_for(seed: u64, salt: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ salt)
}

fn side(left: bool) -> f64 {
    if left { 1.0 } else { -1.0 }
}

/// *Flower bed*: an L-shaped paved path; a flower bed fills the inside of the bend, so the
/// straight line from the robot to the goal (on the second leg) crosses it.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowerBedParams {
    /// Path width, metres (2-4).
    pub path_width: f64,
    /// Distance from the start to the second leg's centre line, metres.
    pub first_leg: f64,
    /// Goal distance along the second leg from the first leg's centre line, metres.
    pub goal_along: f64,
    /// Flower-bed width (across the first leg), metres.
    pub bed_width: f64,
    /// Border height above the path, metres (≤ 0.15).
    pub border_height: f64,
    /// Whether the path turns left (else right).
    pub turn_left: bool,
    /// Initial heading of the robot, radians.
    pub heading: f64,
}

impl FlowerBedParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        FlowerBedParams {
            path_width: rng.random_range(2.2..3.6),
            first_leg: rng.random_range(9.0..13.0),
            goal_along: rng.random_range(7.0..11.0),
            bed_width: rng.random_range(2.0..3.5),
            border_height: rng.random_range(0.06..0.15),
            turn_left: rng.random_bool(0.5),
            heading: rng.random_range(-0.08..0.08),
        }
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("flower-bed path width (m)", "in [1, 6] m", self.path_width, 1.0, 6.0)?;
        in_range("first leg length (m)", "in [5, 30] m", self.first_leg, 5.0, 30.0)?;
        in_range("goal distance along the second leg (m)", "in [3, 30] m", self.goal_along, 3.0, 30.0)?;
        positive("flower-bed width (m)", self.bed_width)?;
        in_range("flower-bed border height (m)", "in (0, 0.15] m", self.border_height, 1e-3, 0.15)?;
        Ok(())
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = rng_for(seed, 0xF10);
        let s = side(self.turn_left);
        let (w, xt) = (self.path_width, self.first_leg);
        let hw = 0.5 * w;
        let mut l = Layout::new(Point2::new(-14.0, -26.0), Point2::new(xt + 18.0, 26.0), C::Grass, Material::Grass);
        let mat = if rng.random_bool(0.5) { Material::Concrete } else { Material::Pavers };
        l.patch(Rect::aabb(-14.0, -hw, xt + hw, hw), C::Sidewalk, mat, 0.0);
        let y_end = s * (self.goal_along + 8.0);
        l.patch(Rect::aabb(xt - hw, 0.0, xt + hw, y_end), C::Sidewalk, mat, 0.0);
        // the bed fills the inner corner, a little back from both legs
        let gap = 0.3;
        let bed_y0 = s * (hw + gap);
        let bed_y1 = s * (hw + gap + self.bed_width);
        parts::flower_bed(&mut l, &mut rng, Rect::aabb(0.5, bed_y0, xt - hw - gap, bed_y1), 0.0, self.border_height);
        // lawn trees beyond the bed, and on the outer side
        for k in 0..3 {
            let x = (2.0 + 3.0 * k as f64 + rng.random_range(-0.5..0.5)).min(xt - hw - 2.5);
            let p = Point2::new(x, s * (hw + self.bed_width + 3.0 + rng.random_range(0.0..2.0)));
            parts::tree(&mut l, &mut rng, p, 0.0);
        }
        for k in 0..3 {
            let p = Point2::new(
                -4.0 + 6.0 * k as f64 + rng.random_range(-1.0..1.0),
                -s * (hw + rng.random_range(3.0..6.0)),
            );
            parts::tree(&mut l, &mut rng, p, 0.0);
        }
        parts::bench(&mut l, Point2::new(xt - 4.0, -s * (hw + 0.45)), 0.0, 0.0);
        parts::pole(&mut l, Point2::new(4.0, -s * (hw + 0.3)), 0.0);
        parts::pole(&mut l, Point2::new(xt + hw + 0.3, s * 4.0), 0.0);
        let far = Rect::aabb(xt + hw + 4.0, s * -12.0, xt + hw + 14.0, s * 3.0);
        parts::building(&mut l, &mut rng, far);
        let goal = Point2::new(xt + rng.random_range(-0.3..0.3), s * self.goal_along);
        let start = Pose2::new(0.0, rng.random_range(-0.3..0.3), self.heading);
        let world = World::from_layout(l, start, goal, ScenarioKind::FlowerBed, seed, config.clone())?;
        require_crossing(&world, C::FlowerBed, "flower_bed", "the straight line to the goal misses the flower bed")?;
        Ok(world)
    }
}

/// *Curb*: a sidewalk beside a road, separated by a curb; the road and sidewalk bend towards
/// the road's side, so the straight line to the goal crosses the curb.
#[derive(Debug, Clone, PartialEq)]
pub struct CurbParams {
    /// Sidewalk width, metres.
    pub sidewalk_width: f64,
    /// Road width, metres.
    pub road_width: f64,
    /// Curb height, metres (0.10-0.20).
    pub curb_height: f64,
    /// Straight sidewalk before the bend, metres.
    pub before_bend: f64,
    /// Radius of the sidewalk's centre line in the bend, metres.
    pub bend_radius: f64,
    /// Bend angle, radians.
    pub bend_angle: f64,
    /// Goal distance after the bend, metres.
    pub after_bend: f64,
    /// Whether the road is on the robot's left (else right).
    pub road_left: bool,
}

impl CurbParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        CurbParams {
            sidewalk_width: rng.random_range(2.0..3.2),
            road_width: rng.random_range(6.5..9.0),
            curb_height: rng.random_range(0.10..0.20),
            before_bend: rng.random_range(5.0..8.0),
            bend_radius: rng.random_range(18.0..28.0),
            bend_angle: rng.random_range(35f64.to_radians()..55f64.to_radians()),
            after_bend: rng.random_range(5.0..8.0),
            road_left: rng.random_bool(0.5),
        }
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("sidewalk width (m)", "in [1, 6] m", self.sidewalk_width, 1.0, 6.0)?;
        in_range("road width (m)", "in [3, 20] m", self.road_width, 3.0, 20.0)?;
        in_range("curb height (m)", "in [0.10, 0.20] m", self.curb_height, 0.10, 0.20)?;
        positive("straight before the bend (m)", self.before_bend)?;
        in_range("bend radius (m)", "at least 15 m", self.bend_radius, 15.0, 200.0)?;
        in_range("bend angle (rad)", "in (0, 1.6] rad", self.bend_angle, 1e-3, 1.6)?;
        positive("goal distance after the bend (m)", self.after_bend)?;
        Ok(())
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = rng_for(seed, 0xC0B);
        let s = side(self.road_left);
        // centre line of the sidewalk: straight, arc towards the road, straight
        let mut line = vec![Point2::new(-14.0, 0.0)];
        let mut x = -14.0;
        while x < self.before_bend {
            x = (x + 1.5).min(self.before_bend);
            line.push(Point2::new(x, 0.0));
        }
        let n_arc = (self.bend_angle.to_degrees() / 4.0).ceil() as usize;
        let c = Point2::new(self.before_bend, s * self.bend_radius);
        for k in 1..=n_arc {
            let a = self.bend_angle * k as f64 / n_arc as f64;
            line.push(Point2::new(c.x + self.bend_radius * a.sin(), c.y - s * self.bend_radius * a.cos()));
        }
        let end = *line.last().unwrap_or(&c);
        let dir = vltgs_core::Vector2::new(self.bend_angle.cos(), s * self.bend_angle.sin());
        let mut goal = end;
        for k in 1..=12 {
            let p = end + dir * (1.5 * k as f64);
            line.push(p);
            if (1.5 * k as f64 - self.after_bend).abs() < 0.76 {
                goal = p;
            }
        }
        let (sw, rw, h) = (self.sidewalk_width, self.road_width, self.curb_height);
        let mut l = Layout::new(Point2::new(-16.0, -30.0), Point2::new(34.0, 30.0), C::Grass, Material::Grass);
        l.strip(&line, -s * (0.5 * sw + 4.0), 4.0, C::Grass, Material::Grass, h);
        l.strip(&line, s * (0.5 * sw + CURB_WIDTH + 0.5 * rw), 0.5 * rw, C::Road, Material::Asphalt, 0.0);
        l.strip(&line, s * (0.5 * sw + CURB_WIDTH + 0.5 * rw), 0.06, C::Road, Material::LanePaint, 0.0);
        l.strip(&line, 0.0, 0.5 * sw, C::Sidewalk, Material::Concrete, h);
        l.strip(&line, s * (0.5 * sw + 0.5 * CURB_WIDTH), 0.5 * CURB_WIDTH, C::Curb, Material::CurbStone, h);
        // the far side of the road: curb, sidewalk, lawn
        let far = 0.5 * sw + CURB_WIDTH + rw;
        l.strip(&line, s * (far + 0.5 * CURB_WIDTH), 0.5 * CURB_WIDTH, C::Curb, Material::CurbStone, h);
        l.strip(&line, s * (far + CURB_WIDTH + 1.25), 1.25, C::Sidewalk, Material::Concrete, h);
        l.strip(&line, s * (far + CURB_WIDTH + 2.5 + 3.0), 3.0, C::Grass, Material::Grass, h);
        let at = |i: usize, off: f64| {
            let pts = crate::layout::offset_polyline(&line, off);
            pts[i.min(pts.len() - 1)]
        };
        for (k, i) in [3usize, 9, 15, 21].into_iter().enumerate() {
            parts::pole(&mut l, at(i, s * (0.5 * sw - 0.35)), h);
            let t = at(i + 1, -s * (0.5 * sw + 2.5 + rng.random_range(0.0..3.0)));
            parts::tree(&mut l, &mut rng, t, h);
            if k == 1 {
                parts::pedestrian(&mut l, &mut rng, at(i + 2, s * (far + CURB_WIDTH + 1.2)), h);
            }
        }
        parts::bench(&mut l, at(6, -s * (0.5 * sw + 0.4)), 0.0, h);
        let start = Pose2::new(0.0, rng.random_range(-0.3..0.3), rng.random_range(-0.06..0.06));
        let world = World::from_layout(l, start, goal, ScenarioKind::Curb, seed, config.clone())?;
        require_crossing(&world, C::Curb, "curb", "the straight line to the goal stays on the sidewalk")?;
        Ok(world)
    }
}

/// *Crosswalk*: a street across the robot's way with a zebra crossing ahead; the goal is on the
/// far sidewalk, offset along the street so the straight line leaves the crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct CrosswalkParams {
    /// Distance from the start to the near curb, metres.
    pub curb_distance: f64,
    /// Road width, metres.
    pub road_width: f64,
    /// Crossing width, metres.
    pub crossing_width: f64,
    /// Sidewalk width, metres.
    pub sidewalk_width: f64,
    /// Curb height, metres (0.10-0.20).
    pub curb_height: f64,
    /// Goal offset along the street from the crossing's centre, metres (signed, |.| ≥ 4).
    pub goal_offset: f64,
}

impl CrosswalkParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        let off = rng.random_range(5.0..9.0);
        CrosswalkParams {
            curb_distance: rng.random_range(6.0..9.0),
            road_width: rng.random_range(7.0..10.0),
            crossing_width: rng.random_range(3.0..4.0),
            sidewalk_width: rng.random_range(2.0..3.0),
            curb_height: rng.random_range(0.10..0.20),
            goal_offset: if rng.random_bool(0.5) { off } else { -off },
        }
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("distance to the curb (m)", "in [4, 30] m", self.curb_distance, 4.0, 30.0)?;
        in_range("road width (m)", "in [3, 20] m", self.road_width, 3.0, 20.0)?;
        in_range("crossing width (m)", "in [2, 8] m", self.crossing_width, 2.0, 8.0)?;
        in_range("sidewalk width (m)", "in [1.5, 6] m", self.sidewalk_width, 1.5, 6.0)?;
        in_range("curb height (m)", "in [0.10, 0.20] m", self.curb_height, 0.10, 0.20)?;
        in_range("|goal offset| (m)", "in [4, 20] m", self.goal_offset.abs(), 4.0, 20.0)?;
        Ok(())
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = rng_for(seed, 0xC25);
        let h = self.curb_height;
        let st = Street {
            x0: self.curb_distance,
            width: self.road_width,
            curb_h: h,
            sidewalk: self.sidewalk_width,
            verge: 6.0,
            y_min: -32.0,
            y_max: 32.0,
            crossings: vec![(0.0, self.crossing_width)],
        };
        let x_max = st.far_curb() + CURB_WIDTH + st.sidewalk + st.verge;
        let mut l = Layout::new(Point2::new(-14.0, -32.0), Point2::new(x_max + 12.0, 32.0), C::Grass, Material::Grass);
        let back = st.near_walk() - 0.5 * st.sidewalk;
        // lawn and an approach path up to the near sidewalk
        l.patch(Rect::aabb(-14.0, -32.0, back, 32.0), C::Grass, Material::Grass, h);
        st.add(&mut l);
        l.patch(Rect::aabb(-14.0, -1.2, back, 1.2), C::Sidewalk, Material::Concrete, h);
        for s in [-1.0, 1.0] {
            parts::bollard(&mut l, Point2::new(st.near_walk(), s * (0.5 * self.crossing_width + 0.4)), h);
            parts::pole(&mut l, Point2::new(st.near_curb() - CURB_WIDTH - 0.3, s * 9.0), h);
            parts::pole(&mut l, Point2::new(st.far_curb() + CURB_WIDTH + 0.3, s * 12.0), h);
            for k in 0..3 {
                let p = Point2::new(
                    rng.random_range(-10.0..back - 3.0),
                    s * rng.random_range(3.5..14.0) + 4.0 * k as f64 * s,
                );
                parts::tree(&mut l, &mut rng, p, h);
            }
        }
        let py = -self.goal_offset.signum() * rng.random_range(4.0..8.0);
        parts::pedestrian(&mut l, &mut rng, Point2::new(st.far_walk(), py), h);
        // buildings behind the far verge make a street scene
        parts::building(&mut l, &mut rng, Rect::aabb(x_max + 1.0, -28.0, x_max + 11.0, -6.0));
        parts::building(&mut l, &mut rng, Rect::aabb(x_max + 1.0, 2.0, x_max + 11.0, 26.0));
        let goal = Point2::new(st.far_walk(), self.goal_offset);
        let start = Pose2::new(0.0, rng.random_range(-0.2..0.2), rng.random_range(-0.05..0.05));
        let world = World::from_layout(l, start, goal, ScenarioKind::Crosswalk, seed, config.clone())?;
        require_crossing(&world, C::Road, "crosswalk", "the straight line to the goal stays on the zebra crossing")?;
        Ok(world)
    }
}

/// *Corner*: open pavement ahead, a building to one side and the goal behind it, so the straight
/// line hits the building; a walkway wraps round the building.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerParams {
    /// Distance from the start to the building's near face, metres.
    pub building_distance: f64,
    /// Building length along x, metres.
    pub building_length: f64,
    /// Building depth along y, metres.
    pub building_depth: f64,
    /// Lateral gap from the robot's line to the building's side, metres.
    pub lateral_gap: f64,
    /// Walkway width round the building, metres.
    pub walkway_width: f64,
    /// Where along the building's back the goal is, fraction of its length.
    pub goal_fraction: f64,
    /// Whether the building is on the left (else right).
    pub building_left: bool,
}

impl CornerParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        CornerParams {
            building_distance: rng.random_range(6.0..9.0),
            building_length: rng.random_range(10.0..16.0),
            building_depth: rng.random_range(9.0..13.0),
            lateral_gap: rng.random_range(2.0..3.5),
            walkway_width: rng.random_range(2.5..3.5),
            goal_fraction: rng.random_range(0.3..0.6),
            building_left: rng.random_bool(0.5),
        }
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("distance to the building (m)", "in [4, 30] m", self.building_distance, 4.0, 30.0)?;
        in_range("building length (m)", "in [4, 60] m", self.building_length, 4.0, 60.0)?;
        in_range("building depth (m)", "in [4, 60] m", self.building_depth, 4.0, 60.0)?;
        in_range("lateral gap (m)", "in [1, 10] m", self.lateral_gap, 1.0, 10.0)?;
        in_range("walkway width (m)", "in [1.5, 6] m", self.walkway_width, 1.5, 6.0)?;
        in_range("goal fraction", "in [0, 1]", self.goal_fraction, 0.0, 1.0)?;
        Ok(())
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = rng_for(seed, 0xC02);
        let s = side(self.building_left);
        let (bx0, bx1) = (self.building_distance, self.building_distance + self.building_length);
        let (by0, by1) = (self.lateral_gap, self.lateral_gap + self.building_depth);
        let ww = self.walkway_width;
        let ys = |a: f64, b: f64| (s * a, s * b);
        let reach = (by1 + ww + 10.0).max(24.0);
        let mut l = Layout::new(Point2::new(-14.0, -reach), Point2::new(bx1 + 16.0, reach), C::Grass, Material::Grass);
        // open plaza in front of and beside the building
        let (a, b) = ys(-6.0, by0);
        l.patch(Rect::aabb(-14.0, a, bx1 + 8.0, b), C::Sidewalk, Material::Pavers, 0.0);
        // walkway round the building: near face, back, far face
        let (a, b) = ys(by0 - 0.5, by1 + ww);
        l.patch(Rect::aabb(bx0 - ww, a, bx0, b), C::Sidewalk, Material::Concrete, 0.0);
        let (a, b) = ys(by1, by1 + ww);
        l.patch(Rect::aabb(bx0 - ww, a, bx1 + ww, b), C::Sidewalk, Material::Concrete, 0.0);
        let (a, b) = ys(by0 - 0.5, by1 + ww);
        l.patch(Rect::aabb(bx1, a, bx1 + ww, b), C::Sidewalk, Material::Concrete, 0.0);
        let (a, b) = ys(by0, by1);
        parts::building(&mut l, &mut rng, Rect::aabb(bx0, a, bx1, b));
        // furniture on the plaza, clear of the robot's way
        parts::bench(&mut l, Point2::new(bx0 + 2.0, -s * 5.3), 0.0, 0.0);
        parts::bench(&mut l, Point2::new(bx0 + 6.0, -s * 5.3), 0.0, 0.0);
        for k in 0..4 {
            parts::bollard(&mut l, Point2::new(-2.0 + 3.0 * k as f64, -s * 6.3), 0.0);
        }
        parts::pole(&mut l, Point2::new(bx0 - ww - 0.4, s * (by0 + 1.5)), 0.0);
        let pp = Point2::new(bx1 + 3.0 + rng.random_range(0.0..2.0), -s * rng.random_range(1.0..4.0));
        parts::pedestrian(&mut l, &mut rng, pp, 0.0);
        for k in 0..4 {
            let p = Point2::new(-10.0 + 4.0 * k as f64 + rng.random_range(-1.0..1.0), -s * rng.random_range(9.0..14.0));
            parts::tree(&mut l, &mut rng, p, 0.0);
        }
        for k in 0..2 {
            let p = Point2::new(bx0 - ww - 3.5 - 4.0 * k as f64, s * (by0 + 3.0 + rng.random_range(0.0..5.0)));
            parts::tree(&mut l, &mut rng, p, 0.0);
        }
        let goal = Point2::new(bx0 + self.goal_fraction * self.building_length, s * (by1 + 0.5 * ww));
        let start = Pose2::new(0.0, rng.random_range(-0.3..0.3), rng.random_range(-0.05..0.05));
        let world = World::from_layout(l, start, goal, ScenarioKind::Corner, seed, config.clone())?;
        require_crossing(&world, C::Building, "corner", "the straight line to the goal misses the building")?;
        Ok(world)
    }
}
