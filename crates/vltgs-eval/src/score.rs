//! How one chosen path is scored, how scores are summarised, and the paper's improvement rates.
//!
//! # Same arc length for both metrics
//! A candidate (about 10 m) and the reference path (to the goal, 15-30 m) differ in length, and
//! the baselines' paths differ from each other (CoNVOI's two segments, PIVOT's 5-15 m lines).
//! Both paths get the robot's origin prepended (paths here exclude it, and the first segment is
//! part of what the robot drives), then both are cut to the shorter of the two arc lengths with
//! [`vltgs_metrics::truncate`]. On those two equal-length prefixes:
//! - **traversability** is the paper's waypoint fraction, on [`SCORE_SAMPLES`] waypoints spaced
//!   evenly by arc length along the candidate's prefix (origin excluded), looked up in the
//!   semantic ground-truth map (outside the map counts as not traversable). Even spacing makes
//!   the number comparable between methods whose own waypoint counts differ (2 for CoNVOI, 16
//!   for MTG);
//! - **Fréchet distance** is the continuous (Alt & Godau) distance between the two prefixes.

use serde::{Deserialize, Serialize};
use vltgs_core::{GridMap, Path2, Point2};
use vltgs_metrics::{frechet, path::truncate, resample};

use crate::EvalError;

/// Waypoints per scored path (evenly spaced by arc length, robot origin excluded).
pub const SCORE_SAMPLES: usize = 32;

/// The two metrics of one chosen path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Fraction 0..1 of the sampled waypoints on semantically traversable ground.
    pub traversability: f64,
    /// Continuous Fréchet distance to the reference prefix, metres.
    pub frechet_m: f64,
    /// The common arc length both were cut to, metres.
    pub compared_length_m: f64,
}

fn with_origin(path: &Path2, what: &'static str) -> Result<Path2, EvalError> {
    if path.is_empty() {
        return Err(EvalError::Unscorable { what, reason: "no waypoints".into() });
    }
    Ok(path.with_start(Point2::origin()))
}

/// The semantic traversability of `path` (robot frame, origin excluded) over its first
/// `length_m` metres from the robot: the traversability half of [`score_path`], and the
/// oracle's ground truth.
pub fn traversability_over(path: &Path2, length_m: f64, map: &GridMap) -> Result<f64, EvalError> {
    let a = with_origin(path, "candidate path")?;
    let cut = truncate(&a, length_m.min(a.length()))?;
    if cut.length() <= 1e-9 {
        return Err(EvalError::Unscorable { what: "candidate path", reason: "zero length from the robot".into() });
    }
    let samples = resample(&cut, SCORE_SAMPLES + 1)?;
    let ok = samples.points()[1..].iter().filter(|p| map.is_traversable(p)).count();
    Ok(ok as f64 / SCORE_SAMPLES as f64)
}

/// Scores a chosen `path` against the `reference` path on the semantic `map` (all in the robot
/// frame, paths without the robot's origin), over the same arc length (see the module docs).
///
/// ```
/// use vltgs_core::{ClassTable, GridMap, Path2, Pose2, SemanticClass};
/// // 20 m of sidewalk ahead, 1 m either side of the x axis; grass elsewhere.
/// let mut map = GridMap::filled(0.1, Pose2::new(0.0, -5.0, 0.0), 200, 100, SemanticClass::Grass.id(), ClassTable::semantic())?;
/// for ix in 0..200 { for iy in 40..60 { map.set(ix, iy, SemanticClass::Sidewalk.id()); } }
/// let reference = Path2::from_xy(&[(10.0, 0.0), (20.0, 0.0)])?;
/// let straight = Path2::from_xy(&[(5.0, 0.0), (10.0, 0.0)])?;
/// let s = vltgs_eval::score_path(&straight, &reference, &map)?;
/// assert_eq!((s.traversability, s.frechet_m, s.compared_length_m), (1.0, 0.0, 10.0));
/// let veer = Path2::from_xy(&[(8.0, 6.0)])?; // 10 m long, mostly on grass
/// let v = vltgs_eval::score_path(&veer, &reference, &map)?;
/// assert!(v.traversability < 0.3 && v.frechet_m > 3.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn score_path(path: &Path2, reference: &Path2, map: &GridMap) -> Result<Score, EvalError> {
    let a = with_origin(path, "candidate path")?;
    let r = with_origin(reference, "reference path")?;
    let length = a.length().min(r.length());
    if length.is_nan() || length <= 1e-9 {
        return Err(EvalError::Unscorable {
            what: if a.length() <= 1e-9 { "candidate path" } else { "reference path" },
            reason: "zero length from the robot".into(),
        });
    }
    let traversability = traversability_over(path, length, map)?;
    let frechet_m = frechet(&truncate(&a, length)?, &truncate(&r, length)?)?;
    Ok(Score { traversability, frechet_m, compared_length_m: length })
}

/// Mean and sample standard deviation of a set of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Arithmetic mean (NaN when `n` = 0).
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 when `n` ≤ 1).
    pub std: f64,
    /// How many values.
    pub n: usize,
}

