//! Tests of the waypoint losses: values, gradients against finite differences.

use super::*;
use vltgs_core::{ClassTable, GridMap, Pose2, SemanticClass};

fn field() -> DistanceField {
    // 20 x 20 m, a 2 m block at (8..10, -1..1).
    let (w, h) = (200, 200);
    let mut cells = vec![SemanticClass::Sidewalk.id(); w * h];
    for iy in 90..110 {
        for ix in 120..140 {
            cells[iy * w + ix] = SemanticClass::Obstacle.id();
        }
    }
    let map = GridMap::from_cells(0.1, Pose2::new(-4.0, -10.0, 0.0), w, h, cells, ClassTable::geometric()).unwrap();
    DistanceField::from_map(&map)
}

fn line(k: f64, n: usize) -> Vec<[f64; 2]> {
    (1..=n).map(|i| [i as f64 * 0.6, k * i as f64 * 0.1]).collect()
}

#[test]
fn gradients_match_finite_differences() {
    let f = field();
    let w = LossWeights::default();
    let generated: Vec<Vec<[f64; 2]>> = [-2.0, -0.7, 0.3, 1.1, 2.5].iter().map(|k| line(*k, 16)).collect();
    // Not mirror images of each other: equal matched distances would tie the max, where the
    // loss has no derivative.
    let truth = vec![line(0.9, 16), line(-1.6, 16)];
    let probes = [(0, 3, 0), (1, 15, 1), (2, 7, 0), (3, 10, 1), (4, 0, 0), (2, 15, 1)];
    assert_gradients_match(&generated, &truth, &f, &w, &probes);
}

/// Central finite differences of the weighted loss against the analytic gradient at the
/// `(path, step, axis)` probes.
fn assert_gradients_match(
    generated: &[Vec<[f64; 2]>],
    truth: &[Vec<[f64; 2]>],
    f: &DistanceField,
    w: &LossWeights,
    probes: &[(usize, usize, usize)],
) {
    let (_, grad) = waypoint_losses(generated, truth, f, w);
    let total = |g: &[Vec<[f64; 2]>]| waypoint_losses(g, truth, f, w).0.weighted(w);
    let e = 1e-6;
    for &(k, j, c) in probes {
        let mut plus = generated.to_vec();
        plus[k][j][c] += e;
        let mut minus = generated.to_vec();
        minus[k][j][c] -= e;
        let num = (total(&plus) - total(&minus)) / (2.0 * e);
        let ana = grad[k][j][c];
        assert!((num - ana).abs() <= 1e-3 * (1.0 + num.abs()), "path {k} step {j} axis {c}: {num} vs {ana}");
    }
}

#[test]
fn penalty_is_continuous_and_pushes_out_of_obstacles() {
    let (a, _) = traversability_penalty(TRAVERSABILITY_KNEE_M - 1e-9);
    let (b, _) = traversability_penalty(TRAVERSABILITY_KNEE_M + 1e-9);
    assert!((a - b).abs() < 1e-6);
    let (inside, slope) = traversability_penalty(-0.3);
    assert!(inside > a && slope < 0.0);
    assert_eq!(traversability_penalty(2.0).1, 0.0);
}

#[test]
fn average_hausdorff_of_identical_paths_is_zero_and_symmetric() {
    let a = line(0.5, 16);
    let b = line(-0.5, 16);
    assert!(average_hausdorff(&a, &a).0 < 1e-12);
    assert!((average_hausdorff(&a, &b).0 - average_hausdorff(&b, &a).0).abs() < 1e-12);
}

#[test]
fn contact_gradients_match_finite_differences_between_waypoints() {
    let f = field();
    let w = LossWeights { contact: 1e3, ..LossWeights::default() };
    // Waypoints 1.2 m apart straddle the block's corner at (8, 1): the waypoints sit clear
    // of it while the segment between them passes within the margin.
    let near: Vec<[f64; 2]> = (1..=8).map(|i| [i as f64 * 1.2, 1.3 + 0.02 * i as f64]).collect();
    let generated = vec![near.clone(), line(2.5, 16)];
    let truth = vec![line(0.9, 16)];
    let (t, _) = waypoint_losses(&generated, &truth, &f, &w);
    assert!(t.contact > 0.0);
    assert_gradients_match(&generated, &truth, &f, &w, &[(0, 5, 1), (0, 6, 1), (0, 6, 0), (0, 0, 1)]);
    // Off by default: the terms of earlier runs are unchanged.
    let (t0, _) = waypoint_losses(&generated, &truth, &f, &LossWeights::default());
    assert_eq!(t0.contact, 0.0);
}

