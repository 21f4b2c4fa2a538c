//! The human-like reference path: A* on the semantic map, then smoothing.
//!
//! # Cost model
//! The planner works on a grid of `plan_resolution` cells (0.2 m by default), 8-connected.
//! - A cell is *free* when every raster cell inside it is sidewalk, pavement or crosswalk with
//!   no object on it. Road off the zebra crossing, grass, flower beds, curbs and buildings are
//!   never entered, so the road is crossed only on the crosswalk.
//! - `c` is the cell's clearance: the exact Euclidean distance, metres, from its centre to the
//!   centre of the nearest non-free cell ([`vltgs_core::squared_distance_transform`]). Centre to
//!   centre, since a non-free cell may hold its obstacle anywhere inside it. Cells outside the
//!   grid count as non-free (the world is unknown past its edge and the planner never goes
//!   there), so `c` is finite everywhere, also on a grid without any obstacle.
//! - Cells with `c <` [`ROBOT_HALF_WIDTH`] are forbidden (a Husky is ~0.67 m wide) except
//!   within 1 m of the start or goal; if that leaves no route, the rule is dropped.
//! - A move of length `L` into a cell costs `L · (1 + W_MIDDLE · (1 − min(c, C_PREF)/C_PREF)²)`
//!   with `W_MIDDLE` = 4 and `C_PREF` = 1.5 m: people keep to the middle of a walkway and away
//!   from edges and obstacles, but take the shorter way across open pavement.
//! - The search is the workspace's one grid A* ([`vltgs_core::grid_astar`]), with the factor
//!   in brackets as the entered cell's multiplier; its octile heuristic is admissible since
//!   every move costs at least `L`.
//!
//! The cell path is resampled every [`PATH_SPACING`] and smoothed (Laplacian smoothing, each
//! move kept only if the point stays on a free cell) until the discrete curvature is at most
//! [`MAX_CURVATURE`] or 400 passes ran. The smoother does not apply the clearance rule: on a
//! walkway under about 1 m wide it may cut an inner corner closer than [`ROBOT_HALF_WIDTH`]
//! (the tests pin both cases). It depends on the ground truth only, never on an
//! evaluated method.

use crate::error::SimError;
use crate::raster::Raster;
use vltgs_core::{Cell, ClassTable, Point2, Vector2, grid_astar, squared_distance_transform};

/// Half the width of a Husky, metres: the least clearance the planner's cell path keeps.
pub const ROBOT_HALF_WIDTH: f64 = 0.35;
/// Spacing of the reference path's waypoints, metres.
pub const PATH_SPACING: f64 = 0.25;
/// Curvature the smoother aims for, 1/metres (a turn radius of 1 m).
pub const MAX_CURVATURE: f64 = 1.0;
const W_MIDDLE: f64 = 4.0;
const C_PREF: f64 = 1.5;

/// The planner's grid.
#[derive(Debug, Clone)]
pub(crate) struct PlanGrid {
    res: f64,
    x0: f64,
    y0: f64,
    w: usize,
    h: usize,
    free: Vec<bool>,
    /// Metres, see the module docs.
    clearance: Vec<f64>,
}

