//! Goal ordering and numbering: the numbers the VLM reads on the overlay.

use crate::dedup::{DedupConfig, greedy_keep};
use crate::error::{CandidateError, finite};
use vltgs_core::{CandidateId, Path2, Point2};

/// Default cap on the number of candidates drawn: more than ten numbered lines on one camera
/// image stop being legible (and ten is what K = 5 paths × t = 2 generations can give anyway).
pub const DEFAULT_MAX_CANDIDATES: usize = 10;

/// A numbered candidate, as drawn on the overlay and named in the VLM's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The number drawn at the path's end: 0 for the path ending closest to the goal, then
    /// 1, 2, ... without gaps; its position in the shortlist ([`CandidateId::index`]).
    pub id: CandidateId,
    /// Waypoints in the current robot frame (REP-103, metres), origin excluded.
    pub path: Path2,
    /// Distance from the last waypoint to the goal, metres.
    pub goal_distance: f64,
    /// Position of this path in the slice it was ranked from (for [`crate::Pool`]: an index into
    /// its `sources`).
    pub input_index: usize,
}

/// Distance from a path's last waypoint to `goal`, metres.
fn goal_distance(path: &Path2, index: usize, goal: &Point2) -> Result<f64, CandidateError> {
    let last = path.last().ok_or(CandidateError::EmptyPath { index })?;
    finite("distance from a candidate's last waypoint to the goal (m)", (last - goal).norm())
}

fn check_goal(goal: &Point2) -> Result<(), CandidateError> {
    finite("goal x (m)", goal.x)?;
    finite("goal y (m)", goal.y)?;
    Ok(())
}

fn check_cap(max_count: Option<usize>) -> Result<(), CandidateError> {
    if max_count == Some(0) {
        return Err(CandidateError::InvalidConfig { what: "candidate cap", expected: "≥ 1 (or no cap)", value: 0.0 });
    }
    Ok(())
}

/// `(index, goal distance)` of every path, sorted by goal distance; ties keep input order.
fn goal_order(paths: &[Path2], goal: &Point2) -> Result<Vec<(usize, f64)>, CandidateError> {
    check_goal(goal)?;
    let mut order = paths
        .iter()
        .enumerate()
        .map(|(i, p)| Ok((i, goal_distance(p, i, goal)?)))
        .collect::<Result<Vec<_>, CandidateError>>()?;
    // `sort_by` is stable: equal distances keep the order they came in (newest generation first
    // for a pool), so ids never depend on the sort algorithm.
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(order)
}

/// Sorts paths by the distance from their last waypoint to `goal` (current robot frame, metres)
/// and numbers them 0, 1, ... (0 = closest). Ties keep input order. `max_count` keeps only the
/// first that many (`Some(0)` is an error; `None` keeps all).
///
/// This does not deduplicate; [`shortlist`] does both, in the right order.
pub fn order_by_goal(
    paths: Vec<Path2>,
    goal: Point2,
    max_count: Option<usize>,
) -> Result<Vec<Candidate>, CandidateError> {
    check_cap(max_count)?;
    let order = goal_order(&paths, &goal)?;
    let mut slots: Vec<Option<Path2>> = paths.into_iter().map(Some).collect();
    Ok(order
        .into_iter()
        .take(max_count.unwrap_or(usize::MAX))
        .enumerate()
        .map(|(id, (i, goal_distance))| Candidate {
            id: CandidateId::new(id),
            path: slots[i].take().unwrap_or_default(),
            goal_distance,
            input_index: i,
        })
        .collect())
}

/// Settings of [`shortlist`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortlistConfig {
    /// Near-duplicate test (default: vertex-to-segment Hausdorff, d_t = 1 m).
    pub dedup: DedupConfig,
    /// At most this many candidates (default 10, for legibility); `None` for no cap.
    pub max_count: Option<usize>,
}

impl Default for ShortlistConfig {
    fn default() -> Self {
        Self { dedup: DedupConfig::default(), max_count: Some(DEFAULT_MAX_CANDIDATES) }
    }
}

