//! Ground-truth traversability maps in the robot frame.

use crate::error::{SimError, positive};
use crate::world::World;
use vltgs_core::{ClassTable, GridMap, Point2, Pose2, SemanticClass};

/// Extent and cell size of the robot-frame maps (REP-103: x forward, y left), metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSpec {
    /// Cell size, metres.
    pub resolution: f64,
    /// Rearmost x covered, metres (negative = behind the robot).
    pub x_min: f64,
    /// Farthest x covered, metres.
    pub x_max: f64,
    /// Rightmost y covered, metres (negative = right).
    pub y_min: f64,
    /// Leftmost y covered, metres.
    pub y_max: f64,
}

impl Default for MapSpec {
    /// 0.1 m cells, 10 m behind to 30 m ahead and 20 m to each side (400 x 400 cells).
    fn default() -> Self {
        MapSpec { resolution: 0.1, x_min: -10.0, x_max: 30.0, y_min: -20.0, y_max: 20.0 }
    }
}

impl MapSpec {
    /// Checks the numbers; gives the size in cells.
    pub fn cells(&self) -> Result<(usize, usize), SimError> {
        positive("map resolution (m)", self.resolution)?;
        let w = positive("map x extent (m)", self.x_max - self.x_min)?;
        let h = positive("map y extent (m)", self.y_max - self.y_min)?;
        let (nx, ny) = ((w / self.resolution).round(), (h / self.resolution).round());
        if nx * ny > 16.0e6 {
            return Err(SimError::InvalidParameter {
                what: "map cell count",
                expected: "at most 16 million",
                value: nx * ny,
            });
        }
        Ok((nx.max(1.0) as usize, ny.max(1.0) as usize))
    }
}

/// Classes a geometric (LiDAR-only) label gives to cells whose geometry is flat but whose
/// semantic class is not traversable on geometry: a curb's flat top reads as pavement, flat soil
/// in a flower bed as lawn.
fn geometric_free_class(semantic: u8) -> u8 {
    match SemanticClass::from_id(semantic) {
        Some(SemanticClass::Curb) => SemanticClass::Sidewalk.id(),
        Some(SemanticClass::FlowerBed) => SemanticClass::Grass.id(),
        _ => semantic,
    }
}

impl World {
    /// The semantic traversability map around a robot at `world_from_robot`, in the robot frame,
    /// with [`ClassTable::semantic`] (only sidewalk/pavement and crosswalk are traversable).
    /// Cells outside the simulated area are `Unknown`. A cell takes the class at its centre,
    /// except that an obstacle or building anywhere in its four quarter-cells wins.
    pub fn semantic_map(&self, world_from_robot: &Pose2, spec: &MapSpec) -> Result<GridMap, SimError> {
        self.robot_map(world_from_robot, spec, false)
    }

    /// The geometric traversability map (what LiDAR geometry alone can tell, MTG's label), with
    /// [`ClassTable::geometric`]. A cell is blocked when any of its four quarter-cells holds an
    /// object or a height step above [`crate::STEP_THRESHOLD`]; blocked cells are `Obstacle`
    /// (objects), their own class when that is already non-traversable (curb, flower bed), else
    /// `Curb` (a step). Free cells keep their semantic class, with a curb's flat top as
    /// `Sidewalk` and flat flower-bed soil as `Grass`.
    pub fn geometric_map(&self, world_from_robot: &Pose2, spec: &MapSpec) -> Result<GridMap, SimError> {
        self.robot_map(world_from_robot, spec, true)
    }

    fn robot_map(&self, world_from_robot: &Pose2, spec: &MapSpec, geometric: bool) -> Result<GridMap, SimError> {
        let (w, h) = spec.cells()?;
        let r = &self.raster;
        let table = if geometric { ClassTable::geometric() } else { ClassTable::semantic() };
        let q = 0.25 * spec.resolution;
        let mut cells = vec![SemanticClass::Unknown.id(); w * h];
        let inside = |p: &Point2| r.index(p);
        for iy in 0..h {
            for ix in 0..w {
                let cx = spec.x_min + (ix as f64 + 0.5) * spec.resolution;
                let cy = spec.y_min + (iy as f64 + 0.5) * spec.resolution;
                let centre = world_from_robot.transform_point(&Point2::new(cx, cy));
                let Some(ci) = inside(&centre) else { continue };
                let semantic = r.class[ci];
                let mut object = false;
                let mut blocked = false;
                for (dx, dy) in [(-q, -q), (q, -q), (-q, q), (q, q)] {
                    if let Some(i) = inside(&world_from_robot.transform_point(&Point2::new(cx + dx, cy + dy))) {
                        object |= r.object[i];
                        blocked |= r.geo_blocked[i];
                    }
                }
                let id = if !geometric {
                    if object && !r.object[ci] { SemanticClass::Obstacle.id() } else { semantic }
                } else if object {
                    if r.object[ci] { semantic } else { SemanticClass::Obstacle.id() }
                } else if blocked {
                    if table.is_traversable(semantic) { SemanticClass::Curb.id() } else { semantic }
                } else {
                    geometric_free_class(semantic)
                };
                cells[iy * w + ix] = id;
            }
        }
        Ok(GridMap::from_cells(spec.resolution, Pose2::new(spec.x_min, spec.y_min, 0.0), w, h, cells, table)?)
    }
}
