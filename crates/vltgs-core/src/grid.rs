use crate::{CoreError, Point2, Pose2};

/// The ground classes of an outdoor campus, as stored in a [`GridMap`] cell (`as u8`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(u8)]
pub enum SemanticClass {
    /// Not observed, or outside the map.
    Unknown = 0,
    /// Sidewalk or other pavement meant for pedestrians.
    Sidewalk = 1,
    /// Zebra crossing on a road.
    Crosswalk = 2,
    /// Road surface off the crossing.
    Road = 3,
    /// Lawn.
    Grass = 4,
    /// Flower bed, mulch, low plants.
    FlowerBed = 5,
    /// The step between road and sidewalk.
    Curb = 6,
    /// Building footprint.
    Building = 7,
    /// Tree, pole, bench, bollard, pedestrian.
    Obstacle = 8,
}

impl SemanticClass {
    /// Every class, in id order.
    pub const ALL: [SemanticClass; 9] = [
        Self::Unknown,
        Self::Sidewalk,
        Self::Crosswalk,
        Self::Road,
        Self::Grass,
        Self::FlowerBed,
        Self::Curb,
        Self::Building,
        Self::Obstacle,
    ];

    /// The class with this id, if any.
    pub fn from_id(id: u8) -> Option<Self> {
        Self::ALL.get(id as usize).copied()
    }

    /// The cell value.
    pub const fn id(self) -> u8 {
        self as u8
    }

    /// A lower-case name, e.g. `"flower_bed"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Unknown => "unknown",
            Self::Sidewalk => "sidewalk",
            Self::Crosswalk => "crosswalk",
            Self::Road => "road",
            Self::Grass => "grass",
            Self::FlowerBed => "flower_bed",
            Self::Curb => "curb",
            Self::Building => "building",
            Self::Obstacle => "obstacle",
        }
    }
}

/// One entry of a [`ClassTable`].
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClassInfo {
    /// The cell value.
    pub id: u8,
    /// A human-readable name.
    pub name: String,
    /// Whether a robot following human conventions may drive there.
    pub traversable: bool,
}

/// Says what each cell value of a [`GridMap`] means and whether it is traversable. Values not in
/// the table are unknown and never traversable.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClassTable {
    classes: Vec<ClassInfo>,
}

impl ClassTable {
    /// A table from entries; an id may appear once.
    pub fn new(classes: Vec<ClassInfo>) -> Result<Self, CoreError> {
        let mut seen = [false; 256];
        for c in &classes {
            if std::mem::replace(&mut seen[c.id as usize], true) {
                return Err(CoreError::DuplicateClass(c.id));
            }
        }
        Ok(Self { classes })
    }

    fn from_semantic(traversable: &[SemanticClass]) -> Self {
        Self {
            classes: SemanticClass::ALL
                .iter()
                .map(|&c| ClassInfo { id: c.id(), name: c.name().to_owned(), traversable: traversable.contains(&c) })
                .collect(),
        }
    }

    /// The human-convention table the paper evaluates with: only sidewalk/pavement and the zebra
    /// crossing are traversable.
    pub fn semantic() -> Self {
        Self::from_semantic(&[SemanticClass::Sidewalk, SemanticClass::Crosswalk])
    }

    /// What LiDAR geometry alone can tell (MTG's label): every flat surface is traversable,
    /// grass and road included; steps, plants, walls and obstacles are not.
    pub fn geometric() -> Self {
        Self::from_semantic(&[
            SemanticClass::Sidewalk,
            SemanticClass::Crosswalk,
            SemanticClass::Road,
            SemanticClass::Grass,
        ])
    }

    /// The entries.
    pub fn classes(&self) -> &[ClassInfo] {
        &self.classes
    }

    /// The entry for a cell value.
    pub fn get(&self, id: u8) -> Option<&ClassInfo> {
        self.classes.iter().find(|c| c.id == id)
    }

    /// Whether a cell value is traversable (unknown values are not).
    pub fn is_traversable(&self, id: u8) -> bool {
        self.get(id).is_some_and(|c| c.traversable)
    }
}

