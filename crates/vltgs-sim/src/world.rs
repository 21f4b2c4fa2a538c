//! [`World`]: a layout turned into a ground raster, a ray-castable scene and the sunlight on it,
//! with a start pose and a goal. It holds data only: the sensors that measure it
//! ([`crate::Vlp16::scan`], [`crate::Camera::render`]) take a `&World`, and [`crate::SimFrame`]
//! puts their measurements and the ground truth together.

use crate::config::WorldConfig;
use crate::error::{SimError, in_range, positive};
use crate::layout::Layout;
use crate::raster::Raster;
use crate::reference::PlanGrid;
use crate::scene::Scene;
use crate::shadow::ShadowMap;
use vltgs_core::{ClassTable, GeoFix, LocalTangentPlane, Point2, Pose2, SemanticClass};

/// The scenario a world was generated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScenarioKind {
    /// A paved path beside a flower bed; the straight line to the goal cuts through the bed.
    FlowerBed,
    /// A sidewalk beside a road behind a curb; the straight line crosses the curb.
    Curb,
    /// The goal is across a street; the straight line leaves the zebra crossing.
    Crosswalk,
    /// The goal is behind a building; the straight line hits the building.
    Corner,
    /// A campus mixing all elements (training data).
    Campus,
    /// The paper's real-robot route (its Fig. 1): ~100 m round a building past a flower bed, a
    /// curb, the building's corner and a zebra crossing ([`crate::PaperRouteParams`]).
    PaperRoute,
    /// A world built from a hand-made [`Layout`].
    Custom,
}

impl ScenarioKind {
    /// The four benchmark scenarios of the paper, in its order.
    pub const BENCHMARK: [ScenarioKind; 4] =
        [ScenarioKind::FlowerBed, ScenarioKind::Curb, ScenarioKind::Crosswalk, ScenarioKind::Corner];

    /// Every scenario with a generator (all but [`ScenarioKind::Custom`]).
    pub const NAMED: [ScenarioKind; 6] = [
        ScenarioKind::FlowerBed,
        ScenarioKind::Curb,
        ScenarioKind::Crosswalk,
        ScenarioKind::Corner,
        ScenarioKind::Campus,
        ScenarioKind::PaperRoute,
    ];

    /// A lower-case name, e.g. `"flower_bed"`.
    pub const fn name(self) -> &'static str {
        match self {
            ScenarioKind::FlowerBed => "flower_bed",
            ScenarioKind::Curb => "curb",
            ScenarioKind::Crosswalk => "crosswalk",
            ScenarioKind::Corner => "corner",
            ScenarioKind::Campus => "campus",
            ScenarioKind::PaperRoute => "paper_route",
            ScenarioKind::Custom => "custom",
        }
    }
}

/// The one spelling table of scenario names: [`ScenarioKind::name`], case-insensitive, with `-`,
/// ` ` or nothing for the underscore (`flower_bed`, `Flower-Bed`, `flowerbed`). `custom` is not a
/// name: a custom world needs its layout.
///
/// ```
/// use vltgs_sim::ScenarioKind;
/// assert_eq!("flower-bed".parse::<ScenarioKind>().unwrap(), ScenarioKind::FlowerBed);
/// assert!("meadow".parse::<ScenarioKind>().is_err());
/// ```
impl std::str::FromStr for ScenarioKind {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, SimError> {
        let key = s.trim().to_ascii_lowercase().replace(['-', ' '], "_");
        ScenarioKind::NAMED
            .into_iter()
            .find(|k| k.name() == key || k.name().replace('_', "") == key)
            .ok_or_else(|| SimError::UnknownScenario { name: s.to_owned() })
    }
}

/// A simulated world: ground truth, geometry, a start pose and a goal.
#[derive(Debug, Clone)]
pub struct World {
    pub(crate) kind: ScenarioKind,
    pub(crate) seed: u64,
    pub(crate) layout: Layout,
    pub(crate) raster: Raster,
    pub(crate) scene: Scene,
    pub(crate) plan: PlanGrid,
    pub(crate) config: WorldConfig,
    pub(crate) start: Pose2,
    pub(crate) goal: Point2,
    pub(crate) ltp: LocalTangentPlane,
    /// Unit vector towards the sun, world frame.
    pub(crate) sun: [f32; 3],
    /// Which ground is in the sun.
    pub(crate) shadow: ShadowMap,
}

impl World {
    /// Builds a world from a layout. `start` is the robot's initial pose (`world_from_robot`),
    /// `goal` a world point; both must lie on semantically traversable ground.
    pub fn from_layout(
        layout: Layout,
        start: Pose2,
        goal: Point2,
        kind: ScenarioKind,
        seed: u64,
        config: WorldConfig,
    ) -> Result<World, SimError> {
        config.validate()?;
        validate_layout(&layout)?;
        let raster = Raster::paint(&layout, config.resolution, seed as u32);
        let scene = Scene::build(&layout);
        let plan = PlanGrid::build(&raster, config.plan_resolution);
        let ltp = LocalTangentPlane::new(config.geo_origin);
        // sun: azimuth and elevation vary with the seed (mid-morning to mid-afternoon)
        let az = crate::texture::grain(seed as f64, 1.0, 1.0, 3) as f64 * std::f64::consts::TAU;
        let el = (35.0 + 25.0 * crate::texture::grain(seed as f64, 2.0, 1.0, 5) as f64).to_radians();
        let sun = [(el.cos() * az.cos()) as f32, (el.cos() * az.sin()) as f32, el.sin() as f32];
        let shadow = ShadowMap::build(&scene, &raster, sun);
        let mut w = World { kind, seed, layout, raster, scene, plan, config, start, goal, ltp, sun, shadow };
        w.check_point("start", &start.translation())?;
        w.set_goal(goal)?;
        Ok(w)
    }

