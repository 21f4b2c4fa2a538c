//! The CoNVOI-style baseline in closed loop: its candidates are numbered marks on rings ahead
//! of the robot ([`vltgs_candidates::marks`], the same placement as Table I's), joined to the
//! robot by straight lines, kept where the newest scan's height band shows no obstacle near
//! them. As for a real CoNVOI, nothing checks the ground between marks and low obstacles (a
//! curb under the band) count as free: the step detector is not used.

use vltgs_candidates::marks::{MarkRings, mark_paths};
use vltgs_core::{Path2, PointCloud, Twist2};
use vltgs_dwa::{Footprint, LidarFilter, ObstacleField, StepFilter};

use vltgs_husky::{HuskyError, Profile, TrajectoryGenerator};

use crate::EvalError;

/// Half the side of the obstacle square the marks are checked in, metres (past the 13.5 m
/// ring).
const FIELD_HALF_EXTENT_M: f64 = 16.0;

/// CoNVOI-style candidates from the newest scan (see the module docs).
#[derive(Debug, Clone)]
pub struct ConvoiGenerator {
    rings: MarkRings,
    hfov: f64,
    filter: LidarFilter,
    footprint: Footprint,
}

impl ConvoiGenerator {
    /// The marks of Table I's CoNVOI rows over `profile`'s camera field of view, with its LiDAR
    /// mount and the DWA's height band (no step detection).
    ///
    /// # Errors
    /// A camera the profile cannot model.
    pub fn new(profile: &Profile) -> Result<Self, EvalError> {
        let dwa = profile.dwa_config();
        Ok(ConvoiGenerator {
            rings: MarkRings::default(),
            hfov: profile.camera_model()?.intrinsics().hfov(),
            filter: LidarFilter { steps: StepFilter::OFF, ..dwa.lidar },
            footprint: dwa.footprint,
        })
    }
}

/// A stateless, deterministic seed per scan (a shared generator and parallel drives give the
/// same marks for the same scan): a hash of its size and first returns.
fn seed_of(scan: &PointCloud) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ scan.len() as u64;
    for p in scan.points().iter().take(16) {
        for v in [p.x, p.y, p.z] {
            h = (h ^ u64::from(v.to_bits())).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// SplitMix64: the uniform draws of the marks' jitter.
fn next(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

impl TrajectoryGenerator for ConvoiGenerator {
    fn inputs(&self) -> (usize, usize) {
        (1, 0)
    }

    fn generate(&self, scans: &[PointCloud], _velocities: &[Twist2]) -> Result<Vec<Path2>, HuskyError> {
        let Some(scan) = scans.last() else { return Ok(Vec::new()) };
        let mut field = ObstacleField::new(FIELD_HALF_EXTENT_M, 0.1)?;
        field.rebuild_from_cloud(scan, &self.filter, &self.footprint);
        let mut state = seed_of(scan);
        let marks =
            self.rings.marks(self.hfov, |p| field.distance_at(p.x, p.y), |lo, hi| lo + (hi - lo) * next(&mut state));
        Ok(mark_paths(&marks)?.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::LidarPoint;

    #[test]
    fn marks_avoid_what_the_scan_shows_and_repeat_for_the_same_scan() {
        let profile = Profile::husky();
        let g = ConvoiGenerator::new(&profile).unwrap();
        // A wall 0.5 m up across the way 7 m ahead of the LiDAR: the 7 m ring's marks go.
        let wall: Vec<LidarPoint> = (-60..=60).map(|k| LidarPoint::xyz(7.0, 0.05 * k as f32, -0.2)).collect();
        let scan = PointCloud::new(wall);
        let paths = g.generate(std::slice::from_ref(&scan), &[]).unwrap();
        assert!(!paths.is_empty());
        let ends: Vec<f64> = paths.iter().filter(|p| p.len() == 1).map(|p| p.points()[0].x).collect();
        assert!(ends.iter().all(|x| (x - 7.0).abs() > 0.3), "{ends:?}");
        assert_eq!(paths, g.generate(std::slice::from_ref(&scan), &[]).unwrap());
        assert!(g.generate(&[], &[]).unwrap().is_empty());
    }
}
