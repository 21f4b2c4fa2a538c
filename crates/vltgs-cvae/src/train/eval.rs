//! Validation figures for a generator on held-out frames, and the constant baselines to compare
//! against: a figure that a constant answer (the same paths in every frame) nearly reaches shows
//! nothing, so every report carries, beside coverage and traversability, what only a generator
//! that looks at the scan can get: fewer obstacle contacts, *scan sensitivity* (how far the
//! paths move when the scans are swapped for another frame's) and *spread* (how different the
//! candidate sets of different frames are). A constant scores exactly 0 on the last two.

use vltgs_core::{Path2, Point2};

use super::field::DistanceField;
use super::loss::{average_hausdorff, xy};
use super::sample::TrainingSample;
use crate::{CvaeError, Generator};

/// How the figures are measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EvalOptions {
    /// Average Hausdorff distance under which a ground-truth path counts as covered, metres.
    pub coverage_threshold_m: f64,
    /// A path point closer than this to a geometric obstacle is a contact (the Husky's half
    /// width), metres.
    pub half_width_m: f64,
    /// Paths are resampled along their arc (from the robot's origin) every this many metres for
    /// the contact figure.
    pub contact_step_m: f64,
}

impl Default for EvalOptions {
    fn default() -> Self {
        Self { coverage_threshold_m: 1.0, half_width_m: 0.34, contact_step_m: 0.25 }
    }
}

/// The validation figures of `vltgs train --eval`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EvalReport {
    /// Frames evaluated.
    pub frames: usize,
    /// Ground-truth paths over all frames.
    pub truth_paths: usize,
    /// Fraction of generated waypoints on geometrically traversable cells of the label map.
    pub traversability: f64,
    /// Fraction of ground-truth paths with a generated path within the coverage threshold
    /// (average Hausdorff distance).
    pub coverage: f64,
    /// Mean over ground-truth paths of the average Hausdorff distance to the nearest generated
    /// path, metres.
    pub matched_distance_m: f64,
    /// Mean pairwise (vertex) Hausdorff distance among a frame's generated paths, metres.
    pub diversity_m: f64,
    /// Share of path points (every [`EvalOptions::contact_step_m`] along each path from the
    /// robot) within [`EvalOptions::half_width_m`] of a geometric obstacle.
    pub obstacle_contact: f64,
    /// Mean waypoint displacement (same path index, same step) when each frame's scans are
    /// replaced by another frame's and its velocities kept, metres; 0 for a constant.
    pub scan_sensitivity_m: f64,
    /// Mean set distance between the candidate sets of frame pairs `(i, i + n/2)`: for each path
    /// of one set the average Hausdorff distance to the nearest path of the other, averaged both
    /// ways, metres; 0 for a constant.
    pub spread_m: f64,
}

/// Scores `generated[i]` (the paths for frame `i`) against `samples[i]`; `swapped[i]`, when
/// given, are the paths generated from frame [`swap_partner`]`(i)`'s scans with frame `i`'s
/// velocities (for the scan sensitivity; `None` scores it 0, as for a constant).
pub fn evaluate(
    generated: &[Vec<Path2>],
    swapped: Option<&[Vec<Path2>]>,
    samples: &[TrainingSample],
    opts: &EvalOptions,
) -> Result<EvalReport, CvaeError> {
    let fields: Vec<DistanceField> = samples.iter().map(|s| DistanceField::from_map(&s.map)).collect();
    evaluate_with_fields(generated, swapped, samples, &fields, opts)
}