impl PlanGrid {
    pub fn build(r: &Raster, res: f64) -> PlanGrid {
        let k = (res / r.res).round().max(1.0) as usize;
        let res = k as f64 * r.res;
        let (w, h) = (r.w / k, r.h / k);
        let table = ClassTable::semantic();
        let mut free = vec![false; w * h];
        for iy in 0..h {
            for ix in 0..w {
                let mut ok = true;
                'cells: for fy in iy * k..(iy + 1) * k {
                    for fx in ix * k..(ix + 1) * k {
                        let i = fy * r.w + fx;
                        if r.object[i] || !table.is_traversable(r.class[i]) {
                            ok = false;
                            break 'cells;
                        }
                    }
                }
                free[iy * w + ix] = ok;
            }
        }
        PlanGrid::from_free(free, w, h, res, r.x0, r.y0)
    }

    /// The grid of a row-major free mask whose cell (0, 0) has its corner at `(x0, y0)`.
    fn from_free(free: Vec<bool>, w: usize, h: usize, res: f64, x0: f64, y0: f64) -> PlanGrid {
        let clearance = clearance(&free, w, h, res);
        PlanGrid { res, x0, y0, w, h, free, clearance }
    }

    fn cell(&self, p: &Point2) -> Option<Cell> {
        let fx = ((p.x - self.x0) / self.res).floor();
        let fy = ((p.y - self.y0) / self.res).floor();
        (fx >= 0.0 && fy >= 0.0 && fx < self.w as f64 && fy < self.h as f64).then_some((fx as usize, fy as usize))
    }

    fn center(&self, c: Cell) -> Point2 {
        Point2::new(self.x0 + (c.0 as f64 + 0.5) * self.res, self.y0 + (c.1 as f64 + 0.5) * self.res)
    }

    fn is_free(&self, p: &Point2) -> bool {
        self.cell(p).is_some_and(|(x, y)| self.free[y * self.w + x])
    }

    /// The free cell nearest to `p` within `radius` metres.
    fn nearest_free(&self, p: &Point2, radius: f64) -> Option<Cell> {
        let (cx, cy) = self.cell(p)?;
        let n = (radius / self.res).ceil() as i64;
        let mut best: Option<(Cell, f64)> = None;
        for dy in -n..=n {
            for dx in -n..=n {
                let (x, y) = (cx as i64 + dx, cy as i64 + dy);
                if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
                    continue;
                }
                let c = (x as usize, y as usize);
                let d = (self.center(c) - p).norm();
                if self.free[c.1 * self.w + c.0] && d <= radius && best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((c, d));
                }
            }
        }
        best.map(|(c, _)| c)
    }

    /// The cheapest cell path under the cost model, with cells of clearance below `min_clear`
    /// forbidden except within 1 m of either end.
    fn astar(&self, start: Cell, goal: Cell, min_clear: f64) -> Option<Vec<Cell>> {
        let (s, g) = (self.center(start), self.center(goal));
        let multiplier = |c: Cell| {
            let i = c.1 * self.w + c.0;
            if !self.free[i] {
                return None;
            }
            let clear = self.clearance[i];
            let p = self.center(c);
            if clear < min_clear && (p - s).norm() >= 1.0 && (p - g).norm() >= 1.0 {
                return None;
            }
            let pen = 1.0 - clear.min(C_PREF) / C_PREF;
            Some(1.0 + W_MIDDLE * pen * pen)
        };
        grid_astar(self.w, self.h, start, goal, multiplier).map(|(cells, _)| cells)
    }

    /// The smoothed human-like path from `from` to `to`, world frame, both ends included.
    pub fn plan(&self, from: &Point2, to: &Point2) -> Result<Vec<Point2>, SimError> {
        let no_route = || SimError::NoRoute { from_x: from.x, from_y: from.y, to_x: to.x, to_y: to.y };
        let start = self.nearest_free(from, 3.0).ok_or_else(no_route)?;
        let goal = self.nearest_free(to, 1.0).ok_or_else(no_route)?;
        let cells =
            self.astar(start, goal, ROBOT_HALF_WIDTH).or_else(|| self.astar(start, goal, 0.0)).ok_or_else(no_route)?;
        let mut pts: Vec<Point2> = Vec::with_capacity(cells.len() + 2);
        pts.push(*from);
        pts.extend(cells.iter().skip(1).take(cells.len().saturating_sub(2)).map(|&c| self.center(c)));
        pts.push(*to);
        let mut path = resample(&pts, PATH_SPACING);
        self.smooth(&mut path);
        Ok(path)
    }

    fn smooth(&self, path: &mut [Point2]) {
        if path.len() < 3 {
            return;
        }
        for _ in 0..400 {
            for i in 1..path.len() - 1 {
                let lap: Vector2 = (path[i - 1].coords + path[i + 1].coords) * 0.5 - path[i].coords;
                let cand = path[i] + lap * 0.5;
                if self.is_free(&cand) || !self.is_free(&path[i]) {
                    path[i] = cand;
                }
            }
            if max_curvature(path) <= MAX_CURVATURE {
                break;
            }
        }
    }
}

