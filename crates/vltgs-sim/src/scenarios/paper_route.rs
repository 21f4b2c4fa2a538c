//! *Paper route*: the paper's real-robot route (its Fig. 1), about 100 m round a building.
//!
//! From the start the route follows a campus path beside a flower bed (1), turns right onto the
//! sidewalk of a street behind a raised curb (2), turns left round the building's corner onto a
//! walkway along its side (3), and crosses a second street on a zebra crossing (4) to the goal
//! on the far sidewalk, behind the building. World frame (x east, y north), metres; the start is
//! near the origin facing about +x, the building lies north-east of it:
//!
//! ```text
//!  ─────────── goal ─────────────────── far sidewalk ──   y ≈ 29
//!  ══════════════════ street ═══════════ ▥ zebra ═════
//!  ──────────────────────────────────────┐ near sidewalk
//!                ┌─────── building ─────┐│
//!  start ──────┐ │                      ││ walkway
//!   flower bed │ └──────────────────(3)─┘│
//!  ────────────┴─────── sidewalk ────────┘                y ≈ -8
//!  ════════════════ road behind the curb ═════════════
//! ```
//!
//! The streets' sidewalks cross the whole area, but the walks join them only at the path's bend
//! and at the walkway's two ends, and the road is semantically traversable only on the zebra,
//! so the human way (the reference path) is this route and no other. Where the four elements
//! lie is given by [`PaperRouteParams::elements`], for checks and pictures.

use super::parts::{self, CURB_WIDTH, Street};
use super::{classes_on_segment, require_crossing};
use crate::config::WorldConfig;
use crate::error::{SimError, in_range};
use crate::layout::{Layout, Rect};
use crate::texture::Material;
use crate::world::{ScenarioKind, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_2;
use vltgs_core::{Point2, Pose2, SemanticClass as C};

/// Gap between the start path and the flower bed, metres (the bed's border is just off the path).
const BED_GAP: f64 = 0.2;
/// The goal stays at least this far from either end of the building's back, metres, so that it
/// is behind the building.
const GOAL_INSET: f64 = 4.0;

/// Parameters of the paper's route. Every length is in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperRouteParams {
    /// Width of the campus path the robot starts on.
    pub path_width: f64,
    /// Distance from the start to the middle of the path's bend towards the street.
    pub first_leg: f64,
    /// Depth of the flower bed beside the path (across it).
    pub bed_width: f64,
    /// Height of the bed's border above the path (≤ 0.15).
    pub border_height: f64,
    /// Lawn between the flower bed and the street's grass verge.
    pub lawn_width: f64,
    /// Width of every street sidewalk.
    pub sidewalk_width: f64,
    /// Height of both streets' curbs (0.10-0.20).
    pub curb_height: f64,
    /// Road width of the street beside the sidewalk (the curb's).
    pub curb_road_width: f64,
    /// Grass verge behind each sidewalk, between it and the building.
    pub verge: f64,
    /// Lawn between the path's bend and the building's west face.
    pub building_setback: f64,
    /// Building length along the sidewalk (x).
    pub building_length: f64,
    /// Building depth from the sidewalk to the crossed street (y).
    pub building_depth: f64,
    /// Width of the walkway along the building's east face.
    pub walkway_width: f64,
    /// Road width of the street the route crosses.
    pub street_width: f64,
    /// Width of the zebra crossing.
    pub crossing_width: f64,
    /// How far west of the walkway's middle the crossing's middle is.
    pub crossing_shift: f64,
    /// Length of the route's centre line (its straight legs end to end) that the goal is placed
    /// for; it lies on the far sidewalk, behind the building (the straight line from the start
    /// to it crosses the building, and it is at least 4 m from either end of the building's
    /// back), which may shorten the route. The reference path cuts the corners and comes out
    /// 3-4 m shorter (98-103 m for the 102-106 m that [`PaperRouteParams::random`] draws).
    pub route_length: f64,
    /// Initial heading of the robot, radians.
    pub heading: f64,
}

/// Where the four elements of a paper-route world lie, world frame, metres: the route passes
/// each of them (the flower bed and the curb beside it, the corner round it, the crossing over it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRouteElements {
    /// (1) The flower bed's footprint, its border included.
    pub flower_bed: Rect,
    /// (2) The curb stones between the sidewalk and the road along the stretch the route walks
    /// (from the path's bend to the walkway).
    pub curb: Rect,
    /// (3) The building corner the route turns round (the building's south-east corner).
    pub corner: Point2,
    /// (4) The zebra crossing's footprint (the only semantically traversable part of the road).
    pub crossing: Rect,
    /// The building the route goes round.
    pub building: Rect,
}

