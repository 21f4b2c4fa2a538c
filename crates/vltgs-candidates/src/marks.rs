//! CoNVOI-style candidates (the paper's baseline): numbered marks on rings ahead of the robot,
//! spread over the camera's field of view and kept where the LiDAR shows no obstacle near
//! them; a candidate is one mark, or two marks at least 1 m apart in range, joined to the robot
//! by straight lines nearest first. Nothing checks the ground between marks: that is the
//! weakness the paper points out. Pure: the caller gives the obstacle distance and the random
//! draws, so Table I (`vltgs-eval`) and the closed loop (`vltgs-husky`) place marks alike.
//!
//! ```
//! use vltgs_candidates::marks::{MarkRings, mark_paths};
//! let rings = MarkRings::default();
//! // No obstacle anywhere, no jitter (each draw the middle of its range).
//! let marks = rings.marks(70f64.to_radians(), |_| f64::INFINITY, |lo, hi| 0.5 * (lo + hi));
//! assert_eq!(marks.len(), 4 * 5);
//! let (paths, sequences) = mark_paths(&marks)?;
//! assert_eq!(paths.len(), sequences.len());
//! assert!(sequences.iter().all(|s| s.len() <= 2));
//! # Ok::<(), vltgs_candidates::CandidateError>(())
//! ```

use vltgs_core::{Path2, Point2};

use crate::CandidateError;

/// Where the marks go (CoNVOI's rings reach 13.5 m).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkRings {
    /// Ring distances, metres.
    pub ring_m: Vec<f64>,
    /// Bearings per ring.
    pub per_ring: usize,
    /// Free radius a mark needs, metres.
    pub clearance_m: f64,
}

impl Default for MarkRings {
    fn default() -> Self {
        MarkRings { ring_m: vec![4.0, 7.0, 10.0, 13.0], per_ring: 5, clearance_m: 0.3 }
    }
}

impl MarkRings {
    /// The marks farther than `clearance_m` from any obstacle (`distance_at`, robot frame),
    /// nearest ring first: `per_ring` bearings over 85 % of the horizontal field of view
    /// `hfov` (radians), each bearing jittered by up to a quarter of the spacing and each range
    /// by up to 0.5 m with `uniform(lo, hi)` (a draw in `[lo, hi]`, called bearing first).
    pub fn marks(
        &self,
        hfov: f64,
        distance_at: impl Fn(Point2) -> f64,
        mut uniform: impl FnMut(f64, f64) -> f64,
    ) -> Vec<Point2> {
        let half = 0.5 * hfov * 0.85;
        let n = self.per_ring.max(1);
        let spacing = if n > 1 { 2.0 * half / (n - 1) as f64 } else { 0.0 };
        let mut marks = Vec::new();
        for &ring in &self.ring_m {
            for k in 0..n {
                let base = if n > 1 { -half + spacing * k as f64 } else { 0.0 };
                let jitter = if spacing > 0.0 { uniform(-0.25, 0.25) * spacing } else { 0.0 };
                let b = (base + jitter).clamp(-half, half);
                let range = ring + uniform(-0.5, 0.5);
                let p = Point2::new(range * b.cos(), range * b.sin());
                if distance_at(p) > self.clearance_m {
                    marks.push(p);
                }
            }
        }
        marks
    }
}

/// The candidates of `marks`: each mark alone, then each pair whose second mark lies at least
/// 1 m farther than the first; the paths (robot frame, origin excluded) and, for each, the
/// marks it joins.
///
/// # Errors
/// A mark that is not finite.
pub fn mark_paths(marks: &[Point2]) -> Result<(Vec<Path2>, Vec<Vec<usize>>), CandidateError> {
    let mut sequences: Vec<Vec<usize>> = (0..marks.len()).map(|a| vec![a]).collect();
    for a in 0..marks.len() {
        for b in 0..marks.len() {
            if marks[b].coords.norm() >= marks[a].coords.norm() + 1.0 {
                sequences.push(vec![a, b]);
            }
        }
    }
    if let Some(value) = marks.iter().flat_map(|p| [p.x, p.y]).find(|v| !v.is_finite()) {
        return Err(CandidateError::NonFinite { what: "mark coordinate", value });
    }
    let paths = sequences
        .iter()
        .map(|s| {
            Path2::new(s.iter().map(|&i| marks[i]).collect())
                .map_err(|_| CandidateError::NonFinite { what: "mark coordinate", value: f64::NAN })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((paths, sequences))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_near_obstacles_are_dropped_and_pairs_go_outwards() {
        let rings = MarkRings { ring_m: vec![4.0, 8.0], per_ring: 3, clearance_m: 0.3 };
        // A round wall 8 m out: the far ring's marks are all on it.
        let marks = rings.marks(60f64.to_radians(), |p| (p.coords.norm() - 8.0).abs(), |lo, hi| 0.5 * (lo + hi));
        assert!(marks.iter().all(|p| p.coords.norm() < 6.0), "{marks:?}");
        assert_eq!(marks.len(), 3);
        let open = rings.marks(60f64.to_radians(), |_| f64::INFINITY, |lo, hi| 0.5 * (lo + hi));
        let (paths, sequences) = mark_paths(&open).unwrap();
        // 6 singles and 3 x 3 pairs from the near ring outwards.
        assert_eq!((paths.len(), sequences.len()), (15, 15));
        for s in sequences.iter().filter(|s| s.len() == 2) {
            assert!(open[s[1]].coords.norm() >= open[s[0]].coords.norm() + 1.0);
        }
        // The bearings stay within 85 % of the half field of view.
        let half = 0.5 * 60f64.to_radians() * 0.85 + 1e-9;
        assert!(open.iter().all(|p| p.y.atan2(p.x).abs() <= half));
    }
}