/// Each cell's clearance, metres: the exact Euclidean distance from its centre to the centre of
/// the nearest non-free cell, cells outside the grid counting as non-free (see the module docs).
/// The grid is framed by one ring of non-free cells before the transform, so the distance to
/// the outside is that to the ring and every value is finite.
fn clearance(free: &[bool], w: usize, h: usize, res: f64) -> Vec<f64> {
    let (pw, ph) = (w + 2, h + 2);
    let blocked: Vec<bool> = (0..pw * ph)
        .map(|i| {
            let (x, y) = (i % pw, i / pw);
            x == 0 || y == 0 || x == pw - 1 || y == ph - 1 || !free[(y - 1) * w + (x - 1)]
        })
        .collect();
    let d2 = squared_distance_transform(&blocked, pw, ph);
    let d2 = &d2;
    (0..h).flat_map(|y| (0..w).map(move |x| d2[(y + 1) * pw + x + 1].sqrt() * res)).collect()
}

/// Points every `spacing` metres along a polyline, both ends kept.
pub(crate) fn resample(pts: &[Point2], spacing: f64) -> Vec<Point2> {
    let Some(&first) = pts.first() else { return Vec::new() };
    let mut out = vec![first];
    let mut carry = 0.0;
    for w in pts.windows(2) {
        let seg = w[1] - w[0];
        let len = seg.norm();
        let mut s = spacing - carry;
        while s < len {
            out.push(w[0] + seg * (s / len));
            s += spacing;
        }
        carry = len - (s - spacing);
    }
    let last = pts[pts.len() - 1];
    if out.last().is_none_or(|p| (p - last).norm() > 1e-9) {
        if out.len() > 1 && (out[out.len() - 1] - last).norm() < 0.3 * spacing {
            out.pop();
        }
        out.push(last);
    }
    out
}

