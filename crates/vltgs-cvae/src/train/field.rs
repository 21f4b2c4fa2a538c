//! The distance field behind the traversability loss: metres from each cell to the nearest
//! non-traversable cell, sampled bilinearly so that a waypoint gets a gradient (MTG cast
//! waypoints to integer pixels and so sent none).

use vltgs_core::{GridMap, Point2};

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
        let to_blocked = edt(&free, w, h, |f| !f);
        let to_free = edt(&free, w, h, |f| f);
        let r = map.resolution();
        let values = free
            .iter()
            .zip(to_blocked.iter().zip(&to_free))
            .map(|(f, (db, df))| {
                // cell centres are half a cell inside their region: measure to the boundary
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

/// Squared Euclidean distance (in cells) from every cell to the nearest cell where `target(free)`
/// holds (Felzenszwalb & Huttenlocher's exact two-pass transform). With no target cell at all
/// the distances are a large constant.
fn edt(free: &[bool], w: usize, h: usize, target: impl Fn(bool) -> bool) -> Vec<f64> {
    const FAR: f64 = 1e12;
    let mut grid: Vec<f64> = free.iter().map(|f| if target(*f) { 0.0 } else { FAR }).collect();
    let n = w.max(h);
    let (mut f, mut d, mut v, mut z) = (vec![0.0; n], vec![0.0; n], vec![0usize; n], vec![0.0; n + 1]);
    for x in 0..w {
        for y in 0..h {
            f[y] = grid[y * w + x];
        }
        edt_1d(&f[..h], &mut d[..h], &mut v, &mut z);
        for y in 0..h {
            grid[y * w + x] = d[y];
        }
    }
    for y in 0..h {
        f[..w].copy_from_slice(&grid[y * w..(y + 1) * w]);
        edt_1d(&f[..w], &mut d[..w], &mut v, &mut z);
        grid[y * w..(y + 1) * w].copy_from_slice(&d[..w]);
    }
    grid
}

/// The 1-D lower envelope of parabolas: `d[q] = min_p (q - p)² + f[p]`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        loop {
            let p = v[k];
            let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            if s <= z[k] {
                // k == 0 and the new parabola dominates from the start
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *out = (q as f64 - p as f64).powi(2) + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2, SemanticClass};

    fn brute(free: &[bool], w: usize, h: usize, target: bool) -> Vec<f64> {
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let mut best = 1e12f64;
                for yy in 0..h {
                    for xx in 0..w {
                        if free[yy * w + xx] == target {
                            best = best.min(((x as f64 - xx as f64).powi(2)) + (y as f64 - yy as f64).powi(2));
                        }
                    }
                }
                best
            })
            .collect()
    }

    #[test]
    fn exact_transform_matches_brute_force() {
        let (w, h) = (23, 17);
        let free: Vec<bool> = (0..w * h).map(|i| (i * 7919 % 31) > 4).collect();
        for target in [false, true] {
            let fast = edt(&free, w, h, |f| f == target);
            let slow = brute(&free, w, h, target);
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            }
        }
    }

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
