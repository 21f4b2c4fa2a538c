//! The waypoint losses, computed on the host with their exact gradients.
//!
//! Coverage, traversability and diversity depend on the waypoints only. They are evaluated here
//! in `f64` with hand-derived gradients `∂L/∂w`; the trainer then backpropagates the surrogate
//! `Σ w ⊙ stop_grad(∂L/∂w)`, whose gradient with respect to every network parameter is exactly
//! that of `L`. This keeps non-differentiable steps (the nearest-path matching, the argmin inside
//! the Hausdorff distances, the map lookups) out of the autodiff graph.

use vltgs_core::Path2;

use super::field::DistanceField;

/// Weights of the loss terms. The defaults are MTG's, with the changes documented per field.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LossWeights {
    /// VAE KL of `N(μ, σ²)` against `N(0, I)`, averaged over the latent (MTG: 100).
    pub vae_kl: f64,
    /// DLow KL of the codes `a ⊙ z + b` against `N(0, I)` (MTG: 0.01).
    pub dlow_kl: f64,
    /// Mean + max over ground-truth paths of the average Hausdorff distance to the nearest
    /// generated path (MTG: 100).
    pub coverage: f64,
    /// Mean + max of the distance between the last points of each ground-truth path and its
    /// matched path (MTG: 10).
    pub coverage_end: f64,
    /// Mean over all waypoints of `artanh(1 − clamp(d))`, `d` the distance to the nearest
    /// non-traversable cell. MTG used 1e5; in metres that made this term 98 % of the loss at
    /// initialisation and the paths shrank towards the robot (where every cell is free) instead
    /// of reaching the targets, so the default here is 1e3.
    pub traversability_mean: f64,
    /// Max over a frame's waypoints of the same (MTG: 100).
    pub traversability_max: f64,
    /// Repulsion between unmatched paths and the others (MTG's term pulled them together).
    pub diversity: f64,
    /// Mean over points along each path (waypoints and [`CONTACT_SEGMENT_SAMPLES`] points per
    /// segment, the robot's origin → first waypoint included) of `(max(0, m − d) / m)²`,
    /// `m` = [`CONTACT_MARGIN_M`]. Not in MTG: its traversability term looks at the 16
    /// waypoints only, ~0.6 m apart, so a path may cut a post or a hedge corner between two
    /// of them; and `artanh` pushes every waypoint within 1 m of an obstacle about equally,
    /// which costs coverage in passages a metre wide. 0 (off) in runs that predate it.
    #[serde(default)]
    pub contact: f64,
    /// Mean over the *unmatched* generated paths (those no ground-truth path chose as its
    /// nearest) of the average Hausdorff distance to their nearest ground-truth path. Not in
    /// MTG: coverage only pulls matched paths, so a frame with fewer label paths than `K`
    /// (a blocked direction gets no label) leaves the rest to the diversity push, which drives
    /// them into the blocked directions; on held-out frames the unmatched paths touched
    /// obstacles at 2.6 times the rate of the matched ones. 0 (off) in runs that predate it.
    #[serde(default)]
    pub unmatched: f64,
    /// Mean over the generated paths of the average Hausdorff distance from the same path kept
    /// clear of the frame's geometric obstacles by `vltgs_candidates::keep_clear` (pushed off,
    /// replanned round what it still touches; the map's distance field), the target held
    /// fixed. Not in MTG: on held-out frames that step keeps coverage while it halves the
    /// contacts, so its output is a target that moves a path off an obstacle without moving it
    /// off its route. Paths the step would cut are left to the other terms. 0 (off) in runs
    /// that predate it.
    #[serde(default)]
    pub repair: f64,
}

impl Default for LossWeights {
    fn default() -> Self {
        Self {
            vae_kl: 100.0,
            dlow_kl: 0.01,
            coverage: 100.0,
            coverage_end: 10.0,
            traversability_mean: 1e3,
            traversability_max: 100.0,
            diversity: 10.0,
            contact: 0.0,
            unmatched: 0.0,
            repair: 0.0,
        }
    }
}