fn evaluate_with_fields(
    generated: &[Vec<Path2>],
    swapped: Option<&[Vec<Path2>]>,
    samples: &[TrainingSample],
    fields: &[DistanceField],
    opts: &EvalOptions,
) -> Result<EvalReport, CvaeError> {
    if generated.len() != samples.len() || samples.is_empty() {
        return Err(CvaeError::BatchMismatch { frames: samples.len(), velocities: generated.len() });
    }
    if swapped.is_some_and(|s| s.len() != samples.len()) {
        return Err(CvaeError::BatchMismatch { frames: samples.len(), velocities: swapped.map_or(0, <[_]>::len) });
    }
    let (mut on, mut waypoints, mut covered, mut truths, mut matched) = (0usize, 0usize, 0usize, 0usize, 0.0);
    let (mut div_sum, mut div_frames) = (0.0, 0usize);
    let (mut contacts, mut probes) = (0usize, 0usize);
    for ((paths, sample), field) in generated.iter().zip(samples).zip(fields) {
        for p in paths {
            waypoints += p.len();
            on += p.points().iter().filter(|q| sample.map.is_traversable(q)).count();
            for q in arc_points(p, opts.contact_step_m) {
                probes += 1;
                if field.sample(q.x, q.y).0 < opts.half_width_m {
                    contacts += 1;
                }
            }
        }
        let gen_xy: Vec<Vec<[f64; 2]>> = paths.iter().map(xy).collect();
        for truth in &sample.paths {
            let g = xy(truth);
            let best = gen_xy.iter().map(|p| average_hausdorff(&g, p).0).fold(f64::INFINITY, f64::min);
            truths += 1;
            matched += best;
            if best <= opts.coverage_threshold_m {
                covered += 1;
            }
        }
        if paths.len() >= 2 {
            let mut sum = 0.0;
            let mut pairs = 0;
            for i in 0..paths.len() {
                for j in i + 1..paths.len() {
                    sum += vertex_hausdorff(&gen_xy[i], &gen_xy[j]);
                    pairs += 1;
                }
            }
            div_sum += sum / pairs as f64;
            div_frames += 1;
        }
    }
    let sensitivity = match swapped {
        Some(s) => mean(generated.iter().zip(s).map(|(a, b)| displacement(a, b))),
        None => 0.0,
    };
    let n = samples.len();
    let spread = mean((0..n).map(|i| set_distance(&generated[i], &generated[swap_partner(i, n)])));
    let ratio = |a: f64, b: usize| if b == 0 { 0.0 } else { a / b as f64 };
    Ok(EvalReport {
        frames: n,
        truth_paths: truths,
        traversability: ratio(on as f64, waypoints),
        coverage: ratio(covered as f64, truths),
        matched_distance_m: ratio(matched, truths),
        diversity_m: ratio(div_sum, div_frames),
        obstacle_contact: ratio(contacts as f64, probes),
        scan_sensitivity_m: sensitivity,
        spread_m: spread,
    })
}

/// The frame whose scans frame `i` of `n` gets for the scan sensitivity, and its partner for the
/// spread: half the split away, so that the two are from different scenes.
pub fn swap_partner(i: usize, n: usize) -> usize {
    if n < 2 { i } else { (i + n / 2) % n }
}

/// Candidate sets, one per frame.
pub type FramePaths = Vec<Vec<Path2>>;

/// The generator's paths for every frame, in batches of 16.
pub fn generate_all(generator: &Generator, samples: &[TrainingSample]) -> Result<FramePaths, CvaeError> {
    generate_mapped(generator, samples, |i| i)
}

/// The generator's paths for every frame, and for every frame with its scans swapped for
/// [`swap_partner`]'s (velocities kept), in batches of 16.
pub fn generate_with_swaps(
    generator: &Generator,
    samples: &[TrainingSample],
) -> Result<(FramePaths, FramePaths), CvaeError> {
    let n = samples.len();
    Ok((generate_all(generator, samples)?, generate_mapped(generator, samples, |i| swap_partner(i, n))?))
}

/// Frame `i`'s paths from the scans of frame `image_of(i)` and frame `i`'s velocities.
fn generate_mapped(
    generator: &Generator,
    samples: &[TrainingSample],
    image_of: impl Fn(usize) -> usize,
) -> Result<FramePaths, CvaeError> {
    let n = samples.len();
    let mut out = Vec::with_capacity(n);
    for start in (0..n).step_by(16) {
        let idx: Vec<usize> = (start..(start + 16).min(n)).collect();
        let images: Vec<_> = idx.iter().map(|&i| samples[image_of(i)].image.clone()).collect();
        let vels: Vec<&[vltgs_core::Twist2]> = idx.iter().map(|&i| samples[i].velocities.as_slice()).collect();
        out.extend(generator.generate_batch(&images, &vels)?);
    }
    Ok(out)
}

