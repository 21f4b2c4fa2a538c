//! How one chosen path is judged against the ground truth, and the ground-truth oracle: the one
//! scoring of `vltgs demo`, `vltgs bench-nav` and `vltgs vlm-eval`.
//!
//! # Same arc length for both metrics
//! A candidate (about 8 m) and the reference path (to the goal, 15-30 m) differ in length, and
//! so do the paths of different methods (CoNVOI's two segments, PIVOT's 5-15 m lines). Both
//! paths get the robot's origin prepended (paths here exclude it, and the first segment is part
//! of what the robot drives), then both are cut to the shorter of the two arc lengths with
//! [`truncate`]. On those two equal-length prefixes:
//! - **traversability** is the paper's waypoint fraction, on [`SCORE_SAMPLES`] waypoints spaced
//!   evenly by arc length along the candidate's prefix (origin excluded), looked up in the
//!   semantic ground-truth map (outside the map counts as not traversable). Even spacing makes
//!   the number comparable between methods whose own waypoint counts differ (2 for CoNVOI, 16
//!   for MTG);
//! - **Fréchet distance** is the continuous (Alt & Godau) distance between the two prefixes.
//!
//! # The oracle
//! [`oracle_pick`] ranks candidates by exactly these numbers: the highest traversability, ties
//! to the lowest Fréchet distance, then to the lowest index (for goal-ordered candidates, the
//! one closer to the goal). It reads the ground truth, so it is a ceiling of what a selector
//! can reach with those candidates, never a method.

use serde::{Deserialize, Serialize};
use vltgs_core::{GridMap, Path2, Point2};

use crate::{MetricsError, frechet, resample, truncate};

/// Waypoints per scored path (evenly spaced by arc length, robot origin excluded).
pub const SCORE_SAMPLES: usize = 32;

/// The two metrics of one path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathScore {
    /// Fraction 0..1 of the sampled waypoints on semantically traversable ground.
    pub traversability: f64,
    /// Continuous Fréchet distance to the reference prefix, metres.
    pub frechet_m: f64,
    /// The common arc length both were cut to, metres.
    pub compared_length_m: f64,
}

fn zero_length(what: &'static str) -> MetricsError {
    MetricsError::InvalidParameter { what, expected: "longer than zero from the robot", value: 0.0 }
}

fn with_origin(path: &Path2, which: &'static str) -> Result<Path2, MetricsError> {
    if path.is_empty() {
        return Err(MetricsError::EmptyPath { which });
    }
    Ok(path.with_start(Point2::origin()))
}

/// The semantic traversability of `path` (robot frame, origin excluded) over its first
/// `length_m` metres from the robot: the traversability half of [`score_path`].
pub fn traversability_over(path: &Path2, length_m: f64, map: &GridMap) -> Result<f64, MetricsError> {
    let a = with_origin(path, "candidate")?;
    let cut = truncate(&a, length_m.min(a.length()))?;
    if cut.length() <= 1e-9 {
        return Err(zero_length("candidate path length"));
    }
    let samples = resample(&cut, SCORE_SAMPLES + 1)?;
    let ok = samples.points()[1..].iter().filter(|p| map.is_traversable(p)).count();
    Ok(ok as f64 / SCORE_SAMPLES as f64)
}

/// Scores `path` against the `reference` path on the semantic `map` (all in the robot frame,
/// paths without the robot's origin), over the same arc length (see the module docs).
///
/// ```
/// use vltgs_core::{ClassTable, GridMap, Path2, Pose2, SemanticClass};
/// // 20 m of sidewalk ahead, 1 m either side of the x axis; grass elsewhere.
/// let mut map = GridMap::filled(0.1, Pose2::new(0.0, -5.0, 0.0), 200, 100, SemanticClass::Grass.id(), ClassTable::semantic())?;
/// for ix in 0..200 { for iy in 40..60 { map.set(ix, iy, SemanticClass::Sidewalk.id()); } }
/// let reference = Path2::from_xy(&[(10.0, 0.0), (20.0, 0.0)])?;
/// let straight = Path2::from_xy(&[(5.0, 0.0), (10.0, 0.0)])?;
/// let s = vltgs_metrics::score_path(&straight, &reference, &map)?;
/// assert_eq!((s.traversability, s.frechet_m, s.compared_length_m), (1.0, 0.0, 10.0));
/// let veer = Path2::from_xy(&[(8.0, 6.0)])?; // 10 m long, mostly on grass
/// let v = vltgs_metrics::score_path(&veer, &reference, &map)?;
/// assert!(v.traversability < 0.3 && v.frechet_m > 3.0);
/// // the oracle takes the straight one
/// assert_eq!(vltgs_metrics::oracle_pick(&[veer, straight], &reference, &map)?, Some(1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn score_path(path: &Path2, reference: &Path2, map: &GridMap) -> Result<PathScore, MetricsError> {
    let a = with_origin(path, "candidate")?;
    let r = with_origin(reference, "reference")?;
    let length = a.length().min(r.length());
    if length.is_nan() || length <= 1e-9 {
        return Err(zero_length(if a.length() <= 1e-9 { "candidate path length" } else { "reference path length" }));
    }
    let traversability = traversability_over(path, length, map)?;
    let frechet_m = frechet(&truncate(&a, length)?, &truncate(&r, length)?)?;
    Ok(PathScore { traversability, frechet_m, compared_length_m: length })
}