/// The largest discrete curvature (1 / circumradius of consecutive triples), 1/metres.
pub fn max_curvature(path: &[Point2]) -> f64 {
    path.windows(3)
        .map(|t| {
            let (a, b, c) = (t[1] - t[0], t[2] - t[1], t[2] - t[0]);
            let cross = (a.x * b.y - a.y * b.x).abs();
            let denom = a.norm() * b.norm() * c.norm();
            if denom < 1e-12 { 0.0 } else { 2.0 * cross / denom }
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(w: usize, h: usize, res: f64, free: impl Fn(usize, usize) -> bool) -> PlanGrid {
        let mask = (0..w * h).map(|i| free(i % w, i / w)).collect();
        PlanGrid::from_free(mask, w, h, res, 0.0, 0.0)
    }

    /// Brute force: metres from a cell centre to the nearest non-free cell centre, the ring of
    /// cells just outside the grid included.
    fn brute_clearance(g: &PlanGrid, c: Cell) -> f64 {
        let mut best = f64::INFINITY;
        for y in -1..=g.h as i64 {
            for x in -1..=g.w as i64 {
                let outside = x < 0 || y < 0 || x >= g.w as i64 || y >= g.h as i64;
                if outside || !g.free[y as usize * g.w + x as usize] {
                    best = best.min(((x - c.0 as i64) as f64).hypot((y - c.1 as i64) as f64));
                }
            }
        }
        best * g.res
    }

    #[test]
    fn resample_keeps_ends_and_spacing() {
        let pts = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0)];
        let r = resample(&pts, 0.25);
        assert_eq!(r.first(), Some(&pts[0]));
        assert_eq!(r.last(), Some(&pts[2]));
        assert_eq!(r.len(), 9);
        // an L of two unit legs: the corner triple has curvature 2/sqrt(2)·... > 0, straight ones 0
        assert!(max_curvature(&r) > 1.0);
        assert_eq!(max_curvature(&r[..4]), 0.0);
    }

    #[test]
    fn clearance_of_a_corridor() {
        // 1 row of blocked cells at y = 0, free above: clearance grows by one cell per row
        let (w, h) = (5, 6);
        let free: Vec<bool> = (0..w * h).map(|i| i / w != 0).collect();
        let d = clearance(&free, w, h, 0.5);
        assert_eq!(d[2], 0.0);
        assert_eq!(d[w + 2], 0.5);
        assert_eq!(d[2 * w + 2], 1.0);
    }

    #[test]
    fn clearance_is_the_exact_euclidean_distance() {
        // an L-shaped obstacle: its arms along x = 4 (y in 3..9) and y = 3 (x in 4..11)
        let g = grid(14, 12, 0.2, |x, y| !((x == 4 && (3..9).contains(&y)) || (y == 3 && (4..11).contains(&x))));
        for y in 0..g.h {
            for x in 0..g.w {
                let (exact, got) = (brute_clearance(&g, (x, y)), g.clearance[y * g.w + x]);
                assert!((got - exact).abs() < 1e-12, "({x}, {y}): {got} vs {exact}");
            }
        }
        // (2, 2) is a knight's move off the corner at (4, 3): √5 cells, where a 1/√2 chamfer says 1 + √2
        let c = g.clearance[2 * g.w + 2];
        assert!((c - 5f64.sqrt() * 0.2).abs() < 1e-12, "{c}");
    }

    #[test]
    fn clearance_without_obstacles_is_the_distance_to_the_edge() {
        let g = grid(7, 4, 0.5, |_, _| true);
        for y in 0..g.h {
            for x in 0..g.w {
                let cells = (x + 1).min(y + 1).min(g.w - x).min(g.h - y);
                assert_eq!(g.clearance[y * g.w + x], cells as f64 * 0.5, "({x}, {y})");
            }
        }
        assert!(clearance(&[], 0, 3, 0.2).is_empty());
    }

    /// An L-shaped corridor `width` cells wide (0.2 m cells): along x from x = 0.4 m at
    /// y in [1, 1 + 0.2·width) m, then up along y from x = 4.8 m to y = 5.8 m; and its two ends.
    fn l_corridor(width: usize) -> (PlanGrid, Point2, Point2) {
        let g = grid(34, 32, 0.2, |x, y| {
            ((2..24 + width).contains(&x) && (5..5 + width).contains(&y))
                || ((24..24 + width).contains(&x) && (5..29).contains(&y))
        });
        let mid = 0.2 * width as f64 / 2.0;
        (g, Point2::new(0.7, 1.0 + mid), Point2::new(4.8 + mid, 5.5))
    }

    #[test]
    fn planned_cells_keep_clear_of_the_corridor_walls() {
        // 0.8 m wide: the cell diagonal to the inner corner, (24, 8), has 0.28 m of clearance
        // and lies on the shortest way round
        let (g, from, to) = l_corridor(4);
        let (start, goal) = (g.cell(&from).unwrap(), g.cell(&to).unwrap());
        let cells = g.astar(start, goal, ROBOT_HALF_WIDTH).unwrap();
        let mut checked = 0;
        for &c in &cells {
            let p = g.center(c);
            if (p - from).norm() >= 1.0 && (p - to).norm() >= 1.0 {
                assert!(brute_clearance(&g, c) >= ROBOT_HALF_WIDTH, "cell {c:?}");
                checked += 1;
            }
        }
        assert!(checked > 20, "{checked} cells checked");
    }

    #[test]
    fn the_smoothed_path_keeps_clear_of_wide_corridor_walls() {
        // 1.2 m wide; measured from each waypoint's cell to the nearest wall cell, as the
        // planner measures clearance (the smoother keeps points on free cells only, so on a
        // narrower corridor it may cut closer to the inner corner)
        let (g, from, to) = l_corridor(6);
        let path = g.plan(&from, &to).unwrap();
        let mut checked = 0;
        for p in path.iter().filter(|p| (*p - from).norm() >= 1.0 && (*p - to).norm() >= 1.0) {
            let d = brute_clearance(&g, g.cell(p).unwrap());
            assert!(d >= ROBOT_HALF_WIDTH, "{p:?}: {d}");
            checked += 1;
        }
        assert!(checked > 20, "{checked} waypoints checked");
    }

    #[test]
    fn a_narrow_gap_is_taken_only_when_there_is_no_other_way() {
        // a wall across x = 10 with a one-cell gap on the straight line (clearance 0.2 m) and,
        // optionally, a wide opening at the far end
        let wall = |wide: bool| move |x: usize, y: usize| x != 10 || y == 4 || (wide && (12..18).contains(&y));
        let (from, to) = (Point2::new(0.5, 0.9), Point2::new(3.5, 0.9));
        let through_gap = |path: &[Point2]| path.iter().any(|p| (p.x - 2.1).abs() < 0.15 && (p.y - 0.9).abs() < 0.25);
        let g = grid(21, 20, 0.2, wall(true));
        let path = g.plan(&from, &to).unwrap();
        assert!(!through_gap(&path), "{path:?}");
        assert!(path.iter().any(|p| p.y > 2.4), "{path:?}");
        let g = grid(21, 20, 0.2, wall(false));
        let path = g.plan(&from, &to).unwrap();
        assert!(through_gap(&path), "{path:?}");
    }
}
