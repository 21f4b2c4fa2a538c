//! The obstacle grid of one control cycle: obstacle points binned in the robot frame, and a
//! Euclidean distance field over them, built once and then queried by every rollout.

use vltgs_core::{DistanceTransform, Point2};

use crate::{DwaConfig, DwaError};

/// Obstacle points of the current cycle in the robot frame (REP-103, metres), on a square grid
/// centred on the robot, with the distance from every cell to the nearest occupied cell.
///
/// Points outside the grid are dropped: the grid is sized (see [`ObstacleField::for_config`]) so
/// that they cannot come within the clearance influence of the footprint during a rollout.
/// Buffers are kept between rebuilds, so a field reused every cycle does not allocate.
#[derive(Debug, Clone)]
pub struct ObstacleField {
    resolution: f64,
    inv_resolution: f64,
    /// Cells per side.
    side: usize,
    /// Coordinate of the grid's low corner on both axes, metres.
    origin: f64,
    /// Distance from each cell centre to the nearest occupied cell centre, metres (∞ if none).
    distance: Vec<f32>,
    /// Points of cell `c` are `points[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<u32>,
    points: Vec<Point2>,
    /// Per cell: centre and half diagonal of the bounding box of its points (x, y, radius).
    cell_disc: Vec<[f64; 3]>,
    /// The same per block of `BLOCK` x `BLOCK` cells (radius < 0 for an empty block).
    block_disc: Vec<[f64; 3]>,
    blocks_per_side: usize,
    stats: FieldStats,
    scratch: Scratch,
}

/// What happened to the points of the last rebuild.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FieldStats {
    /// Points given.
    pub input: usize,
    /// Points kept as obstacles.
    pub kept: usize,
    /// Points that are not obstacles by height: ground returns, overhangs and raised ground.
    pub outside_height_band: usize,
    /// Ground returns kept anyway as the higher edge of a step ([`crate::StepFilter`]); not
    /// in `outside_height_band`, in `kept` unless outside the grid or under the robot.
    pub step_edges: usize,
    /// Returns in the height band read as raised ground ([`crate::StepFilter::max_rise`]: a
    /// sidewalk seen from the road); in `outside_height_band`.
    pub raised_ground: usize,
    /// Points inside the footprint at the current pose (the robot's own body).
    pub self_returns: usize,
    /// Points outside the grid (too far to matter this cycle).
    pub out_of_grid: usize,
    /// Points with a NaN or infinite coordinate.
    pub non_finite: usize,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    cell_of: Vec<u32>,
    fill: Vec<u32>,
    block_boxes: Vec<[f64; 4]>,
    staged: Vec<Point2>,
    samples: Vec<crate::step::Sample>,
    is_step: Vec<bool>,
    dt: DistanceTransform,
}

