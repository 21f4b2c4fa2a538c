//! Invariants of pooling, dedup and numbering (issue 6), checked on random inputs.
//!
//! The Hausdorff oracle here is an independent brute-force vertex-to-segment computation, so
//! that dedup (bounding boxes + `hausdorff_exceeds`) is checked against a second method; it is
//! itself cross-checked with `vltgs_metrics::hausdorff_segment`.

use proptest::prelude::*;
use vltgs_candidates::{
    BufferConfig, CandidateBuffer, DedupConfig, HausdorffKind, ShortlistConfig, dedup, dedup_indices, order_by_goal,
    shortlist,
};
use vltgs_core::{Path2, Point2, Pose2};

fn seg_dist(p: Point2, a: Point2, b: Point2) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 == 0.0 { 0.0 } else { ((p - a).dot(&ab) / l2).clamp(0.0, 1.0) };
    (p - (a + ab * t)).norm()
}

fn directed(a: &Path2, b: &Path2) -> f64 {
    let bp = b.points();
    a.points()
        .iter()
        .map(|&p| {
            if bp.len() == 1 {
                (p - bp[0]).norm()
            } else {
                bp.windows(2).map(|w| seg_dist(p, w[0], w[1])).fold(f64::INFINITY, f64::min)
            }
        })
        .fold(0.0, f64::max)
}

fn oracle(a: &Path2, b: &Path2) -> f64 {
    directed(a, b).max(directed(b, a))
}

/// A CVAE-like path: `n` waypoints fanning out from the origin with random heading, curvature
/// and spacing, so that near-duplicates and distinct paths both occur.
fn cvae_path() -> impl Strategy<Value = Path2> {
    (-0.8..0.8f64, -0.15..0.15f64, 0.3..0.8f64, 1usize..17).prop_map(|(heading, curvature, step, n)| {
        let mut pts = Vec::with_capacity(n);
        let (mut x, mut y, mut h) = (0.0f64, 0.0f64, heading);
        for _ in 0..n {
            x += step * h.cos();
            y += step * h.sin();
            h += curvature * step;
            pts.push(Point2::new(x, y));
        }
        Path2::new(pts).unwrap()
    })
}

fn paths(max: usize) -> impl Strategy<Value = Vec<Path2>> {
    prop::collection::vec(cvae_path(), 0..max)
}

fn pose() -> impl Strategy<Value = Pose2> {
    (-20.0..20.0f64, -20.0..20.0f64, -4.0..4.0f64).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}

fn goal() -> impl Strategy<Value = Point2> {
    (-30.0..30.0f64, -30.0..30.0f64).prop_map(|(x, y)| Point2::new(x, y))
}