/// Scores a generator on held-out frames, scan sensitivity included.
pub fn evaluate_generator(
    generator: &Generator,
    samples: &[TrainingSample],
    opts: &EvalOptions,
) -> Result<(EvalReport, Vec<Vec<Path2>>), CvaeError> {
    let (paths, swapped) = generate_with_swaps(generator, samples)?;
    Ok((evaluate(&paths, Some(&swapped), samples, opts)?, paths))
}

/// Scores one constant set of paths, given in every frame.
pub fn evaluate_constant(
    paths: &[Path2],
    samples: &[TrainingSample],
    opts: &EvalOptions,
) -> Result<EvalReport, CvaeError> {
    let all = vec![paths.to_vec(); samples.len()];
    evaluate(&all, None, samples, opts)
}

/// The mean of each path index over all frames (the generator's own paths, averaged into one
/// constant answer). Frames with fewer paths are skipped for the missing indices.
pub fn mean_paths(generated: &[Vec<Path2>]) -> Vec<Path2> {
    let k = generated.iter().map(Vec::len).max().unwrap_or(0);
    (0..k)
        .filter_map(|i| {
            let members: Vec<&Path2> = generated.iter().filter_map(|g| g.get(i)).collect();
            let n = members.iter().map(|p| p.len()).min()?;
            let pts = (0..n)
                .map(|j| {
                    let s = members.iter().fold(vltgs_core::Vector2::zeros(), |acc, p| acc + p.points()[j].coords);
                    Point2::from(s / members.len() as f64)
                })
                .collect();
            Path2::new(pts).ok()
        })
        .collect()
}

/// The straight fan (`k` rays of `n` waypoints) with the best coverage on `samples` (ties: fewer
/// contacts), searched over half-angles 10°-90° in 5° steps and lengths 8, 10 and 12 m. Returns
/// the paths, the half-angle (radians) and the length (metres).
pub fn best_straight_fan(
    samples: &[TrainingSample],
    k: usize,
    n: usize,
    opts: &EvalOptions,
) -> Result<(Vec<Path2>, f64, f64), CvaeError> {
    let fields: Vec<DistanceField> = samples.iter().map(|s| DistanceField::from_map(&s.map)).collect();
    let mut best: Option<(f64, f64, Vec<Path2>, f64, f64)> = None;
    for length in [8.0, 10.0, 12.0] {
        for deg in (10..=90).step_by(5) {
            let half = f64::from(deg).to_radians();
            let fan = straight_fan(k, n, length, half);
            let all = vec![fan.clone(); samples.len()];
            let r = evaluate_with_fields(&all, None, samples, &fields, opts)?;
            let better = match &best {
                None => true,
                Some((cov, contact, ..)) => r.coverage > *cov || (r.coverage == *cov && r.obstacle_contact < *contact),
            };
            if better {
                best = Some((r.coverage, r.obstacle_contact, fan, half, length));
            }
        }
    }
    let (_, _, fan, half, length) = best.ok_or(CvaeError::BatchMismatch { frames: samples.len(), velocities: 0 })?;
    Ok((fan, half, length))
}

/// Share of path points (every `step` metres along each path from the robot) within
/// `half_width` of any of `obstacles` (robot-frame points, e.g. the LiDAR returns of a real
/// scan between 0.15 m and 1.0 m above the ground): the obstacle contact of a frame that has
/// no ground-truth map. 0 for no paths.
pub fn point_contact(paths: &[Path2], obstacles: &[Point2], half_width: f64, step: f64) -> f64 {
    let (mut hits, mut probes) = (0usize, 0usize);
    for p in paths {
        for q in arc_points(p, step) {
            probes += 1;
            if obstacles.iter().any(|o| (o - q).norm() < half_width) {
                hits += 1;
            }
        }
    }
    if probes == 0 { 0.0 } else { hits as f64 / probes as f64 }
}