impl LossWeights {
    /// Every weight finite and `>= 0` (a negative weight would train the network towards
    /// what its term penalises); the error names the first that is not.
    pub fn validate(&self) -> Result<(), crate::CvaeError> {
        let named = [
            ("loss weight vae_kl", self.vae_kl),
            ("loss weight dlow_kl", self.dlow_kl),
            ("loss weight coverage", self.coverage),
            ("loss weight coverage_end", self.coverage_end),
            ("loss weight traversability_mean", self.traversability_mean),
            ("loss weight traversability_max", self.traversability_max),
            ("loss weight diversity", self.diversity),
            ("loss weight contact", self.contact),
            ("loss weight unmatched", self.unmatched),
            ("loss weight repair", self.repair),
        ];
        match named.into_iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some((what, value)) => Err(crate::CvaeError::Parameter { what, expected: "finite and >= 0", value }),
            None => Ok(()),
        }
    }
}

/// Below this distance (metres) the traversability loss continues linearly instead of MTG's
/// clamp at 1e-4, which left waypoints inside obstacles without a gradient.
pub const TRAVERSABILITY_KNEE_M: f64 = 0.05;
/// Beyond this distance the traversability loss is flat (MTG's upper clamp).
pub const TRAVERSABILITY_FAR_M: f64 = 0.999;
/// Path points nearer than this to a geometric obstacle feed the contact term: the Husky's
/// half width (0.34 m, where the validation counts a contact) plus 0.11 m, so that the term
/// still pushes a point that the validation just stopped counting.
pub const CONTACT_MARGIN_M: f64 = 0.45;
/// Points the contact term samples inside each segment between consecutive waypoints (ends
/// excluded): with 16 waypoints ~0.6 m apart, 3 puts a point every ~0.16 m, finer than the
/// validation's 0.25 m probes.
pub const CONTACT_SEGMENT_SAMPLES: usize = 3;
/// Length scale of the diversity repulsion, metres.
pub const DIVERSITY_SCALE_M: f64 = 1.0;

/// The unweighted waypoint terms of one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WaypointTerms {
    /// Mean over ground-truth paths of the matched average Hausdorff distance, metres.
    pub coverage_mean: f64,
    /// Max of the same.
    pub coverage_max: f64,
    /// Mean end-point distance of the matches, metres.
    pub end_mean: f64,
    /// Max of the same.
    pub end_max: f64,
    /// Mean traversability penalty over the waypoints.
    pub traversability_mean: f64,
    /// Max of the same.
    pub traversability_max: f64,
    /// Mean repulsion over the pairs involving an unmatched path.
    pub diversity: f64,
    /// Mean contact penalty over the points along the paths ([`LossWeights::contact`]).
    pub contact: f64,
    /// Mean over the unmatched paths of the average Hausdorff distance to the nearest
    /// ground-truth path, metres ([`LossWeights::unmatched`]).
    pub unmatched: f64,
    /// Mean average Hausdorff distance to the cleared paths, metres ([`LossWeights::repair`]).
    pub repair: f64,
}

impl WaypointTerms {
    /// The weighted sum.
    pub fn weighted(&self, w: &LossWeights) -> f64 {
        w.coverage * (self.coverage_mean + self.coverage_max)
            + w.coverage_end * (self.end_mean + self.end_max)
            + w.traversability_mean * self.traversability_mean
            + w.traversability_max * self.traversability_max
            + w.diversity * self.diversity
            + w.contact * self.contact
            + w.unmatched * self.unmatched
            + w.repair * self.repair
    }
}

/// `artanh(1 − d)` on `[knee, far]`, linear below the knee (down into obstacles, where `d` is
/// negative), flat beyond `far`. Returns the value and `∂/∂d`.
pub fn traversability_penalty(d: f64) -> (f64, f64) {
    let f = |d: f64| (1.0 - d).atanh();
    let df = |d: f64| -1.0 / (1.0 - (1.0 - d) * (1.0 - d));
    if d >= TRAVERSABILITY_FAR_M {
        (f(TRAVERSABILITY_FAR_M), 0.0)
    } else if d >= TRAVERSABILITY_KNEE_M {
        (f(d), df(d))
    } else {
        let k = TRAVERSABILITY_KNEE_M;
        (f(k) + df(k) * (d - k), df(k))
    }
}