/// A 2-D raster of class values over the ground.
///
/// Cell `(ix, iy)` covers `[ix·r, (ix+1)·r) × [iy·r, (iy+1)·r)` in the grid's own frame, whose
/// pose in the map's frame is `frame_from_grid` (the lower-left corner of cell (0, 0), as ROS
/// map_server's `origin`). Cells are stored row by row, `iy * width + ix`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GridMap {
    resolution: f64,
    frame_from_grid: Pose2,
    width: usize,
    height: usize,
    cells: Vec<u8>,
    classes: ClassTable,
    // cached inverse, so metre → cell lookups do no trigonometry on the hot path
    grid_from_frame: Pose2,
    // serde implements arrays only up to 32 elements
    #[cfg_attr(feature = "serde", serde(with = "serde_big_array::BigArray"))]
    traversable_lut: [bool; 256],
}

impl GridMap {
    /// A map of `width × height` cells of `resolution` metres, all set to `fill`.
    pub fn filled(
        resolution: f64,
        frame_from_grid: Pose2,
        width: usize,
        height: usize,
        fill: u8,
        classes: ClassTable,
    ) -> Result<Self, CoreError> {
        Self::from_cells(resolution, frame_from_grid, width, height, vec![fill; width * height], classes)
    }

    /// A map from a row-major cell buffer (`iy * width + ix`).
    pub fn from_cells(
        resolution: f64,
        frame_from_grid: Pose2,
        width: usize,
        height: usize,
        cells: Vec<u8>,
        classes: ClassTable,
    ) -> Result<Self, CoreError> {
        if !resolution.is_finite() {
            return Err(CoreError::NonFinite { what: "grid resolution", value: resolution });
        }
        if resolution <= 0.0 {
            return Err(CoreError::OutOfRange { what: "grid resolution", expected: "> 0 m/cell", value: resolution });
        }
        for (what, v) in [
            ("grid origin x", frame_from_grid.x),
            ("grid origin y", frame_from_grid.y),
            ("grid origin theta", frame_from_grid.theta),
        ] {
            if !v.is_finite() {
                return Err(CoreError::NonFinite { what, value: v });
            }
        }
        let expected = width.checked_mul(height).ok_or(CoreError::OutOfRange {
            what: "grid cell count",
            expected: "width * height to fit in memory",
            value: f64::INFINITY,
        })?;
        if cells.len() != expected {
            return Err(CoreError::GridSize { width, height, expected, got: cells.len() });
        }
        let mut traversable_lut = [false; 256];
        for c in classes.classes() {
            traversable_lut[c.id as usize] = c.traversable;
        }
        Ok(Self {
            resolution,
            grid_from_frame: frame_from_grid.inverse(),
            frame_from_grid,
            width,
            height,
            cells,
            classes,
            traversable_lut,
        })
    }

    /// Cell size, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The pose of the grid's lower-left corner in the map's frame.
    pub fn frame_from_grid(&self) -> Pose2 {
        self.frame_from_grid
    }

    /// Cells per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The class table.
    pub fn classes(&self) -> &ClassTable {
        &self.classes
    }

    /// The same cells under another class table (e.g. [`ClassTable::geometric`]).
    pub fn with_classes(&self, classes: ClassTable) -> GridMap {
        let mut m = self.clone();
        m.traversable_lut = [false; 256];
        for c in classes.classes() {
            m.traversable_lut[c.id as usize] = c.traversable;
        }
        m.classes = classes;
        m
    }

    /// The row-major cell buffer.
    pub fn cells(&self) -> &[u8] {
        &self.cells
    }

    /// The row-major cell buffer, for writing.
    pub fn cells_mut(&mut self) -> &mut [u8] {
        &mut self.cells
    }

    /// The cell holding a point given in the map's frame, metres; `None` outside the map.
    pub fn cell_of(&self, p: &Point2) -> Option<(usize, usize)> {
        let g = self.grid_from_frame.transform_point(p);
        let fx = (g.x / self.resolution).floor();
        let fy = (g.y / self.resolution).floor();
        if fx < 0.0 || fy < 0.0 || fx >= self.width as f64 || fy >= self.height as f64 {
            return None;
        }
        Some((fx as usize, fy as usize))
    }

    /// The centre of a cell in the map's frame, metres.
    pub fn cell_center(&self, ix: usize, iy: usize) -> Point2 {
        let g = Point2::new((ix as f64 + 0.5) * self.resolution, (iy as f64 + 0.5) * self.resolution);
        self.frame_from_grid.transform_point(&g)
    }

    /// The class value of a cell; `None` outside the map.
    pub fn get(&self, ix: usize, iy: usize) -> Option<u8> {
        (ix < self.width && iy < self.height).then(|| self.cells[iy * self.width + ix])
    }