/// The score of a robot that stops instead of driving a path (a method that failed on a
/// frame): no traversable waypoint (the empty path has none), and the Fréchet distance from
/// the robot's position to the reference cut to `horizon_m` from the robot (for a straight
/// reference, its length).
pub fn stopped_score(reference: &Path2, horizon_m: f64) -> Result<PathScore, MetricsError> {
    if !(horizon_m > 0.0 && horizon_m.is_finite()) {
        return Err(MetricsError::InvalidParameter {
            what: "stop horizon (m)",
            expected: "finite and > 0",
            value: horizon_m,
        });
    }
    let r = with_origin(reference, "reference")?;
    let length = horizon_m.min(r.length());
    let here = Path2::new(vec![Point2::origin()]).map_err(|_| MetricsError::EmptyPath { which: "stop" })?;
    let frechet_m = frechet(&here, &truncate(&r, length)?)?;
    Ok(PathScore { traversability: 0.0, frechet_m, compared_length_m: length })
}

/// The ground-truth oracle: the index of the best of `candidates` by [`score_path`] (highest
/// traversability, then lowest Fréchet distance, then lowest index), `None` for no candidate.
pub fn oracle_pick(candidates: &[Path2], reference: &Path2, map: &GridMap) -> Result<Option<usize>, MetricsError> {
    let mut best: Option<(usize, PathScore)> = None;
    for (k, p) in candidates.iter().enumerate() {
        let s = score_path(p, reference, map)?;
        let better = match &best {
            None => true,
            Some((_, b)) => {
                s.traversability > b.traversability + 1e-12
                    || ((s.traversability - b.traversability).abs() <= 1e-12 && s.frechet_m < b.frechet_m - 1e-12)
            }
        };
        if better {
            best = Some((k, s));
        }
    }
    Ok(best.map(|(k, _)| k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2, SemanticClass};

    fn sidewalk() -> GridMap {
        GridMap::filled(0.1, Pose2::new(0.0, -5.0, 0.0), 100, 100, SemanticClass::Sidewalk.id(), ClassTable::semantic())
            .unwrap()
    }

    #[test]
    fn scoring_refuses_empty_and_zero_length_paths() {
        let map = sidewalk();
        let r = Path2::from_xy(&[(5.0, 0.0)]).unwrap();
        assert!(score_path(&Path2::empty(), &r, &map).is_err());
        assert!(score_path(&Path2::from_xy(&[(0.0, 0.0)]).unwrap(), &r, &map).is_err());
        // a longer candidate is cut to the reference's 5 m; beyond the map does not count
        let long = Path2::from_xy(&[(20.0, 0.0)]).unwrap();
        let s = score_path(&long, &r, &map).unwrap();
        assert_eq!((s.traversability, s.compared_length_m), (1.0, 5.0));
        assert!(traversability_over(&long, 20.0, &map).unwrap() < 0.6);
    }

    #[test]
    fn a_stop_scores_zero_and_the_reference_length() {
        let r = Path2::from_xy(&[(5.0, 0.0), (20.0, 0.0)]).unwrap();
        let s = stopped_score(&r, 10.0).unwrap();
        assert_eq!(s.traversability, 0.0);
        assert!((s.frechet_m - 10.0).abs() < 1e-9 && s.compared_length_m == 10.0, "{s:?}");
        // a reference shorter than the horizon is taken whole
        assert!((stopped_score(&Path2::from_xy(&[(3.0, 4.0)]).unwrap(), 10.0).unwrap().frechet_m - 5.0).abs() < 1e-9);
        assert!(stopped_score(&r, 0.0).is_err());
    }

    #[test]
    fn the_oracle_breaks_ties_by_frechet_then_by_index() {
        let map = sidewalk();
        let r = Path2::from_xy(&[(8.0, 0.0)]).unwrap();
        let off = Path2::from_xy(&[(6.0, 2.0)]).unwrap(); // all on sidewalk, further from r
        let on = Path2::from_xy(&[(6.0, 0.0)]).unwrap();
        assert_eq!(oracle_pick(&[off.clone(), on.clone()], &r, &map).unwrap(), Some(1));
        assert_eq!(oracle_pick(&[on.clone(), on], &r, &map).unwrap(), Some(0));
        assert_eq!(oracle_pick(&[], &r, &map).unwrap(), None);
        // traversability first: leaving the map loses even when closer to the reference
        let out = Path2::from_xy(&[(6.0, -5.5)]).unwrap();
        assert_eq!(oracle_pick(&[out, off], &r, &map).unwrap(), Some(1));
    }
}