/// The paper's `M(C)` before projection: sorts `paths` by goal distance, drops near-duplicates
/// greedily in that order (so the member of a group that ends closest to the goal survives),
/// keeps at most `max_count` and numbers the rest 0, 1, ... in goal order.
///
/// `goal` is in the same frame as the paths (the current robot frame), metres. The result is
/// empty exactly when `paths` is. Capping happens after dedup: a cap never costs a distinct
/// candidate its place to a near-duplicate.
pub fn shortlist(paths: &[Path2], goal: Point2, config: &ShortlistConfig) -> Result<Vec<Candidate>, CandidateError> {
    check_cap(config.max_count)?;
    config.dedup.validate()?;
    let order = goal_order(paths, &goal)?;
    let indices: Vec<usize> = order.iter().map(|&(i, _)| i).collect();
    let kept = greedy_keep(paths, &indices, &config.dedup, config.max_count)?;
    let mut distance = vec![0.0; paths.len()];
    for &(i, d) in &order {
        distance[i] = d;
    }
    Ok(kept
        .into_iter()
        .enumerate()
        .map(|(id, i)| Candidate {
            id: CandidateId::new(id),
            path: paths[i].clone(),
            goal_distance: distance[i],
            input_index: i,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn end_at(x: f64, y: f64) -> Path2 {
        Path2::from_xy(&[(x / 2.0, y / 2.0), (x, y)]).unwrap()
    }

    #[test]
    fn numbers_by_goal_distance() {
        let goal = Point2::new(10.0, 0.0);
        let paths = vec![end_at(5.0, 5.0), end_at(9.0, 0.0), end_at(0.0, -10.0)];
        let c = order_by_goal(paths.clone(), goal, None).unwrap();
        assert_eq!(c.iter().map(|c| c.input_index).collect::<Vec<_>>(), vec![1, 0, 2]);
        assert_eq!(c.iter().map(|c| c.id.index()).collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(c[0].goal_distance, 1.0);
        assert!((c[1].goal_distance - 50f64.sqrt()).abs() < 1e-12);
        assert_eq!(c[0].path, paths[1]);
        let capped = order_by_goal(paths, goal, Some(2)).unwrap();
        assert_eq!(capped.len(), 2);
        assert_eq!(capped[1].input_index, 0);
    }

    #[test]
    fn ties_keep_input_order() {
        let goal = Point2::new(0.0, 0.0);
        // Four paths ending on the unit circle, and one nearer.
        let paths = vec![end_at(1.0, 0.0), end_at(0.0, 1.0), end_at(0.5, 0.0), end_at(-1.0, 0.0), end_at(0.0, -1.0)];
        let c = order_by_goal(paths, goal, None).unwrap();
        assert_eq!(c.iter().map(|c| c.input_index).collect::<Vec<_>>(), vec![2, 0, 1, 3, 4]);
    }

    #[test]
    fn shortlist_keeps_the_closest_of_a_group_and_caps_after_dedup() {
        let goal = Point2::new(10.0, 0.0);
        // 0 and 1 are near-duplicates (0.2 m apart); 1 ends closer to the goal.
        let paths = vec![end_at(10.0, 2.2), end_at(10.0, 2.0), end_at(10.0, -4.0), end_at(10.0, 6.0)];
        let c = shortlist(&paths, goal, &ShortlistConfig::default()).unwrap();
        assert_eq!(c.iter().map(|c| c.input_index).collect::<Vec<_>>(), vec![1, 2, 3]);
        assert_eq!(c.iter().map(|c| c.id.index()).collect::<Vec<_>>(), vec![0, 1, 2]);
        let cfg = ShortlistConfig { max_count: Some(2), ..ShortlistConfig::default() };
        let c = shortlist(&paths, goal, &cfg).unwrap();
        assert_eq!(c.iter().map(|c| c.input_index).collect::<Vec<_>>(), vec![1, 2]);
    }

    #[test]
    fn rejects_bad_input() {
        let ok = vec![end_at(1.0, 0.0)];
        let goal = Point2::new(1.0, 1.0);
        assert!(matches!(
            order_by_goal(ok.clone(), Point2::new(f64::NAN, 0.0), None),
            Err(CandidateError::NonFinite { .. })
        ));
        assert!(matches!(order_by_goal(ok.clone(), goal, Some(0)), Err(CandidateError::InvalidConfig { .. })));
        assert!(matches!(
            order_by_goal(vec![end_at(1.0, 0.0), Path2::empty()], goal, None),
            Err(CandidateError::EmptyPath { index: 1 })
        ));
        let huge = vec![Path2::from_xy(&[(f64::MAX, f64::MAX)]).unwrap()];
        assert!(matches!(order_by_goal(huge, goal, None), Err(CandidateError::NonFinite { .. })));
        let cfg = ShortlistConfig { max_count: Some(0), ..ShortlistConfig::default() };
        assert!(shortlist(&ok, goal, &cfg).is_err());
        assert!(shortlist(&[Path2::empty()], goal, &ShortlistConfig::default()).is_err());
        assert!(shortlist(&[], goal, &ShortlistConfig::default()).unwrap().is_empty());
        assert!(order_by_goal(vec![], goal, None).unwrap().is_empty());
    }
}