/// `(max(0, m − d) / m)²` with `m` = [`CONTACT_MARGIN_M`], and `∂/∂d`: zero beyond the margin,
/// growing quadratically into obstacles (where `d` is negative).
pub fn contact_penalty(d: f64) -> (f64, f64) {
    let h = (CONTACT_MARGIN_M - d).max(0.0);
    let m2 = CONTACT_MARGIN_M * CONTACT_MARGIN_M;
    (h * h / m2, -2.0 * h / m2)
}

/// The average Hausdorff distance `½ (mean_i min_j |a_i − b_j| + mean_j min_i |b_j − a_i|)` and
/// its gradient with respect to `b` (`[n][2]`).
pub fn average_hausdorff(a: &[[f64; 2]], b: &[[f64; 2]]) -> (f64, Vec<[f64; 2]>) {
    let mut grad = vec![[0.0; 2]; b.len()];
    if a.is_empty() || b.is_empty() {
        return (0.0, grad);
    }
    let dist = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let mut add = |j: usize, from: [f64; 2], scale: f64, d: f64| {
        if d > 1e-12 {
            grad[j][0] += scale * (b[j][0] - from[0]) / d;
            grad[j][1] += scale * (b[j][1] - from[1]) / d;
        }
    };
    let (sa, sb) = (0.5 / a.len() as f64, 0.5 / b.len() as f64);
    let mut total = 0.0;
    for &p in a {
        let (j, d) = nearest(p, b, dist);
        total += sa * d;
        add(j, p, sa, d);
    }
    for (j, &q) in b.iter().enumerate() {
        let (i, d) = nearest(q, a, dist);
        total += sb * d;
        add(j, a[i], sb, d);
    }
    (total, grad)
}

fn nearest(p: [f64; 2], set: &[[f64; 2]], dist: impl Fn([f64; 2], [f64; 2]) -> f64) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, &q) in set.iter().enumerate() {
        let d = dist(p, q);
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

/// For each ground-truth path, the generated path with the least average Hausdorff distance and
/// that distance.
pub fn match_paths(truth: &[Vec<[f64; 2]>], generated: &[Vec<[f64; 2]>]) -> Vec<(usize, f64)> {
    truth
        .iter()
        .map(|g| {
            generated
                .iter()
                .enumerate()
                .map(|(k, p)| (k, average_hausdorff(g, p).0))
                .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
        })
        .collect()
}

/// How ground-truth paths are assigned to generated paths in the coverage term.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Matching {
    /// Each ground-truth path to its nearest generated path by average Hausdorff distance (MTG).
    Nearest,
    /// Each ground-truth path to the generated path whose index is its end point's bearing
    /// sector: `K` equal sectors over `±half_angle` radians, path 0 rightmost. Nearest matching
    /// from a start where the `K` paths are alike sends every ground-truth path to the same
    /// one, which then learns the mean direction; anchoring the paths to sectors first breaks
    /// that symmetry (as anchor-based predictors such as MultiPath do).
    Sectors {
        /// Half the fan's opening, radians.
        half_angle: f64,
    },
}

fn sector(g: &[[f64; 2]], k: usize, half_angle: f64) -> usize {
    let Some(end) = g.last() else { return 0 };
    let b = end[1].atan2(end[0]).clamp(-half_angle, half_angle);
    (((b + half_angle) / (2.0 * half_angle) * k as f64) as usize).min(k - 1)
}

/// The waypoint terms of one frame and `∂(weighted sum)/∂waypoints`, laid out like `generated`.
/// `generated` is `K` paths of `N` waypoints; `truth` the frame's ground-truth paths.
pub fn waypoint_losses(
    generated: &[Vec<[f64; 2]>],
    truth: &[Vec<[f64; 2]>],
    field: &DistanceField,
    w: &LossWeights,
) -> (WaypointTerms, Vec<Vec<[f64; 2]>>) {
    waypoint_losses_with(generated, truth, field, w, Matching::Nearest)
}

