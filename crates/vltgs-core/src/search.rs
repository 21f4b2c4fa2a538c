//! Shortest paths on a grid, 8-connected: A* to one goal and Dijkstra to every cell. The one
//! planner the workspace's ground-truth paths share (the search itself is the `pathfinding`
//! crate's; this module fixes the grid's moves and cost model).
//!
//! A move from a cell to one of its eight neighbours costs its length in cells (1 or √2) times
//! the *multiplier* of the cell entered, given by the caller: `None` blocks the cell, `Some(m)`
//! with `m ≥ 1` (smaller values are raised to 1, which keeps the octile heuristic admissible).

use pathfinding::prelude::{astar, dijkstra_all};

/// A cell, `(ix, iy)`.
pub type Cell = (usize, usize);

/// Integer cost units per cell length (the searches need an ordered cost type).
const SCALE: f64 = 1000.0;

const MOVES: [(i64, i64); 8] = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)];

fn neighbours<F: Fn(Cell) -> Option<f64>>(c: Cell, width: usize, height: usize, multiplier: &F) -> Vec<(Cell, u64)> {
    let mut out = Vec::with_capacity(8);
    for (dx, dy) in MOVES {
        let (nx, ny) = (c.0 as i64 + dx, c.1 as i64 + dy);
        if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
            continue;
        }
        let n = (nx as usize, ny as usize);
        let Some(m) = multiplier(n) else { continue };
        if !m.is_finite() {
            continue;
        }
        let len = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
        out.push((n, (len * m.max(1.0) * SCALE).round() as u64));
    }
    out
}

/// The cheapest path from `start` to `goal` (both included) and its cost in cell lengths, or
/// `None` when the goal is out of the grid, blocked or unreachable.
///
/// ```
/// use vltgs_core::grid_astar;
/// // a 5 x 3 grid with a wall at x = 2 except its top cell
/// let blocked = |(x, y): (usize, usize)| x == 2 && y < 2;
/// let (path, cost) = grid_astar(5, 3, (0, 0), (4, 0), |c| (!blocked(c)).then_some(1.0)).unwrap();
/// assert_eq!(path.first(), Some(&(0, 0)));
/// assert_eq!(path.last(), Some(&(4, 0)));
/// assert!(path.contains(&(2, 2)));
/// assert!(cost > 4.0);
/// ```
pub fn grid_astar<F: Fn(Cell) -> Option<f64>>(
    width: usize,
    height: usize,
    start: Cell,
    goal: Cell,
    multiplier: F,
) -> Option<(Vec<Cell>, f64)> {
    if goal.0 >= width || goal.1 >= height || start.0 >= width || start.1 >= height {
        return None;
    }
    multiplier(goal)?;
    let octile = |c: &Cell| {
        // in the moves' own rounded units, so it never exceeds a path's cost
        let (dx, dy) = (c.0.abs_diff(goal.0) as u64, c.1.abs_diff(goal.1) as u64);
        let (lo, hi) = (dx.min(dy), dx.max(dy));
        (hi - lo) * SCALE as u64 + lo * (std::f64::consts::SQRT_2 * SCALE).round() as u64
    };
    astar(&start, |c| neighbours(*c, width, height, &multiplier), octile, |c| *c == goal)
        .map(|(cells, cost)| (cells, cost as f64 / SCALE))
}

/// Cheapest costs from one start cell to every cell, with the tree to walk paths back.
#[derive(Debug, Clone)]
pub struct CostField {
    width: usize,
    height: usize,
    start: Cell,
    /// Cost in cell lengths; infinite where unreachable.
    cost: Vec<f64>,
    /// Row-major index of the previous cell on the cheapest path; `usize::MAX` for none.
    parent: Vec<usize>,
}