    fn check_point(&self, what: &'static str, p: &Point2) -> Result<(), SimError> {
        for v in [p.x, p.y] {
            if !v.is_finite() {
                return Err(SimError::InvalidParameter { what, expected: "finite coordinates", value: v });
            }
        }
        let class = self.class_at(p);
        if ClassTable::semantic().is_traversable(class.id())
            && !self.raster.index(p).is_some_and(|i| self.raster.object[i])
        {
            Ok(())
        } else {
            Err(SimError::NotTraversable { what, x: p.x, y: p.y, class: class.name() })
        }
    }

    /// Moves the goal (world frame, metres); it must lie on traversable ground.
    pub fn set_goal(&mut self, goal: Point2) -> Result<(), SimError> {
        self.check_point("goal", &goal)?;
        self.goal = goal;
        Ok(())
    }

    /// The scenario this world stands for.
    pub fn scenario(&self) -> ScenarioKind {
        self.kind
    }

    /// The seed it was generated from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The plan it was built from.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Its settings (the sensors it is sensed with included: [`crate::SimFrame`] uses them).
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The robot's initial pose, `world_from_robot`.
    pub fn start_pose(&self) -> Pose2 {
        self.start
    }

    /// The goal, world frame, metres.
    pub fn goal(&self) -> Point2 {
        self.goal
    }

    /// The goal as a GNSS fix.
    pub fn goal_fix(&self) -> GeoFix {
        self.fix_of(&self.goal)
    }

    /// The GNSS fix of a world point (the world frame is ENU around `config().geo_origin`).
    pub fn fix_of(&self, p: &Point2) -> GeoFix {
        self.ltp.to_fix(&vltgs_core::EnuPoint { east: p.x, north: p.y })
    }

    /// The local tangent plane whose east-north axes are the world's x-y axes.
    pub fn tangent_plane(&self) -> &LocalTangentPlane {
        &self.ltp
    }

    /// The semantic class of the ground at a world point (outside the area: the background).
    pub fn class_at(&self, p: &Point2) -> SemanticClass {
        SemanticClass::from_id(self.raster.class_at(p)).unwrap_or(SemanticClass::Unknown)
    }

    /// Height of the ground surface (objects included) at a world point, metres; 0 outside.
    pub fn height_at(&self, p: &Point2) -> f64 {
        self.raster.index(p).map_or(0.0, |i| self.raster.height[i] as f64)
    }

    /// Whether the ground at a world point is traversable by human convention (sidewalk,
    /// pavement, crosswalk, and no object on it).
    pub fn is_traversable(&self, p: &Point2) -> bool {
        self.check_point("point", p).is_ok()
    }

    /// Whether LiDAR geometry alone would call the ground at a world point traversable (no step
    /// above [`crate::STEP_THRESHOLD`], no object).
    pub fn is_geometrically_traversable(&self, p: &Point2) -> bool {
        self.raster.index(p).is_none_or(|i| !self.raster.geo_blocked[i])
    }

    /// Height of the ground the robot stands on at a world point, metres: the raster's height
    /// where no object is, else 0 (a robot inside an object is a collision, not a climb).
    pub(crate) fn robot_ground_height(&self, p: &Point2) -> f64 {
        match self.raster.index(p) {
            Some(i) if !self.raster.object[i] => self.raster.height[i] as f64,
            _ => 0.0,
        }
    }

    /// Number of parry primitives in the scene.
    pub fn primitive_count(&self) -> usize {
        self.scene.len()
    }
}

fn validate_layout(layout: &Layout) -> Result<(), SimError> {
    let size = layout.max - layout.min;
    positive("layout width (m)", size.x)?;
    positive("layout height (m)", size.y)?;
    in_range("layout extent (m)", "at most 400 m per side", size.x.max(size.y), 0.0, 400.0)?;
    for p in &layout.patches {
        positive("patch half length (m)", p.rect.half_length)?;
        positive("patch half width (m)", p.rect.half_width)?;
        in_range("patch top height (m)", "in [-0.25, 2] m", p.top, -0.25, 2.0)?;
        in_range("patch slope (m/m)", "in [-0.3, 0.3]", p.slope, -0.3, 0.3)?;
    }
    for b in &layout.buildings {
        positive("building half length (m)", b.rect.half_length)?;
        positive("building half width (m)", b.rect.half_width)?;
        positive("building height (m)", b.height)?;
    }
    for o in &layout.obstacles {
        positive("obstacle radius (m)", o.radius)?;
        positive("obstacle height (m)", o.height)?;
        for v in [o.position.x, o.position.y, o.base_z, o.yaw] {
            if !v.is_finite() {
                return Err(SimError::InvalidParameter { what: "obstacle pose", expected: "finite", value: v });
            }
        }
    }
    Ok(())
}