/// Everything the parameters place, world frame, metres (x east, y north).
struct Geometry {
    /// Half the start path's width.
    hw: f64,
    /// y of the curb sidewalk's back (north) edge and of its middle.
    s1_back: f64,
    y_s1: f64,
    /// y of the curb street's near road edge (where its curb stone starts).
    curb_near: f64,
    /// The building's west, south, east and north faces.
    bx0: f64,
    by0: f64,
    bx1: f64,
    by1: f64,
    /// x of the walkway's middle.
    x_walk: f64,
    /// y of the crossed street's near sidewalk back (south) edge, of its near road edge and of
    /// its far sidewalk's middle.
    n_back: f64,
    street_near: f64,
    y_far: f64,
    /// x of the crossing's middle and of the goal.
    x_cross: f64,
    x_goal: f64,
    /// The simulated area.
    min: Point2,
    max: Point2,
}

impl PaperRouteParams {
    /// Parameters drawn from `rng`.
    pub fn random(rng: &mut ChaCha8Rng) -> Self {
        PaperRouteParams {
            path_width: rng.random_range(2.0..2.6),
            first_leg: rng.random_range(10.0..12.0),
            bed_width: rng.random_range(2.0..3.0),
            border_height: rng.random_range(0.06..0.15),
            lawn_width: rng.random_range(1.0..2.0),
            sidewalk_width: rng.random_range(2.0..2.6),
            curb_height: rng.random_range(0.10..0.20),
            curb_road_width: rng.random_range(6.5..9.0),
            verge: rng.random_range(0.3..0.6),
            building_setback: rng.random_range(2.5..4.0),
            building_length: rng.random_range(30.0..34.0),
            building_depth: rng.random_range(20.0..24.0),
            walkway_width: rng.random_range(2.0..2.6),
            street_width: rng.random_range(7.0..9.5),
            crossing_width: rng.random_range(3.0..4.0),
            crossing_shift: rng.random_range(0.0..3.0),
            route_length: rng.random_range(102.0..106.0),
            heading: rng.random_range(-0.08..0.08),
        }
    }