impl Summary {
    /// Summarises `values`.
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Summary { mean: f64::NAN, std: f64::NAN, n };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        Summary { mean, std: var.sqrt(), n }
    }
}

/// Whether a metric is better high (traversability) or low (Fréchet distance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Better {
    /// Higher is better.
    Higher,
    /// Lower is better.
    Lower,
}

/// The paper's improvement of `ours` over `baseline`, percent, from their averages over the
/// scenarios (each argument: one mean per scenario, same order): `(ours − base) / base` for a
/// metric better high, `(base − ours) / base` for one better low.
///
/// Worked from Table I: this reproduces the paper's "at least 3.35 %" (over CoNVOI) in
/// traversability and "at most 40.99 %" (over CoNVOI) in Fréchet distance, and the mean over the
/// five baselines, 20.81 %, in traversability.
pub fn improvement_percent(ours: &[f64], baseline: &[f64], better: Better) -> Result<f64, EvalError> {
    if ours.is_empty() || ours.len() != baseline.len() {
        return Err(EvalError::InvalidParameter {
            what: "scenario means for an improvement",
            expected: "the same non-zero count for both methods",
            value: baseline.len() as f64,
        });
    }
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (o, b) = (avg(ours), avg(baseline));
    if !b.is_finite() || b == 0.0 || !o.is_finite() {
        return Err(EvalError::InvalidParameter {
            what: "baseline average for an improvement",
            expected: "finite and non-zero",
            value: b,
        });
    }
    Ok(match better {
        Better::Higher => (o - b) / b * 100.0,
        Better::Lower => (b - o) / b * 100.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Table I of the paper: flower bed, curb, crosswalk, corner.
    const TRAV: [(&str, [f64; 4]); 6] = [
        ("MTG", [58.19, 67.12, 61.82, 44.71]),
        ("ViNT", [63.62, 78.37, 84.78, 44.95]),
        ("NoMaD", [75.64, 83.13, 79.24, 77.38]),
        ("PIVOT", [64.75, 79.58, 76.78, 68.66]),
        ("CoNVOI", [81.10, 75.68, 86.24, 88.46]),
        ("VL-TGS", [87.22, 89.93, 87.44, 78.00]),
    ];
    const FRECHET: [(&str, [f64; 4]); 6] = [
        ("MTG", [6.61, 8.40, 10.42, 9.93]),
        ("ViNT", [10.43, 10.78, 8.94, 12.71]),
        ("NoMaD", [7.65, 8.71, 11.87, 9.62]),
        ("PIVOT", [8.41, 7.86, 10.53, 9.48]),
        ("CoNVOI", [11.64, 12.24, 11.33, 12.36]),
        ("VL-TGS", [5.27, 7.93, 6.38, 8.49]),
    ];

    #[test]
    fn improvements_reproduce_the_papers_numbers() {
        let imp = |table: &[(&str, [f64; 4]); 6], better| -> Vec<f64> {
            table[..5].iter().map(|(_, b)| improvement_percent(&table[5].1, b, better).unwrap()).collect()
        };
        let t = imp(&TRAV, Better::Higher);
        let f = imp(&FRECHET, Better::Lower);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!((min(&t) - 3.35).abs() < 0.01, "{t:?}");
        assert!((mean(&t) - 20.81).abs() < 0.01, "{t:?}");
        assert!((max(&f) - 40.99).abs() < 0.01, "{f:?}");
        // The paper prints 47.74 % (max, traversability) and 19.62 % (min, Fréchet), both over
        // MTG; its own table gives 47.77 % and 20.62 %: we check we are within those slips.
        assert!((max(&t) - 47.74).abs() < 0.05, "{t:?}");
        assert!((min(&f) - 19.62).abs() < 1.01, "{f:?}");
        assert!(improvement_percent(&[1.0], &[0.0], Better::Higher).is_err());
        assert!(improvement_percent(&[1.0, 2.0], &[1.0], Better::Lower).is_err());
    }

    #[test]
    fn summary_is_mean_and_sample_std() {
        let s = Summary::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.std - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Summary::of(&[3.0]).std, 0.0);
        assert!(Summary::of(&[]).mean.is_nan());
    }

    #[test]
    fn scoring_refuses_empty_and_zero_length_paths() {
        use vltgs_core::{ClassTable, Pose2, SemanticClass};
        let map = GridMap::filled(
            0.1,
            Pose2::new(0.0, -5.0, 0.0),
            100,
            100,
            SemanticClass::Sidewalk.id(),
            ClassTable::semantic(),
        )
        .unwrap();
        let r = Path2::from_xy(&[(5.0, 0.0)]).unwrap();
        assert!(score_path(&Path2::empty(), &r, &map).is_err());
        assert!(score_path(&Path2::from_xy(&[(0.0, 0.0)]).unwrap(), &r, &map).is_err());
        // a longer candidate is cut to the reference's 5 m; beyond the map does not count
        let long = Path2::from_xy(&[(20.0, 0.0)]).unwrap();
        let s = score_path(&long, &r, &map).unwrap();
        assert_eq!((s.traversability, s.compared_length_m), (1.0, 5.0));
        assert!(traversability_over(&long, 20.0, &map).unwrap() < 0.6);
    }
}