/// The ground height and the obstacle returns of a real scan with no map: the ground is the
/// median `z` of the returns within 5 m horizontally (the sensor frame, level mount assumed);
/// obstacles are the returns between `band_m.0` and `band_m.1` above it and within
/// `max_range_m`, flattened to the ground plane. `None` when no return lies within 5 m.
pub fn lidar_obstacles(
    cloud: &vltgs_core::PointCloud,
    band_m: (f64, f64),
    max_range_m: f64,
) -> Option<(f64, Vec<Point2>)> {
    let horizontal = |p: &vltgs_core::LidarPoint| f64::from(p.x).hypot(f64::from(p.y));
    let finite = |p: &&vltgs_core::LidarPoint| p.x.is_finite() && p.y.is_finite() && p.z.is_finite();
    let mut near: Vec<f64> =
        cloud.points().iter().filter(finite).filter(|p| horizontal(p) < 5.0).map(|p| f64::from(p.z)).collect();
    if near.is_empty() {
        return None;
    }
    near.sort_by(f64::total_cmp);
    let ground = near[near.len() / 2];
    let obstacles = cloud
        .points()
        .iter()
        .filter(finite)
        .filter(|p| horizontal(p) <= max_range_m)
        .filter(|p| {
            let h = f64::from(p.z) - ground;
            h >= band_m.0 && h <= band_m.1
        })
        .map(|p| Point2::new(f64::from(p.x), f64::from(p.y)))
        .collect();
    Some((ground, obstacles))
}

/// Points along a path from the robot's origin (not included) every `step` metres, the path's
/// last point included: where the obstacle contact is probed (the `k`-th point lies `(k + 1)
/// step` metres along the path, the last one at the path's end).
pub fn arc_points(path: &Path2, step: f64) -> Vec<Point2> {
    let mut pts = vec![Point2::origin()];
    pts.extend(path.points().iter().copied());
    let mut out = Vec::new();
    let mut carry = 0.0;
    for w in pts.windows(2) {
        let seg = (w[1] - w[0]).norm();
        let mut s = step - carry;
        while s <= seg {
            out.push(w[0] + (w[1] - w[0]) * (s / seg));
            s += step;
        }
        carry = seg - (s - step);
    }
    if let Some(last) = pts.last().filter(|_| pts.len() > 1)
        && out.last().is_none_or(|q| (q - last).norm() > 1e-9)
    {
        out.push(*last);
    }
    out
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// Mean distance between same-index waypoints of two candidate sets, metres.
fn displacement(a: &[Path2], b: &[Path2]) -> f64 {
    mean(a.iter().zip(b).flat_map(|(p, q)| p.points().iter().zip(q.points()).map(|(u, v)| (u - v).norm())))
}

/// Symmetric mean nearest average-Hausdorff distance between two sets of paths, metres.
fn set_distance(a: &[Path2], b: &[Path2]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let (ax, bx): (Vec<_>, Vec<_>) = (a.iter().map(xy).collect(), b.iter().map(xy).collect());
    let directed = |from: &[Vec<[f64; 2]>], to: &[Vec<[f64; 2]>]| {
        mean(from.iter().map(|p| to.iter().map(|q| average_hausdorff(p, q).0).fold(f64::INFINITY, f64::min)))
    };
    0.5 * (directed(&ax, &bx) + directed(&bx, &ax))
}

fn vertex_hausdorff(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let directed = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        a.iter()
            .map(|p| b.iter().map(|q| (p[0] - q[0]).hypot(p[1] - q[1])).fold(f64::INFINITY, f64::min))
            .fold(0.0, f64::max)
    };
    directed(a, b).max(directed(b, a))
}