#[test]
fn contact_penalty_is_zero_beyond_the_margin_and_grows_inside() {
    assert_eq!(contact_penalty(CONTACT_MARGIN_M + 0.01), (0.0, 0.0));
    let (a, da) = contact_penalty(0.3);
    let (b, db) = contact_penalty(-0.1);
    assert!(a > 0.0 && b > a && da < 0.0 && db < da);
}

#[test]
fn diversity_pushes_an_unmatched_twin_away() {
    let f = field();
    let w = LossWeights {
        coverage: 0.0,
        coverage_end: 0.0,
        traversability_mean: 0.0,
        traversability_max: 0.0,
        ..LossWeights::default()
    };
    let a = line(0.0, 16);
    let mut b = a.clone();
    for p in &mut b {
        p[1] += 0.2;
    }
    let (t, grad) = waypoint_losses(&[a.clone(), b], &[a], &f, &w);
    assert!(t.diversity > 0.5);
    // descending the gradient moves path 1 further left (+y), away from path 0
    assert!(grad[1].iter().all(|g| g[1] < 0.0));
}

#[test]
fn unmatched_paths_are_pulled_to_their_nearest_label_and_gradients_match() {
    let f = field();
    let w = LossWeights { unmatched: 50.0, ..LossWeights::default() };
    // Two labels, five paths: three are nobody's nearest.
    let generated: Vec<Vec<[f64; 2]>> = [-2.0, -0.7, 0.3, 1.1, 2.5].iter().map(|k| line(*k, 16)).collect();
    let truth = vec![line(0.9, 16), line(-1.6, 16)];
    let (t, grad) = waypoint_losses(&generated, &truth, &f, &w);
    assert!(t.unmatched > 0.1, "{}", t.unmatched);
    assert_gradients_match(&generated, &truth, &f, &w, &[(1, 8, 1), (2, 15, 1), (4, 12, 0), (4, 15, 1)]);
    // Path 4 (bearing +2.5) is unmatched; its nearest label is 0.9: descending pulls it right (−y).
    let (_, grad_off) = waypoint_losses(&generated, &truth, &f, &LossWeights::default());
    assert!(grad[4][15][1] > grad_off[4][15][1]);
    // Off by default: the terms of earlier runs are unchanged.
    let (t0, _) = waypoint_losses(&generated, &truth, &f, &LossWeights::default());
    assert_eq!(t0.unmatched, 0.0);
}

#[test]
fn repair_pulls_a_path_off_the_block_towards_its_cleared_self() {
    let f = field();
    let w = LossWeights { repair: 100.0, ..LossWeights::default() };
    // Straight through the block at (8..10, -1..1) and on to 12 m: the step takes it round.
    let through: Vec<[f64; 2]> = (1..=16).map(|i| [i as f64 * 0.75, 0.0]).collect();
    let clear = line(2.5, 16);
    let (t, grad) = waypoint_losses(&[through.clone(), clear.clone()], std::slice::from_ref(&clear), &f, &w);
    assert!(t.repair > 0.0);
    let (_, grad_off) = waypoint_losses(&[through.clone(), clear], &[line(2.5, 16)], &f, &LossWeights::default());
    // The clear path is left alone; the one through the block gets a lateral pull.
    assert!(grad[1].iter().zip(&grad_off[1]).all(|(a, b)| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12));
    assert!(grad[0].iter().zip(&grad_off[0]).any(|(a, b)| (a[1] - b[1]).abs() > 1e-3));
    let (t0, _) = waypoint_losses(&[through], &[line(2.5, 16)], &f, &LossWeights::default());
    assert_eq!(t0.repair, 0.0);
}