    /// The parameters [`crate::generate`] draws for `ScenarioKind::PaperRoute` and `seed`.
    pub fn for_seed(seed: u64) -> Self {
        Self::random(&mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("path width (m)", "in [1.5, 4] m", self.path_width, 1.5, 4.0)?;
        in_range("first leg length (m)", "in [5, 30] m", self.first_leg, 5.0, 30.0)?;
        in_range("flower-bed width (m)", "in [1, 6] m", self.bed_width, 1.0, 6.0)?;
        in_range("flower-bed border height (m)", "in (0, 0.15] m", self.border_height, 1e-3, 0.15)?;
        in_range("lawn width (m)", "in [0.5, 10] m", self.lawn_width, 0.5, 10.0)?;
        in_range("sidewalk width (m)", "in [1.5, 6] m", self.sidewalk_width, 1.5, 6.0)?;
        in_range("curb height (m)", "in [0.10, 0.20] m", self.curb_height, 0.10, 0.20)?;
        in_range("road width (m)", "in [3, 20] m", self.curb_road_width, 3.0, 20.0)?;
        in_range("verge width (m)", "in [0.1, 5] m", self.verge, 0.1, 5.0)?;
        in_range("building setback (m)", "in [1, 20] m", self.building_setback, 1.0, 20.0)?;
        in_range("building length (m)", "in [10, 80] m", self.building_length, 2.0 * GOAL_INSET + 2.0, 80.0)?;
        in_range("building depth (m)", "in [4, 80] m", self.building_depth, 4.0, 80.0)?;
        in_range("walkway width (m)", "in [1.5, 6] m", self.walkway_width, 1.5, 6.0)?;
        in_range("street width (m)", "in [3, 20] m", self.street_width, 3.0, 20.0)?;
        in_range("crossing width (m)", "in [2, 8] m", self.crossing_width, 2.0, 8.0)?;
        // the crossing must stay in reach of the walkway's end and east of the goal
        in_range("crossing shift (m)", "in [-3, 3] m", self.crossing_shift, -3.0, 3.0)?;
        in_range("route length (m)", "in [50, 300] m", self.route_length, 50.0, 300.0)?;
        in_range("heading (rad)", "in [-π, π]", self.heading, -std::f64::consts::PI, std::f64::consts::PI)?;
        Ok(())
    }

    fn geometry(&self) -> Geometry {
        let hw = 0.5 * self.path_width;
        let (sw, v) = (self.sidewalk_width, self.verge);
        let s1_back = -(hw + BED_GAP + self.bed_width + self.lawn_width) - v;
        let y_s1 = s1_back - 0.5 * sw;
        let curb_near = s1_back - sw - CURB_WIDTH;
        let bx0 = self.first_leg + hw + self.building_setback;
        let bx1 = bx0 + self.building_length;
        let by0 = s1_back + v;
        let by1 = by0 + self.building_depth;
        let x_walk = bx1 + 0.5 * self.walkway_width;
        let n_back = by1 + v;
        let y_near = n_back + 0.5 * sw;
        let street_near = n_back + sw + CURB_WIDTH;
        let y_far = street_near + self.street_width + CURB_WIDTH + 0.5 * sw;
        let x_cross = x_walk - self.crossing_shift;
        // the legs before the last one along the far sidewalk, end to end
        let legs = self.first_leg
            + (0.0 - y_s1)
            + (x_walk - self.first_leg)
            + (y_near - y_s1)
            + (x_walk - x_cross).abs()
            + (y_far - y_near);
        // behind the building: far enough east that the straight line from the start (y within
        // ±0.3 m of 0) enters the building's west face with 1.5 m to spare
        let hidden = bx0 * (y_far + 0.3) / (by1 - 0.3) + 1.5;
        let x_goal = (x_cross - (self.route_length - legs)).max(bx0 + GOAL_INSET).max(hidden).min(bx1 - GOAL_INSET);
        let min = Point2::new(-14.0, curb_near - self.curb_road_width - CURB_WIDTH - sw - v - 6.0);
        let max = Point2::new(bx1 + self.walkway_width + 14.0, y_far + 0.5 * sw + v + 6.0);
        Geometry {
            hw,
            s1_back,
            y_s1,
            curb_near,
            bx0,
            by0,
            bx1,
            by1,
            x_walk,
            n_back,
            street_near,
            y_far,
            x_cross,
            x_goal,
            min,
            max,
        }
    }

    /// Where the four elements lie in the world these parameters build (it does not depend on
    /// the seed: only the clutter and the looks do).
    pub fn elements(&self) -> PaperRouteElements {
        let g = self.geometry();
        let (hw, xt) = (g.hw, self.first_leg);
        let half_cross = 0.5 * self.crossing_width;
        PaperRouteElements {
            flower_bed: Rect::aabb(0.5, -(hw + BED_GAP + self.bed_width), xt - hw - BED_GAP, -(hw + BED_GAP)),
            curb: Rect::aabb(xt - hw, g.curb_near, g.bx1 + self.walkway_width, g.curb_near + CURB_WIDTH),
            corner: Point2::new(g.bx1, g.by0),
            crossing: Rect::aabb(
                g.x_cross - half_cross,
                g.street_near,
                g.x_cross + half_cross,
                g.street_near + self.street_width,
            ),
            building: Rect::aabb(g.bx0, g.by0, g.bx1, g.by1),
        }
    }

    /// The world.
    pub fn build(&self, seed: u64, config: &WorldConfig) -> Result<World, SimError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9A9E);
        let g = self.geometry();
        let e = self.elements();
        let (h, sw, v, hw, xt) = (self.curb_height, self.sidewalk_width, self.verge, g.hw, self.first_leg);
        let mut l = Layout::new(g.min, g.max, C::Grass, Material::Grass);
        // the campus lawn at curb height: the walks lie flush with it, and the only steps are
        // the curbs and the bed's border, as on the real campus
        l.patch(Rect::aabb(g.min.x, g.min.y, g.max.x, g.max.y), C::Grass, Material::Grass, h);
        let street = |x0: f64, width: f64, y_min: f64, y_max: f64, crossings: Vec<(f64, f64)>| Street {
            x0,
            width,
            curb_h: h,
            sidewalk: sw,
            verge: v,
            y_min,
            y_max,
            crossings,
        };
        // (2) the curb's street runs east, its near (north) side towards the campus: a Street's
        // local x is across it, so turned by -90° local x is world -y and local y is world x
        let curb_street = street(-g.curb_near, self.curb_road_width, g.min.x, g.max.x, Vec::new());
        parts::place(&mut l, &Pose2::new(0.0, 0.0, -FRAC_PI_2), |l| curb_street.add(l));
        // (4) the crossed street runs west, its near (south) side towards the building: turned
        // by +90°, local x is world y and local y is world -x
        let crossed =
            street(g.street_near, self.street_width, -g.max.x, -g.min.x, vec![(-g.x_cross, self.crossing_width)]);
        parts::place(&mut l, &Pose2::new(0.0, 0.0, FRAC_PI_2), |l| crossed.add(l));
        // (1) the start path and its bend down to the sidewalk, over the street's verge; the
        // patches overlap the sidewalks by 5 cm so no raster cell between them is left grass
        let mat = if rng.random_bool(0.5) { Material::Concrete } else { Material::Pavers };
        l.patch(Rect::aabb(g.min.x + 4.0, -hw, xt + hw, hw), C::Sidewalk, mat, h);
        l.patch(Rect::aabb(xt - hw, g.s1_back - 0.05, xt + hw, 0.0), C::Sidewalk, mat, h);
        parts::flower_bed(&mut l, &mut rng, e.flower_bed, h, self.border_height);
        // (3) the walkway along the building's east face, from one street's sidewalk to the other's
        l.patch(
            Rect::aabb(g.bx1, g.s1_back - 0.05, g.x_walk + 0.5 * self.walkway_width, g.n_back + 0.05),
            C::Sidewalk,
            Material::Concrete,
            h,
        );
        parts::building(&mut l, &mut rng, e.building);
        self.furnish(&mut l, &mut rng, &g);
        let start = Pose2::new(0.0, rng.random_range(-0.3..0.3), self.heading);
        let goal = Point2::new(g.x_goal, g.y_far);
        let world = World::from_layout(l, start, goal, ScenarioKind::PaperRoute, seed, config.clone())?;
        require_crossing(&world, C::Building, "paper_route", "the straight line to the goal misses the building")?;
        let bend = Point2::new(xt, g.y_s1);
        if !classes_on_segment(&world, &start.translation(), &bend).contains(&C::FlowerBed) {
            return Err(SimError::Generation {
                scenario: "paper_route",
                reason: "the straight line to the sidewalk misses the flower bed",
            });
        }
        Ok(world)
    }

    /// Trees on the lawns, a bench and lamp posts, bollards at the crossing and two pedestrians,
    /// all off the route's middle so the reference path keeps to it.
    fn furnish(&self, l: &mut Layout, rng: &mut ChaCha8Rng, g: &Geometry) {
        let (h, sw, v, hw, xt) = (self.curb_height, self.sidewalk_width, self.verge, g.hw, self.first_leg);
        let half_cross = 0.5 * self.crossing_width;
        parts::bench(l, Point2::new(rng.random_range(3.0..xt - 4.0), hw + 0.45), 0.0, h);
        parts::pole(l, Point2::new(xt - 1.5, hw + 0.3), h);
        for k in 0..3 {
            let p = Point2::new(-9.0 + 5.0 * k as f64 + rng.random_range(-1.0..1.0), hw + rng.random_range(3.5..8.0));
            parts::tree(l, rng, p, h);
        }
        for k in 0..2 {
            let x = g.bx1 + self.walkway_width + rng.random_range(3.5..8.0);
            let p = Point2::new(x, g.by0 + 4.0 + 7.0 * k as f64 + rng.random_range(-1.0..1.0));
            parts::tree(l, rng, p, h);
        }
        // beyond both streets' far sidewalks
        let south = g.curb_near - self.curb_road_width - CURB_WIDTH - sw - v;
        let north = g.y_far + 0.5 * sw + v;
        for k in 0..5 {
            let x = -4.0 + 11.0 * k as f64;
            let p = Point2::new(x + rng.random_range(-2.0..2.0), south - rng.random_range(2.5..4.5));
            parts::tree(l, rng, p, h);
            let p = Point2::new(x + rng.random_range(-2.0..2.0), north + rng.random_range(2.5..4.5));
            parts::tree(l, rng, p, h);
        }
        // lamp posts on the sidewalks by the curb, clear of the crossing and the goal
        let mut x = xt + hw + 4.0;
        while x < g.x_walk - 2.0 {
            parts::pole(l, Point2::new(x, g.curb_near + CURB_WIDTH + 0.3), h);
            x += 11.0;
        }
        for x in [g.x_cross + half_cross + 2.0, g.x_cross - 14.0, g.x_cross - 26.0] {
            if (x - g.x_goal).abs() > 1.5 {
                parts::pole(l, Point2::new(x, g.street_near + self.street_width + CURB_WIDTH + 0.3), h);
            }
        }
        for s in [-1.0, 1.0] {
            parts::bollard(l, Point2::new(g.x_cross + s * (half_cross + 0.3), g.street_near - CURB_WIDTH - 0.25), h);
        }
        let y_far_s1 = g.curb_near - self.curb_road_width - CURB_WIDTH - 0.5 * sw;
        let p = Point2::new(rng.random_range(12.0..30.0), y_far_s1);
        parts::pedestrian(l, rng, p, h);
        let x = g.x_cross + half_cross + rng.random_range(3.0..6.0);
        parts::pedestrian(l, rng, Point2::new(x, g.y_far), h);
    }
}
