//! Validation figures for a generator on held-out frames, and the floors to compare against.

use vltgs_core::{Path2, Point2};

use super::loss::{average_hausdorff, xy};
use super::sample::TrainingSample;
use crate::CvaeError;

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
}

/// Scores `generated[i]` (the paths for frame `i`) against `samples[i]`. `coverage_threshold_m`
/// is the average Hausdorff distance under which a ground-truth path counts as covered (the
/// issue's 1.0 m).
pub fn evaluate(
    generated: &[Vec<Path2>],
    samples: &[TrainingSample],
    coverage_threshold_m: f64,
) -> Result<EvalReport, CvaeError> {
    if generated.len() != samples.len() || samples.is_empty() {
        return Err(CvaeError::BatchMismatch { frames: samples.len(), velocities: generated.len() });
    }
    let (mut on, mut waypoints, mut covered, mut truths, mut matched) = (0usize, 0usize, 0usize, 0usize, 0.0);
    let (mut div_sum, mut div_frames) = (0.0, 0usize);
    for (paths, sample) in generated.iter().zip(samples) {
        for p in paths {
            waypoints += p.len();
            on += p.points().iter().filter(|q| sample.map.is_traversable(q)).count();
        }
        let gen_xy: Vec<Vec<[f64; 2]>> = paths.iter().map(xy).collect();
        for truth in &sample.paths {
            let g = xy(truth);
            let best = gen_xy.iter().map(|p| average_hausdorff(&g, p).0).fold(f64::INFINITY, f64::min);
            truths += 1;
            matched += best;
            if best <= coverage_threshold_m {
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
    let ratio = |a: f64, b: usize| if b == 0 { 0.0 } else { a / b as f64 };
    Ok(EvalReport {
        frames: samples.len(),
        truth_paths: truths,
        traversability: ratio(on as f64, waypoints),
        coverage: ratio(covered as f64, truths),
        matched_distance_m: ratio(matched, truths),
        diversity_m: ratio(div_sum, div_frames),
    })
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