/// The straight-line floor: `k` rays of `n` evenly spaced waypoints, `length_m` long, fanned
/// evenly over `±half_angle` radians around the robot's heading (origin excluded).
pub fn straight_fan(k: usize, n: usize, length_m: f64, half_angle: f64) -> Vec<Path2> {
    (0..k)
        .map(|i| {
            let a = if k == 1 { 0.0 } else { -half_angle + 2.0 * half_angle * i as f64 / (k - 1) as f64 };
            let pts = (1..=n).map(|j| {
                let s = length_m * j as f64 / n as f64;
                Point2::new(s * a.cos(), s * a.sin())
            });
            Path2::new(pts.collect()).unwrap_or_default()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RangeImage;
    use vltgs_core::{Pose2, SemanticClass, Twist2};

    fn sample(wall_at_x: Option<usize>) -> TrainingSample {
        let mut map = super::super::dataset::DatasetSpec::default().blank_map().unwrap();
        if let Some(x) = wall_at_x {
            for iy in 0..200 {
                map.set(x, iy, SemanticClass::Building.id());
            }
        }
        let path = straight_fan(1, 16, 10.0, 0.0).remove(0);
        TrainingSample {
            image: RangeImage::new(3, 16, 8, vec![5.0; 3 * 16 * 8]).unwrap(),
            velocities: vec![Twist2::new(0.5, 0.0); 10],
            map,
            paths: vec![path],
            source: super::super::sample::SampleSource {
                scenario: "t".into(),
                seed: 0,
                world_from_robot: Pose2::IDENTITY,
            },
        }
    }

    #[test]
    fn constants_have_no_sensitivity_or_spread_and_walls_count_as_contacts() {
        let samples = vec![sample(None), sample(Some(90))]; // a wall at x = 5 m in the second
        let fan = straight_fan(1, 16, 10.0, 0.0);
        let r = evaluate_constant(&fan, &samples, &EvalOptions::default()).unwrap();
        assert_eq!((r.scan_sensitivity_m, r.spread_m), (0.0, 0.0));
        assert_eq!(r.coverage, 1.0);
        // 40 probes per frame; in the wall frame the 3 probes within 0.34 m of the wall touch it
        assert!(r.obstacle_contact > 0.02 && r.obstacle_contact < 0.1, "{}", r.obstacle_contact);
    }

    #[test]
    fn swapped_paths_give_their_displacement() {
        let samples = vec![sample(None), sample(None)];
        let a = straight_fan(2, 16, 10.0, 0.3);
        let b: Vec<Path2> = a
            .iter()
            .map(|p| Path2::new(p.points().iter().map(|q| q + vltgs_core::Vector2::new(0.0, 1.5)).collect()).unwrap())
            .collect();
        let generated = vec![a.clone(), a];
        let r = evaluate(&generated, Some(&[b.clone(), b]), &samples, &EvalOptions::default()).unwrap();
        assert!((r.scan_sensitivity_m - 1.5).abs() < 1e-9);
    }

    #[test]
    fn the_mean_of_a_constant_is_itself_and_arc_points_are_even() {
        let fan = straight_fan(3, 16, 10.0, 0.5);
        let m = mean_paths(&[fan.clone(), fan.clone()]);
        for (p, q) in m.iter().zip(&fan) {
            assert!(p.points().iter().zip(q.points()).all(|(u, v)| (u - v).norm() < 1e-12));
        }
        let pts = arc_points(&fan[1], 0.25);
        assert_eq!(pts.len(), 40);
        assert!((pts[0] - Point2::new(0.25, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn point_contact_counts_probes_near_points() {
        let fan = straight_fan(1, 16, 10.0, 0.0);
        assert_eq!(point_contact(&fan, &[], 0.34, 0.25), 0.0);
        // one point 0.2 m beside the path at x = 5 m: the probes at 4.75, 5.0 and 5.25 m touch it
        let c = point_contact(&fan, &[Point2::new(5.0, 0.2)], 0.34, 0.25);
        assert!((c - 3.0 / 40.0).abs() < 1e-9, "{c}");
    }

    #[test]
    fn the_best_fan_fits_the_labels() {
        let samples = vec![sample(None)];
        let opts = EvalOptions::default();
        // three rays: the middle one runs along the label whatever the half-angle
        let (fan, half, length) = best_straight_fan(&samples, 3, 16, &opts).unwrap();
        assert!(half > 0.0 && (8.0..=12.0).contains(&length), "{half} {length}");
        assert_eq!(evaluate_constant(&fan, &samples, &opts).unwrap().coverage, 1.0);
    }
}