/// [`waypoint_losses`] with a choice of [`Matching`].
pub fn waypoint_losses_with(
    generated: &[Vec<[f64; 2]>],
    truth: &[Vec<[f64; 2]>],
    field: &DistanceField,
    w: &LossWeights,
    matching: Matching,
) -> (WaypointTerms, Vec<Vec<[f64; 2]>>) {
    let mut grad: Vec<Vec<[f64; 2]>> = generated.iter().map(|p| vec![[0.0; 2]; p.len()]).collect();
    let mut t = WaypointTerms::default();
    let acc = |grad: &mut Vec<Vec<[f64; 2]>>, k: usize, j: usize, g: [f64; 2], s: f64| {
        grad[k][j][0] += s * g[0];
        grad[k][j][1] += s * g[1];
    };

    // Coverage: every ground-truth path should have a generated path close to it.
    let mut matched = vec![false; generated.len()];
    if !truth.is_empty() && !generated.is_empty() {
        let m = truth.len() as f64;
        let matches = match matching {
            Matching::Nearest => match_paths(truth, generated),
            Matching::Sectors { half_angle } => truth
                .iter()
                .map(|g| {
                    let k = sector(g, generated.len(), half_angle);
                    (k, average_hausdorff(g, &generated[k]).0)
                })
                .collect(),
        };
        let ends: Vec<f64> = truth
            .iter()
            .zip(&matches)
            .map(|(g, (k, _))| match (g.last(), generated[*k].last()) {
                (Some(a), Some(b)) => ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt(),
                _ => 0.0,
            })
            .collect();
        let arg_max = |v: &[f64]| {
            v.iter().enumerate().fold((0, f64::NEG_INFINITY), |b, (i, x)| if *x > b.1 { (i, *x) } else { b })
        };
        let ah: Vec<f64> = matches.iter().map(|(_, d)| *d).collect();
        let (imax, cmax) = arg_max(&ah);
        let (emax_i, emax) = arg_max(&ends);
        t.coverage_mean = ah.iter().sum::<f64>() / m;
        t.coverage_max = cmax;
        t.end_mean = ends.iter().sum::<f64>() / m;
        t.end_max = emax;
        for (gi, (g, (k, _))) in truth.iter().zip(&matches).enumerate() {
            matched[*k] = true;
            let scale = w.coverage * (1.0 / m + if gi == imax { 1.0 } else { 0.0 });
            let (_, ga) = average_hausdorff(g, &generated[*k]);
            for (j, gj) in ga.iter().enumerate() {
                acc(&mut grad, *k, j, *gj, scale);
            }
            if let (Some(a), Some(b)) = (g.last(), generated[*k].last()) {
                let d = ends[gi];
                if d > 1e-12 {
                    let scale = w.coverage_end * (1.0 / m + if gi == emax_i { 1.0 } else { 0.0 });
                    let j = generated[*k].len() - 1;
                    acc(&mut grad, *k, j, [(b[0] - a[0]) / d, (b[1] - a[1]) / d], scale);
                }
            }
        }
    }

    // Traversability: every waypoint away from non-traversable cells.
    let count: usize = generated.iter().map(Vec::len).sum();
    if count > 0 {
        let mut worst = (0, 0, f64::NEG_INFINITY, [0.0; 2]);
        let mut sum = 0.0;
        for (k, path) in generated.iter().enumerate() {
            for (j, p) in path.iter().enumerate() {
                let (d, dd) = field.sample(p[0], p[1]);
                let (v, dv) = traversability_penalty(d);
                sum += v;
                let g = [dv * dd[0], dv * dd[1]];
                acc(&mut grad, k, j, g, w.traversability_mean / count as f64);
                if v > worst.2 {
                    worst = (k, j, v, g);
                }
            }
        }
        t.traversability_mean = sum / count as f64;
        t.traversability_max = worst.2;
        acc(&mut grad, worst.0, worst.1, worst.3, w.traversability_max);
    }

    // Contact: points along every segment (from the robot's origin, which does not move) away
    // from obstacles; a point at `a + s (b − a)` passes `(1 − s)` of its gradient to `a`.
    if w.contact != 0.0 {
        let per_segment = CONTACT_SEGMENT_SAMPLES + 1;
        let count: usize = generated.iter().map(|p| p.len() * per_segment).sum();
        let mut sum = 0.0;
        for (k, path) in generated.iter().enumerate() {
            for j in 0..path.len() {
                let a = if j == 0 { [0.0, 0.0] } else { path[j - 1] };
                let b = path[j];
                for i in 1..=per_segment {
                    let s = i as f64 / per_segment as f64;
                    let q = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                    let (d, dd) = field.sample(q[0], q[1]);
                    let (v, dv) = contact_penalty(d);
                    if v == 0.0 {
                        continue;
                    }
                    sum += v;
                    let g = [dv * dd[0], dv * dd[1]];
                    let scale = w.contact / count as f64;
                    acc(&mut grad, k, j, g, scale * s);
                    if j > 0 {
                        acc(&mut grad, k, j - 1, g, scale * (1.0 - s));
                    }
                }
            }
        }
        t.contact = sum / count.max(1) as f64;
    }

    // Unmatched paths: pulled towards their nearest ground-truth path, so that a path no label
    // needs stays where labels go (free space) instead of wherever the diversity push sends it.
    if w.unmatched != 0.0 && !truth.is_empty() {
        let unmatched: Vec<usize> = (0..generated.len()).filter(|k| !matched[*k]).collect();
        let nu = unmatched.len() as f64;
        for &k in &unmatched {
            let (d, g) = truth
                .iter()
                .map(|g| average_hausdorff(g, &generated[k]))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .expect("truth is not empty");
            t.unmatched += d / nu;
            for (j, gj) in g.iter().enumerate() {
                acc(&mut grad, k, j, *gj, w.unmatched / nu);
            }
        }
    }

    // Repair: each path towards its cleared self (a fixed target, as a teacher's output). A
    // path the step cannot take (non-finite, cut short) or leaves alone gets no pull here.
    if w.repair != 0.0 && !generated.is_empty() {
        let config = vltgs_candidates::ClearanceConfig::default();
        let k_paths = generated.len() as f64;
        for (k, path) in generated.iter().enumerate() {
            let points: Vec<vltgs_core::Point2> = path.iter().map(|p| vltgs_core::Point2::new(p[0], p[1])).collect();
            let Ok(p) = Path2::new(points) else { continue };
            let Ok(out) = vltgs_candidates::keep_clear(&[p], |q| field.sample(q.x, q.y).0, &config) else { continue };
            if out.cut > 0 || out.paths.len() != 1 || out.moved == 0 {
                continue;
            }
            let (d, g) = average_hausdorff(&xy(&out.paths[0]), path);
            t.repair += d / k_paths;
            for (j, gj) in g.iter().enumerate() {
                acc(&mut grad, k, j, *gj, w.repair / k_paths);
            }
        }
    }

    // Diversity: push every unmatched path away from the others (index-aligned mean distance).
    let pairs: Vec<(usize, usize)> = (0..generated.len())
        .flat_map(|i| (i + 1..generated.len()).map(move |j| (i, j)))
        .filter(|(i, j)| !matched[*i] || !matched[*j])
        .collect();
    if !pairs.is_empty() {
        let np = pairs.len() as f64;
        for (i, j) in pairs {
            let n = generated[i].len().min(generated[j].len());
            if n == 0 {
                continue;
            }
            let diffs: Vec<([f64; 2], f64)> = (0..n)
                .map(|s| {
                    let (a, b) = (generated[i][s], generated[j][s]);
                    let v = [a[0] - b[0], a[1] - b[1]];
                    (v, (v[0] * v[0] + v[1] * v[1]).sqrt())
                })
                .collect();
            let dmean = diffs.iter().map(|(_, d)| d).sum::<f64>() / n as f64;
            let e = (-dmean / DIVERSITY_SCALE_M).exp();
            t.diversity += e / np;
            let s = w.diversity * (-e / DIVERSITY_SCALE_M) / (np * n as f64);
            for (step, (v, d)) in diffs.iter().enumerate() {
                if *d > 1e-12 {
                    let u = [v[0] / d, v[1] / d];
                    acc(&mut grad, i, step, u, s);
                    acc(&mut grad, j, step, [-u[0], -u[1]], s);
                }
            }
        }
    }
    (t, grad)
}

/// A path's points as `[x, y]` pairs.
pub fn xy(path: &Path2) -> Vec<[f64; 2]> {
    path.points().iter().map(|p| [p.x, p.y]).collect()
}

#[cfg(test)]
mod tests;
