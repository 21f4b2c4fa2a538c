//! The distance field behind the traversability loss: metres from each cell to the nearest
//! non-traversable cell, sampled bilinearly so that a waypoint gets a gradient (MTG cast
//! waypoints to integer pixels and so sent none).

use vltgs_core::{GridMap, Point2, squared_distance_transform};

/// Signed distance to the nearest obstacle boundary on a grid, metres: positive on traversable
/// cells (distance from the cell centre to the nearest blocked cell, measured to that cell's
/// edge), negative inside blocked regions (likewise to the nearest free cell), so a waypoint inside an obstacle is pushed
/// out rather than stuck at a clamped zero. Cells outside the map count as blocked.
#[derive(Debug, Clone)]
pub struct DistanceField {
    resolution: f64,
    /// Robot-frame position of cell (0, 0)'s centre; the map must be axis-aligned.
    origin: Point2,
    width: usize,
    height: usize,
    values: Vec<f32>,
}

impl DistanceField {
    /// The field of a robot-frame map (axis-aligned: `frame_from_grid.theta == 0`; the
    /// simulator's maps are).
    pub fn from_map(map: &GridMap) -> Self {
        let (w, h) = (map.width(), map.height());
        let free: Vec<bool> = (0..h)
            .flat_map(|iy| (0..w).map(move |ix| (ix, iy)))
            .map(|(ix, iy)| map.is_cell_traversable(ix, iy))
            .collect();
        let blocked: Vec<bool> = free.iter().map(|f| !f).collect();
        let to_blocked = squared_distance_transform(&blocked, w, h);
        let to_free = squared_distance_transform(&free, w, h);
        let r = map.resolution();
        let values = free
            .iter()
            .zip(to_blocked.iter().zip(&to_free))
            .map(|(f, (db, df))| {
                // cell centres are half a cell inside their region: measure to the boundary
                // a map with no blocked (or no free) cell: far, but finite for the bilinear sample
                let (db, df) = (db.min(1e12), df.min(1e12));
                if *f { (db.sqrt() * r - r / 2.0) as f32 } else { -(df.sqrt() * r - r / 2.0) as f32 }
            })
            .collect();
        Self { resolution: r, origin: map.cell_center(0, 0), width: w, height: h, values }
    }

    /// Cell size, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The value at a cell.
    pub fn at(&self, ix: usize, iy: usize) -> f32 {
        self.values[iy * self.width + ix]
    }

    /// Bilinear value and gradient (∂d/∂x, ∂d/∂y) at a robot-frame point; outside the map the
    /// nearest edge value is used with a gradient pointing back inside.
    pub fn sample(&self, x: f64, y: f64) -> (f64, [f64; 2]) {
        let r = self.resolution;
        let u = (x - self.origin.x) / r;
        let v = (y - self.origin.y) / r;
        let (wmax, hmax) = ((self.width - 1) as f64, (self.height - 1) as f64);
        let (uc, vc) = (u.clamp(0.0, wmax), v.clamp(0.0, hmax));
        let (i0, j0) = (
            (uc.floor() as usize).min(self.width.saturating_sub(2)),
            (vc.floor() as usize).min(self.height.saturating_sub(2)),
        );
        let (i1, j1) = ((i0 + 1).min(self.width - 1), (j0 + 1).min(self.height - 1));
        let (fx, fy) = (uc - i0 as f64, vc - j0 as f64);
        let g = |i, j| f64::from(self.at(i, j));
        let (v00, v10, v01, v11) = (g(i0, j0), g(i1, j0), g(i0, j1), g(i1, j1));
        let value = v00 * (1.0 - fx) * (1.0 - fy) + v10 * fx * (1.0 - fy) + v01 * (1.0 - fx) * fy + v11 * fx * fy;
        let mut dx = ((v10 - v00) * (1.0 - fy) + (v11 - v01) * fy) / r;
        let mut dy = ((v01 - v00) * (1.0 - fx) + (v11 - v10) * fx) / r;
        // Outside the map: the distance falls off by the overshoot, so the gradient leads back.
        let (ox, oy) = ((u - uc) * r, (v - vc) * r);
        let value = value - ox.abs() - oy.abs();
        if ox != 0.0 {
            dx = -ox.signum();
        }
        if oy != 0.0 {
            dy = -oy.signum();
        }
        (value, [dx, dy])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2, SemanticClass};

    #[test]
    fn field_is_signed_and_its_gradient_points_away_from_the_wall() {
        // A wall along x at the far edge: cells with ix >= 15 are blocked.
        let (w, h) = (20, 10);
        let mut cells = vec![SemanticClass::Sidewalk.id(); w * h];
        for iy in 0..h {
            for ix in 15..w {
                cells[iy * w + ix] = SemanticClass::Building.id();
            }
        }
        let map = GridMap::from_cells(0.1, Pose2::new(0.0, 0.0, 0.0), w, h, cells, ClassTable::geometric()).unwrap();
        let field = DistanceField::from_map(&map);
        let (d, g) = field.sample(0.505, 0.5);
        assert!((d - 1.0).abs() < 0.02, "{d}");
        assert!(g[0] < -0.9 && g[1].abs() < 1e-9, "{g:?}");
        let (inside, _) = field.sample(1.85, 0.5);
        assert!(inside < 0.0, "{inside}");
        // finite differences agree with the analytic gradient
        let (x, y, e) = (0.93, 0.41, 1e-5);
        let num = (field.sample(x + e, y).0 - field.sample(x - e, y).0) / (2.0 * e);
        assert!((num - field.sample(x, y).1[0]).abs() < 1e-4);
    }
}