/// True when some pair's distance is so close to `d_t` that rounding could flip the decision.
fn near_threshold(paths: &[Path2], d_t: f64) -> bool {
    paths.iter().enumerate().any(|(i, a)| paths[..i].iter().any(|b| (oracle(a, b) - d_t).abs() < 1e-9))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn oracle_matches_metrics(a in cvae_path(), b in cvae_path()) {
        let m = vltgs_metrics::hausdorff_segment(&a, &b).unwrap();
        prop_assert!((oracle(&a, &b) - m).abs() < 1e-9);
    }

    #[test]
    fn kept_are_pairwise_apart_and_dropped_are_covered(ps in paths(14), d_t in 0.0..3.0f64) {
        prop_assume!(!near_threshold(&ps, d_t));
        let kept = dedup_indices(&ps, &DedupConfig::with_threshold(d_t)).unwrap();
        prop_assert!(kept.windows(2).all(|w| w[0] < w[1]));
        for (n, &i) in kept.iter().enumerate() {
            for &j in &kept[..n] {
                prop_assert!(oracle(&ps[i], &ps[j]) > d_t, "kept {i} and {j} are within d_t");
            }
        }
        for i in (0..ps.len()).filter(|i| !kept.contains(i)) {
            // Covered by a kept path that came before it (greedy order).
            prop_assert!(kept.iter().any(|&k| k < i && oracle(&ps[i], &ps[k]) <= d_t), "dropped {i} is uncovered");
        }
    }

    #[test]
    fn dedup_matches_brute_force_greedy(ps in paths(14), d_t in 0.0..3.0f64) {
        prop_assume!(!near_threshold(&ps, d_t));
        let mut expected: Vec<usize> = Vec::new();
        for i in 0..ps.len() {
            if expected.iter().all(|&k| oracle(&ps[i], &ps[k]) > d_t) {
                expected.push(i);
            }
        }
        prop_assert_eq!(dedup_indices(&ps, &DedupConfig::with_threshold(d_t)).unwrap(), expected);
    }

    #[test]
    fn dedup_is_idempotent(ps in paths(14), d_t in 0.0..3.0f64) {
        let once = dedup(&ps, d_t).unwrap();
        prop_assert_eq!(dedup(&once, d_t).unwrap(), once);
    }

    #[test]
    fn vertex_convention_keeps_pairs_apart(ps in paths(10), d_t in 0.0..3.0f64) {
        let cfg = DedupConfig { threshold_m: d_t, kind: HausdorffKind::Vertex };
        let kept = dedup_indices(&ps, &cfg).unwrap();
        for (n, &i) in kept.iter().enumerate() {
            for &j in &kept[..n] {
                prop_assert!(vltgs_metrics::hausdorff_vertex(&ps[i], &ps[j]).unwrap() > d_t);
            }
        }
    }

    #[test]
    fn ids_and_goal_distances_are_ordered(ps in paths(14), g in goal(), cap in prop::option::of(1usize..12)) {
        let ranked = order_by_goal(ps.clone(), g, cap).unwrap();
        prop_assert_eq!(ranked.len(), cap.map_or(ps.len(), |c| c.min(ps.len())));
        for (n, c) in ranked.iter().enumerate() {
            prop_assert_eq!(c.id.index(), n);
            prop_assert_eq!(&c.path, &ps[c.input_index]);
            prop_assert_eq!(c.goal_distance, (c.path.last().unwrap() - g).norm());
        }
        for w in ranked.windows(2) {
            prop_assert!(w[0].goal_distance <= w[1].goal_distance);
            if w[0].goal_distance == w[1].goal_distance {
                prop_assert!(w[0].input_index < w[1].input_index, "ties keep input order");
            }
        }
    }

    #[test]
    fn shortlist_is_dedup_of_goal_order_then_cap(ps in paths(14), g in goal(), d_t in 0.0..3.0f64,
                                                 cap in prop::option::of(1usize..12)) {
        prop_assume!(!near_threshold(&ps, d_t));
        let cfg = ShortlistConfig { dedup: DedupConfig::with_threshold(d_t), max_count: cap };
        let short = shortlist(&ps, g, &cfg).unwrap();
        let ordered: Vec<Path2> = order_by_goal(ps.clone(), g, None).unwrap().into_iter().map(|c| c.path).collect();
        let mut expected = dedup(&ordered, d_t).unwrap();
        if let Some(c) = cap {
            expected.truncate(c);
        }
        prop_assert_eq!(short.iter().map(|c| c.path.clone()).collect::<Vec<_>>(), expected);
        for (n, c) in short.iter().enumerate() {
            prop_assert_eq!(c.id.index(), n);
            prop_assert_eq!(&c.path, &ps[c.input_index]);
        }
        prop_assert!(short.windows(2).all(|w| w[0].goal_distance <= w[1].goal_distance));
        prop_assert_eq!(short.is_empty(), ps.is_empty());
        if cap.is_none() {
            for (i, p) in ps.iter().enumerate().filter(|(i, _)| short.iter().all(|c| c.input_index != *i)) {
                let own = (p.last().unwrap() - g).norm();
                prop_assert!(
                    short.iter().any(|c| c.goal_distance <= own && oracle(p, &c.path) <= d_t),
                    "dropped {i} has no kept near-twin at least as close to the goal"
                );
            }
        }
    }

    #[test]
    fn pooling_without_motion_is_concatenation(gens in prop::collection::vec(paths(6), 1..4), p in pose(),
                                               t in 1usize..4) {
        let mut buf = CandidateBuffer::new(BufferConfig { generations: t, ..BufferConfig::default() }).unwrap();
        for (k, g) in gens.iter().enumerate() {
            buf.push(k as f64, p, g.clone()).unwrap();
        }
        let pool = buf.candidates(gens.len() as f64, &p).unwrap();
        // Newest first, the last t generations, each in CVAE order.
        let expected: Vec<Path2> = gens.iter().rev().take(t).flatten().cloned().collect();
        prop_assert_eq!(&pool.paths, &expected);
        let mut n = 0;
        for (age, g) in gens.iter().rev().take(t).enumerate() {
            for index in 0..g.len() {
                prop_assert_eq!(pool.sources[n].generation, age);
                prop_assert_eq!(pool.sources[n].index, index);
                n += 1;
            }
        }
    }

    #[test]
    fn rotating_in_place_rotates_old_candidates(old in paths(6), p in pose(), turn in -3.1..3.1f64,
                                                trim in any::<bool>()) {
        let mut buf = CandidateBuffer::new(BufferConfig { trim_passed: trim, ..BufferConfig::default() }).unwrap();
        buf.push(0.0, p, old.clone()).unwrap();
        let world_from_current = p * Pose2::new(0.0, 0.0, turn);
        let pool = buf.candidates(1.0, &world_from_current).unwrap();
        // Nothing was driven past, so nothing is trimmed; every point turns by -turn.
        prop_assert_eq!(pool.len(), old.len());
        let (s, c) = (-turn).sin_cos();
        for (moved, original) in pool.paths.iter().zip(&old) {
            prop_assert_eq!(moved.len(), original.len());
            for (m, o) in moved.points().iter().zip(original.points()) {
                let expected = Point2::new(c * o.x - s * o.y, s * o.x + c * o.y);
                prop_assert!((m - expected).norm() < 1e-9, "{m} vs {expected}");
            }
        }
    }

    #[test]
    fn pooled_points_stay_put_in_the_world(old in paths(6), past in pose(), current in pose()) {
        let mut buf = CandidateBuffer::new(BufferConfig { trim_passed: false, ..BufferConfig::default() }).unwrap();
        buf.push(0.0, past, old.clone()).unwrap();
        let pool = buf.candidates(0.5, &current).unwrap();
        prop_assert_eq!(pool.len(), old.len());
        for (moved, original) in pool.paths.iter().zip(&old) {
            for (m, o) in moved.points().iter().zip(original.points()) {
                prop_assert!((current * *m - past * *o).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn trimming_keeps_a_suffix_in_the_world(old in paths(6), past in pose(), current in pose()) {
        let mut buf = CandidateBuffer::default();
        buf.push(0.0, past, old.clone()).unwrap();
        let pool = buf.candidates(0.5, &current).unwrap();
        prop_assert!(pool.len() <= old.len());
        for (moved, source) in pool.paths.iter().zip(&pool.sources) {
            let original = &old[source.index];
            prop_assert!(!moved.is_empty() && moved.len() <= original.len());
            // The kept waypoints are the original's last ones, moved rigidly.
            let skip = original.len() - moved.len();
            for (m, o) in moved.points().iter().zip(&original.points()[skip..]) {
                prop_assert!((current * *m - past * *o).norm() < 1e-9);
            }
        }
    }
}

#[test]
fn empty_in_empty_out() {
    let g = Point2::new(5.0, 0.0);
    assert!(dedup(&[], 1.0).unwrap().is_empty());
    assert!(dedup_indices(&[], &DedupConfig::default()).unwrap().is_empty());
    assert!(order_by_goal(vec![], g, Some(3)).unwrap().is_empty());
    assert!(shortlist(&[], g, &ShortlistConfig::default()).unwrap().is_empty());
    let mut buf = CandidateBuffer::default();
    assert!(buf.candidates(0.0, &Pose2::IDENTITY).unwrap().is_empty());
    buf.push(0.0, Pose2::IDENTITY, vec![]).unwrap();
    assert!(buf.candidates(0.0, &Pose2::new(1.0, 2.0, 0.3)).unwrap().is_empty());
}

/// The paper's symmetric rule once poses are compensated (see the crate docs): an old twin ends
/// short by the distance driven, so it survives dedup once that exceeds d_t.
#[test]
fn twins_survive_when_driven_farther_than_d_t() {
    let straight = Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64, 0.0)).collect()).unwrap();
    let goal = Point2::new(30.0, 0.0);
    for (driven, expected) in [(0.8, 1), (1.5, 2)] {
        let mut buf = CandidateBuffer::default();
        buf.push(0.0, Pose2::IDENTITY, vec![straight.clone()]).unwrap();
        let now = Pose2::new(driven, 0.0, 0.0);
        buf.push(2.0, now, vec![straight.clone()]).unwrap();
        let pool = buf.candidates(2.0, &now).unwrap();
        let numbered = pool.shortlist(goal, &ShortlistConfig::default()).unwrap();
        assert_eq!(numbered.len(), expected, "driven {driven} m");
        // The newer twin reaches farther, so it is number 0.
        assert_eq!(pool.sources[numbered[0].input_index].generation, 0);
    }
}