impl ObstacleField {
    /// An empty field covering `[-half_extent, half_extent]²` metres around the robot with
    /// square cells of `resolution` metres.
    pub fn new(half_extent: f64, resolution: f64) -> Result<Self, DwaError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(DwaError::InvalidConfig {
                field: "grid_resolution",
                expected: "finite and > 0",
                value: resolution,
            });
        }
        if !(half_extent.is_finite() && half_extent > 0.0) || half_extent / resolution > 2048.0 {
            return Err(DwaError::InvalidConfig {
                field: "grid half extent",
                expected: "finite, > 0 and at most 2048 cells",
                value: half_extent,
            });
        }
        let side = (2.0 * half_extent / resolution).ceil() as usize;
        let origin = -(side as f64) * resolution / 2.0;
        let cells = side * side;
        Ok(Self {
            resolution,
            inv_resolution: 1.0 / resolution,
            side,
            origin,
            distance: vec![f32::INFINITY; cells],
            cell_start: vec![0; cells + 1],
            points: Vec::new(),
            cell_disc: vec![[0.0; 3]; cells],
            block_disc: vec![[0.0, 0.0, -1.0]; side.div_ceil(BLOCK) * side.div_ceil(BLOCK)],
            blocks_per_side: side.div_ceil(BLOCK),
            stats: FieldStats::default(),
            scratch: Scratch::default(),
        })
    }

    /// A field just large enough for `config`: reach of the fastest rollout, plus the
    /// footprint's circumradius, plus the clearance influence.
    pub fn for_config(config: &DwaConfig) -> Result<Self, DwaError> {
        config.validate()?;
        Self::new(config.grid_half_extent(), config.grid_resolution)
    }

    /// Cell size, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Half the side of the covered square, metres.
    pub fn half_extent(&self) -> f64 {
        -self.origin
    }

    /// Largest error of [`ObstacleField::distance_at`], metres: half a cell diagonal for the
    /// query point plus half a cell diagonal for the obstacle point.
    pub fn error_bound(&self) -> f64 {
        self.resolution * std::f64::consts::SQRT_2
    }

    /// The obstacle points kept by the last rebuild, robot frame, metres (grouped by cell).
    pub fn points(&self) -> &[Point2] {
        &self.points
    }

    /// Counts from the last rebuild.
    pub fn stats(&self) -> FieldStats {
        self.stats
    }

    /// Rebuilds from obstacle points already in the robot frame (metres). Non-finite points are
    /// counted and skipped.
    pub fn rebuild_from_points(&mut self, points: &[Point2]) {
        self.rebuild_staged(|staged| {
            let mut stats = FieldStats { input: points.len(), ..FieldStats::default() };
            for p in points {
                if p.x.is_finite() && p.y.is_finite() {
                    staged.push(*p);
                } else {
                    stats.non_finite += 1;
                }
            }
            stats
        });
    }

    /// Rebuilds from the points `stage` pushes (robot frame, metres; the vector comes empty),
    /// with the counts it returns (`kept` and `out_of_grid` are filled in here). How a LiDAR
    /// scan is staged lives in `lidar.rs`, so that this module knows nothing of footprints.
    /// Takes the LiDAR scratch buffers (given back with [`Self::put_lidar_scratch`]) so that
    /// a rebuild from a cloud allocates nothing once warm.
    pub(crate) fn take_lidar_scratch(&mut self) -> (Vec<crate::step::Sample>, Vec<bool>) {
        (std::mem::take(&mut self.scratch.samples), std::mem::take(&mut self.scratch.is_step))
    }

    pub(crate) fn put_lidar_scratch(&mut self, samples: Vec<crate::step::Sample>, is_step: Vec<bool>) {
        self.scratch.samples = samples;
        self.scratch.is_step = is_step;
    }

    pub(crate) fn rebuild_staged(&mut self, stage: impl FnOnce(&mut Vec<Point2>) -> FieldStats) {
        let mut staged = std::mem::take(&mut self.scratch.staged);
        staged.clear();
        let stats = stage(&mut staged);
        self.scratch.staged = staged;
        self.finish(stats);
    }

    #[inline]
    fn cell_index(&self, x: f64, y: f64) -> Option<usize> {
        let fx = (x - self.origin) * self.inv_resolution;
        let fy = (y - self.origin) * self.inv_resolution;
        let side = self.side as f64;
        // Truncation is floor here: both are checked non-negative (NaN fails the test too).
        if fx >= 0.0 && fy >= 0.0 && fx < side && fy < side {
            Some(fy as usize * self.side + fx as usize)
        } else {
            None
        }
    }

    /// Bins the staged points (counting sort into `cell_start`/`points`) and runs the distance
    /// transform.
    fn finish(&mut self, mut stats: FieldStats) {
        let cells = self.side * self.side;
        let mut staged = std::mem::take(&mut self.scratch.staged);
        let mut cell_of = std::mem::take(&mut self.scratch.cell_of);
        cell_of.clear();
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        let mut kept = 0;
        for i in 0..staged.len() {
            let p = staged[i];
            match self.cell_index(p.x, p.y) {
                Some(c) => {
                    self.cell_start[c + 1] += 1;
                    cell_of.push(c as u32);
                    staged[kept] = p;
                    kept += 1;
                }
                None => stats.out_of_grid += 1,
            }
        }
        staged.truncate(kept);
        stats.kept = kept;
        // Prefix sum through a register: `cell_start[c + 1] += cell_start[c]` waits on the
        // store of the previous iteration and was the slowest loop of the build.
        let mut acc = 0u32;
        for c in 0..cells {
            acc += self.cell_start[c + 1];
            self.cell_start[c + 1] = acc;
        }
        self.points.clear();
        self.points.resize(kept, Point2::origin());
        // Scatter: `fill` tracks the next free slot of each cell; afterwards cell_start is intact
        // because we count up from a copy.
        let mut fill = std::mem::take(&mut self.scratch.fill);
        fill.clear();
        fill.extend_from_slice(&self.cell_start[..cells]);
        for (p, &c) in staged.iter().zip(&cell_of) {
            let slot = &mut fill[c as usize];
            self.points[*slot as usize] = *p;
            *slot += 1;
        }
        self.scratch.fill = fill;
        // Bounding boxes of the points of each occupied cell and block.
        let nb = self.blocks_per_side;
        let empty = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        let mut blocks = std::mem::take(&mut self.scratch.block_boxes);
        blocks.clear();
        blocks.resize(nb * nb, empty);
        let grow = |b: &mut [f64; 4], x0: f64, x1: f64, y0: f64, y1: f64| {
            *b = [b[0].min(x0), b[1].max(x1), b[2].min(y0), b[3].max(y1)]
        };
        let disc = |b: &[f64; 4]| {
            [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * ((b[1] - b[0]).powi(2) + (b[3] - b[2]).powi(2)).sqrt()]
        };
        let mut c = 0;
        while c < cells {
            let (a, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            if a == e {
                c += 1;
                continue;
            }
            let mut b = empty;
            for p in &self.points[a..e] {
                grow(&mut b, p.x, p.x, p.y, p.y);
            }
            self.cell_disc[c] = disc(&b);
            grow(&mut blocks[(c / self.side / BLOCK) * nb + (c % self.side) / BLOCK], b[0], b[1], b[2], b[3]);
            c += 1;
        }
        for (d, b) in self.block_disc.iter_mut().zip(&blocks) {
            *d = if b[0] <= b[1] { disc(b) } else { [0.0, 0.0, -1.0] };
        }
        self.scratch.block_boxes = blocks;
        self.scratch.staged = staged;
        self.scratch.cell_of = cell_of;
        self.stats = stats;
        self.distance_transform();
    }

    /// Exact Euclidean distance transform of the occupied cells (the workspace's one transform,
    /// [`vltgs_core::DistanceTransform`], with its scratch kept between rebuilds).
    fn distance_transform(&mut self) {
        let n = self.side;
        let starts = &self.cell_start;
        let sq = self.scratch.dt.squared(n, n, |c| starts[c + 1] > starts[c]);
        for (d, s) in self.distance.iter_mut().zip(sq) {
            *d = (s.sqrt() * self.resolution) as f32;
        }
    }

    /// Distance from `(x, y)` (robot frame, metres) to the nearest obstacle point, metres,
    /// within [`ObstacleField::error_bound`]; infinite when the grid holds no point, and for a
    /// query outside the grid (nothing there can matter this cycle).
    #[inline]
    pub fn distance_at(&self, x: f64, y: f64) -> f64 {
        match self.cell_index(x, y) {
            Some(c) => self.distance[c] as f64,
            None => f64::INFINITY,
        }
    }

    /// [`ObstacleField::distance_at`] interpolated bilinearly between the four nearest cell
    /// centres: continuous, so its finite differences point away from obstacles (what a
    /// gradient step needs; the cell lookup is flat within a cell). Infinite where any of the
    /// four is (no obstacle in the grid, or at its edge).
    pub fn interpolated_distance_at(&self, x: f64, y: f64) -> f64 {
        let fx = (x - self.origin) * self.inv_resolution - 0.5;
        let fy = (y - self.origin) * self.inv_resolution - 0.5;
        let last = self.side as f64 - 1.0;
        if self.side < 2 || !(fx >= 0.0 && fy >= 0.0 && fx <= last && fy <= last) {
            return self.distance_at(x, y);
        }
        let (ix, iy) = ((fx as usize).min(self.side - 2), (fy as usize).min(self.side - 2));
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let d = |cx: usize, cy: usize| self.distance[cy * self.side + cx] as f64;
        let (d00, d10, d01, d11) = (d(ix, iy), d(ix + 1, iy), d(ix, iy + 1), d(ix + 1, iy + 1));
        if !(d00 + d10 + d01 + d11).is_finite() {
            return f64::INFINITY;
        }
        (d00 * (1.0 - tx) + d10 * tx) * (1.0 - ty) + (d01 * (1.0 - tx) + d11 * tx) * ty
    }

    /// Visits the occupied cells that overlap `[x0, x1] x [y0, y1]` (metres), blocks of cells
    /// first: `disc` gets the centre and radius (metres) of a disc holding the points of a block
    /// or cell and says what to do with them ([`CellVisit::Points`] on a block descends into
    /// its cells, on a cell calls `point` on each point until it returns `false`).
    pub(crate) fn visit_box(
        &self,
        x0: f64,
        x1: f64,
        y0: f64,
        y1: f64,
        mut disc: impl FnMut(f64, f64, f64) -> CellVisit,
        mut point: impl FnMut(Point2) -> bool,
    ) {
        let last = self.side as isize - 1;
        let to_cell = |v: f64| (((v - self.origin) * self.inv_resolution).floor() as isize).clamp(-1, last + 1);
        let (cx0, cx1) = (to_cell(x0).max(0) as usize, to_cell(x1).min(last));
        let (cy0, cy1) = (to_cell(y0).max(0) as usize, to_cell(y1).min(last));
        if cx1 < cx0 as isize || cy1 < cy0 as isize {
            return;
        }
        let (cx1, cy1) = (cx1 as usize, cy1 as usize);
        for by in cy0 / BLOCK..=cy1 / BLOCK {
            for bx in cx0 / BLOCK..=cx1 / BLOCK {
                let [dx, dy, r] = self.block_disc[by * self.blocks_per_side + bx];
                if r < 0.0 {
                    continue;
                }
                match disc(dx, dy, r) {
                    CellVisit::Skip => continue,
                    CellVisit::Stop => return,
                    CellVisit::Points => {}
                }
                for cy in (by * BLOCK).max(cy0)..=(by * BLOCK + BLOCK - 1).min(cy1) {
                    for cx in (bx * BLOCK).max(cx0)..=(bx * BLOCK + BLOCK - 1).min(cx1) {
                        let c = cy * self.side + cx;
                        let (a, b) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                        if a == b {
                            continue;
                        }
                        let [dx, dy, r] = self.cell_disc[c];
                        match disc(dx, dy, r) {
                            CellVisit::Skip => {}
                            CellVisit::Stop => return,
                            CellVisit::Points => {
                                for p in &self.points[a..b] {
                                    if !point(*p) {
                                        return;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Cells per side of the blocks that [`ObstacleField::visit_box`] tests before their cells.
const BLOCK: usize = 4;

/// What to do with one occupied cell during [`ObstacleField::visit_box`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CellVisit {
    /// Its points cannot matter.
    Skip,
    /// Stop the whole visit (the answer is known).
    Stop,
    /// Look at each of its points.
    Points,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn interpolated_distance_is_continuous_and_exact_at_cell_centres() {
        let mut f = ObstacleField::new(3.0, 0.1).unwrap();
        assert_eq!(f.interpolated_distance_at(0.0, 0.0), f64::INFINITY);
        f.rebuild_from_points(&[Point2::new(1.05, 0.05)]);
        // At a cell centre it is the cell's value.
        assert!((f.interpolated_distance_at(0.05, 0.05) - f.distance_at(0.05, 0.05)).abs() < 1e-6);
        // Between centres it moves smoothly, and it falls towards the obstacle.
        let a = f.interpolated_distance_at(0.50, 0.05);
        let b = f.interpolated_distance_at(0.52, 0.05);
        assert!(b < a && a - b < 0.03, "{a} {b}");
        assert!((f.interpolated_distance_at(0.5, 0.05) - 0.55).abs() < 0.06);
    }

    #[test]
    fn empty_field_is_infinitely_far() {
        let mut f = ObstacleField::new(2.0, 0.1).unwrap();
        f.rebuild_from_points(&[]);
        assert_eq!(f.distance_at(0.0, 0.0), f64::INFINITY);
        assert_eq!(f.stats().kept, 0);
    }

    #[test]
    fn rejects_bad_geometry() {
        assert!(ObstacleField::new(2.0, 0.0).is_err());
        assert!(ObstacleField::new(f64::NAN, 0.1).is_err());
        assert!(ObstacleField::new(1000.0, 0.01).is_err());
    }

    #[test]
    fn non_finite_points_are_counted() {
        let mut f = ObstacleField::new(2.0, 0.1).unwrap();
        f.rebuild_from_points(&[Point2::new(f64::NAN, 0.0), Point2::new(1.0, 0.0)]);
        assert_eq!((f.stats().non_finite, f.stats().kept), (1, 1));
    }

    proptest! {
        // Oracle: brute force over the points. The field is within its error bound.
        #[test]
        fn distance_field_matches_brute_force(
            pts in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64), 1..40),
            qs in proptest::collection::vec((-2.9..2.9f64, -2.9..2.9f64), 1..20),
        ) {
            let points: Vec<Point2> = pts.iter().map(|&(x, y)| Point2::new(x, y)).collect();
            let mut f = ObstacleField::new(3.0, 0.07).unwrap();
            f.rebuild_from_points(&points);
            for (qx, qy) in qs {
                let truth = points.iter().map(|p| (p.x - qx).hypot(p.y - qy)).fold(f64::INFINITY, f64::min);
                let got = f.distance_at(qx, qy);
                prop_assert!((got - truth).abs() <= f.error_bound() + 1e-6, "got {got}, truth {truth}");
            }
        }

        #[test]
        fn visit_box_finds_every_point_inside(
            pts in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64), 0..60),
            (x0, w, y0, h) in (-3.0..2.0f64, 0.0..2.0f64, -3.0..2.0f64, 0.0..2.0f64),
        ) {
            let points: Vec<Point2> = pts.iter().map(|&(x, y)| Point2::new(x, y)).collect();
            let mut f = ObstacleField::new(3.0, 0.1).unwrap();
            f.rebuild_from_points(&points);
            let mut seen = 0;
            f.visit_box(x0, x0 + w, y0, y0 + h, |cx, cy, r| {
                assert!(points.iter().any(|p| (p.x - cx).hypot(p.y - cy) <= r + 1e-9));
                CellVisit::Points
            }, |p| {
                if p.x >= x0 && p.x <= x0 + w && p.y >= y0 && p.y <= y0 + h { seen += 1; }
                true
            });
            let truth = points.iter().filter(|p| p.x >= x0 && p.x <= x0 + w && p.y >= y0 && p.y <= y0 + h).count();
            prop_assert_eq!(seen, truth);
        }
    }
}