impl CostField {
    /// Dijkstra from `start` over the grid (see the module docs for the cost model). The start
    /// cell itself is always entered, whatever its multiplier.
    ///
    /// ```
    /// use vltgs_core::CostField;
    /// let field = CostField::from_start(4, 4, (0, 0), |_| Some(1.0));
    /// assert_eq!(field.cost((3, 0)), 3.0);
    /// assert_eq!(field.path_to((3, 3)).unwrap().len(), 4); // the diagonal
    /// ```
    pub fn from_start<F: Fn(Cell) -> Option<f64>>(width: usize, height: usize, start: Cell, multiplier: F) -> Self {
        let n = width * height;
        let mut cost = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        if start.0 < width && start.1 < height {
            cost[start.1 * width + start.0] = 0.0;
            for (cell, (prev, c)) in dijkstra_all(&start, |c| neighbours(*c, width, height, &multiplier)) {
                let i = cell.1 * width + cell.0;
                cost[i] = c as f64 / SCALE;
                parent[i] = prev.1 * width + prev.0;
            }
        }
        Self { width, height, start, cost, parent }
    }

    /// Grid size `(width, height)`.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The cost to reach a cell, cell lengths; infinite when unreachable or outside.
    pub fn cost(&self, c: Cell) -> f64 {
        if c.0 < self.width && c.1 < self.height { self.cost[c.1 * self.width + c.0] } else { f64::INFINITY }
    }

    /// Whether a cell can be reached.
    pub fn reachable(&self, c: Cell) -> bool {
        self.cost(c).is_finite()
    }

    /// The cheapest path from the start to `c`, both included; `None` when unreachable.
    pub fn path_to(&self, c: Cell) -> Option<Vec<Cell>> {
        if !self.reachable(c) {
            return None;
        }
        let mut out = vec![c];
        let mut i = c.1 * self.width + c.0;
        while self.parent[i] != usize::MAX {
            i = self.parent[i];
            out.push((i % self.width, i / self.width));
        }
        debug_assert_eq!(out.last(), Some(&self.start));
        out.reverse();
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn blocked_or_outside_goal_has_no_path() {
        assert!(grid_astar(3, 3, (0, 0), (2, 2), |c| (c != (2, 2)).then_some(1.0)).is_none());
        assert!(grid_astar(3, 3, (0, 0), (5, 0), |_| Some(1.0)).is_none());
        // walled in
        let wall = |c: Cell| (c.0 != 1).then_some(1.0);
        assert!(grid_astar(3, 3, (0, 0), (2, 0), wall).is_none());
        assert!(!CostField::from_start(3, 3, (0, 0), wall).reachable((2, 0)));
    }

    #[test]
    fn multipliers_steer_the_path() {
        // expensive middle row: the path goes round it
        let m = |c: Cell| Some(if c.1 == 1 && c.0 > 0 && c.0 < 6 { 10.0 } else { 1.0 });
        let (path, _) = grid_astar(7, 3, (0, 1), (6, 1), m).unwrap();
        assert!(path.iter().all(|c| c.1 != 1 || c.0 == 0 || c.0 == 6), "{path:?}");
    }

    proptest! {
        #[test]
        fn astar_and_dijkstra_agree(seed in 0u64..500) {
            let (w, h) = (12usize, 9usize);
            let blocked = |c: Cell| (c.0 as u64 * 31 + c.1 as u64 * 17 + seed * 7).is_multiple_of(5) && c != (0, 0);
            let m = |c: Cell| (!blocked(c)).then(|| 1.0 + ((c.0 + c.1 + seed as usize) % 3) as f64);
            let field = CostField::from_start(w, h, (0, 0), m);
            for goal in [(11, 8), (5, 4), (11, 0), (0, 8)] {
                let a = grid_astar(w, h, (0, 0), goal, m);
                prop_assert_eq!(a.is_some(), field.reachable(goal));
                if let Some((path, cost)) = a {
                    prop_assert!((cost - field.cost(goal)).abs() < 1e-6);
                    let back = field.path_to(goal).unwrap();
                    prop_assert_eq!(back.first(), path.first());
                    prop_assert_eq!(back.last(), path.last());
                }
            }
        }
    }
}
