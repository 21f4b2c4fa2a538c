//! The exact Euclidean distance transform on a grid (Felzenszwalb & Huttenlocher's two-pass
//! lower envelope of parabolas): the one implementation the workspace's distance fields share.

/// Squared Euclidean distance, in cells, from every cell of a `width x height` row-major grid to
/// the nearest cell where `target` is `true`; infinite everywhere when no cell is a target.
///
/// ```
/// use vltgs_core::squared_distance_transform;
/// // one target in the middle of a 3 x 3 grid
/// let mut target = vec![false; 9];
/// target[4] = true;
/// let d = squared_distance_transform(&target, 3, 3);
/// assert_eq!(d, vec![2.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0, 1.0, 2.0]);
/// assert!(squared_distance_transform(&[false; 4], 2, 2).iter().all(|d| d.is_infinite()));
/// ```
pub fn squared_distance_transform(target: &[bool], width: usize, height: usize) -> Vec<f64> {
    debug_assert_eq!(target.len(), width * height);
    let mut dt = DistanceTransform::default();
    dt.squared(width, height, |i| target[i]).to_vec()
}

/// The transform with its scratch buffers kept between calls, for loops that rebuild a field
/// at a fixed rate without allocating (the DWA's 20 Hz obstacle field).
#[derive(Debug, Clone, Default)]
pub struct DistanceTransform {
    grid: Vec<f64>,
    line_in: Vec<f64>,
    line_out: Vec<f64>,
    v: Vec<usize>,
    z: Vec<f64>,
}

impl DistanceTransform {
    /// Squared distances, in cells, from every cell to the nearest cell `i` (row-major index)
    /// with `is_target(i)`; infinite everywhere when there is none. Rows first, then columns.
    pub fn squared(&mut self, width: usize, height: usize, is_target: impl Fn(usize) -> bool) -> &[f64] {
        let n = width.max(height);
        self.grid.clear();
        self.grid.resize(width * height, f64::INFINITY);
        self.line_in.resize(n, 0.0);
        self.line_out.resize(n, 0.0);
        self.v.resize(n, 0);
        self.z.resize(n + 1, 0.0);
        for row in 0..height {
            let mut any = false;
            for x in 0..width {
                let t = is_target(row * width + x);
                any |= t;
                self.line_in[x] = if t { 0.0 } else { f64::INFINITY };
            }
            // a row with no target stays infinite: skip its envelope
            if any {
                envelope(&self.line_in[..width], &mut self.line_out[..width], &mut self.v, &mut self.z);
                self.grid[row * width..(row + 1) * width].copy_from_slice(&self.line_out[..width]);
            }
        }
        for x in 0..width {
            for y in 0..height {
                self.line_in[y] = self.grid[y * width + x];
            }
            envelope(&self.line_in[..height], &mut self.line_out[..height], &mut self.v, &mut self.z);
            for y in 0..height {
                self.grid[y * width + x] = self.line_out[y];
            }
        }
        &self.grid
    }
}

/// 1-D squared distance transform of `f` (0 at sites, ∞ elsewhere, or any sampled cost) into
/// `d`: the lower envelope of parabolas `(q - p)² + f[p]` over the finite `f[p]`; all-∞ input
/// gives all-∞ output.
fn envelope(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k: usize = 0;
    let mut found = false;
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        if !found {
            found = true;
            v[0] = q;
            z[0] = f64::NEG_INFINITY;
            z[1] = f64::INFINITY;
            continue;
        }
        let qf = q as f64;
        loop {
            let p = v[k] as f64;
            let s = ((f[q] + qf * qf) - (f[v[k]] + p * p)) / (2.0 * (qf - p));
            if s <= z[k] {
                // z[0] is -∞, so this never pops the first parabola.
                k -= 1;
            } else {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
    }
    if !found {
        d.iter_mut().for_each(|x| *x = f64::INFINITY);
        return;
    }
    let mut k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let dq = qf - v[k] as f64;
        *out = dq * dq + f[v[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(target: &[bool], w: usize, h: usize) -> Vec<f64> {
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let mut best = f64::INFINITY;
                for yy in 0..h {
                    for xx in 0..w {
                        if target[yy * w + xx] {
                            best = best.min(((x as f64 - xx as f64).powi(2)) + (y as f64 - yy as f64).powi(2));
                        }
                    }
                }
                best
            })
            .collect()
    }

    #[test]
    fn reused_scratch_gives_the_same_answers() {
        let mut dt = DistanceTransform::default();
        let a = dt.squared(7, 5, |i| i == 3).to_vec();
        let _ = dt.squared(3, 9, |i| i % 4 == 0);
        assert_eq!(dt.squared(7, 5, |i| i == 3), &a[..]);
        assert_eq!(a[3], 0.0);
        assert_eq!(a[4 * 7], 9.0 + 16.0);
    }

    proptest! {
        #[test]
        fn matches_brute_force(w in 1usize..24, h in 1usize..18, seed in 0u64..1000, density in 1u64..8) {
            let target: Vec<bool> = (0..w * h).map(|i| (i as u64 * 7919 + seed * 104_729) % 11 < density).collect();
            let fast = squared_distance_transform(&target, w, h);
            let slow = brute(&target, w, h);
            for (a, b) in fast.iter().zip(&slow) {
                prop_assert!(a == b || (a - b).abs() < 1e-9, "{} vs {}", a, b);
            }
        }
    }
}