    /// Sets the class value of a cell; returns false (and changes nothing) outside the map.
    pub fn set(&mut self, ix: usize, iy: usize, class: u8) -> bool {
        if ix < self.width && iy < self.height {
            self.cells[iy * self.width + ix] = class;
            true
        } else {
            false
        }
    }

    /// The class value under a point (map frame, metres); `None` outside the map (= unknown).
    pub fn class_at(&self, p: &Point2) -> Option<u8> {
        self.cell_of(p).and_then(|(ix, iy)| self.get(ix, iy))
    }

    /// Whether the ground under a point is traversable; outside the map is unknown, so no.
    pub fn is_traversable(&self, p: &Point2) -> bool {
        self.class_at(p).is_some_and(|c| self.traversable_lut[c as usize])
    }

    /// Whether a cell is traversable; outside the map, no.
    pub fn is_cell_traversable(&self, ix: usize, iy: usize) -> bool {
        self.get(ix, iy).is_some_and(|c| self.traversable_lut[c as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn map() -> GridMap {
        GridMap::filled(0.1, Pose2::new(-5.0, -5.0, 0.0), 100, 100, SemanticClass::Grass.id(), ClassTable::semantic())
            .unwrap()
    }

    #[test]
    fn metres_to_cells_and_back() {
        let m = map();
        assert_eq!(m.cell_of(&Point2::new(-5.0, -5.0)), Some((0, 0)));
        assert_eq!(m.cell_of(&Point2::new(0.05, 0.0)), Some((50, 50)));
        assert_eq!(m.cell_of(&Point2::new(5.0, 0.0)), None);
        assert_eq!(m.cell_of(&Point2::new(-5.01, 0.0)), None);
        let c = m.cell_center(50, 50);
        assert!((c - Point2::new(0.05, 0.05)).norm() < 1e-12);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn a_map_survives_serde() {
        let m = map();
        let back: GridMap = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn traversability_by_table_and_unknown_outside() {
        let mut m = map();
        assert!(!m.is_traversable(&Point2::new(0.0, 0.0)));
        assert!(m.set(50, 50, SemanticClass::Sidewalk.id()));
        assert!(m.is_traversable(&Point2::new(0.01, 0.01)));
        assert!(!m.is_traversable(&Point2::new(100.0, 0.0)));
        assert!(m.with_classes(ClassTable::geometric()).is_traversable(&Point2::new(-3.0, 0.0)));
        assert!(!m.set(100, 0, 1));
    }

    #[test]
    fn rejects_bad_parameters() {
        let t = ClassTable::semantic();
        assert!(matches!(GridMap::filled(0.0, Pose2::IDENTITY, 1, 1, 0, t.clone()), Err(CoreError::OutOfRange { .. })));
        assert!(matches!(
            GridMap::filled(f64::NAN, Pose2::IDENTITY, 1, 1, 0, t.clone()),
            Err(CoreError::NonFinite { .. })
        ));
        assert!(matches!(
            GridMap::from_cells(0.1, Pose2::IDENTITY, 2, 2, vec![0; 3], t),
            Err(CoreError::GridSize { .. })
        ));
        let dup = vec![
            ClassInfo { id: 1, name: "a".into(), traversable: true },
            ClassInfo { id: 1, name: "b".into(), traversable: false },
        ];
        assert_eq!(ClassTable::new(dup), Err(CoreError::DuplicateClass(1)));
    }

    #[test]
    fn rotated_grid() {
        // A grid turned by 90°: its x axis points along the frame's +y.
        let m =
            GridMap::filled(1.0, Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), 4, 2, 1, ClassTable::semantic())
                .unwrap();
        assert_eq!(m.cell_of(&Point2::new(-0.5, 3.5)), Some((3, 0)));
        assert_eq!(m.cell_of(&Point2::new(0.5, 0.5)), None);
    }

    proptest! {
        #[test]
        fn cell_center_maps_back_to_its_cell(ix in 0usize..100, iy in 0usize..100, th in -3.0..3.0f64) {
            let m = GridMap::filled(0.25, Pose2::new(1.0, -2.0, th), 100, 100, 0, ClassTable::semantic()).unwrap();
            prop_assert_eq!(m.cell_of(&m.cell_center(ix, iy)), Some((ix, iy)));
        }
    }
}
