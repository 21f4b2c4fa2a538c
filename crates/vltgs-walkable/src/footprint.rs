//! How walkable a candidate path looks: its ground footprint projected with the workspace's
//! one camera model and read from a [`WalkableMask`].

use nalgebra::Point3;
use vltgs_core::{CameraModel, Path2, Point2};

use crate::WalkableError;
use crate::error::in_range;
use crate::mask::WalkableMask;

/// Where a path's footprint is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Distance between samples along the path, metres.
    pub step_m: f64,
    /// Half the robot's width: samples lie on the path and this far to either side, metres
    /// (a Husky is 0.67 m wide).
    pub half_width_m: f64,
    /// Samples further than this from the robot are left out (the mask is coarse far away),
    /// metres.
    pub max_range_m: f64,
    /// A path with fewer samples in the image has no score.
    pub min_samples: usize,
    /// Height of the ground in the paths' frame, metres (0 for the robot frame, whose origin is
    /// on the ground; e.g. -1.73 for a KITTI LiDAR frame).
    pub ground_z_m: f64,
}

impl Default for Footprint {
    fn default() -> Self {
        Footprint { step_m: 0.25, half_width_m: 0.3, max_range_m: 12.0, min_samples: 4, ground_z_m: 0.0 }
    }
}

impl Footprint {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), WalkableError> {
        in_range("footprint step (m)", "in [0.01, 5] m", self.step_m, 0.01, 5.0)?;
        in_range("footprint half width (m)", "in [0, 3] m", self.half_width_m, 0.0, 3.0)?;
        in_range("footprint range (m)", "in [0.5, 100] m", self.max_range_m, 0.5, 100.0)?;
        in_range("footprint ground height (m)", "in [-10, 10] m", self.ground_z_m, -10.0, 10.0)?;
        Ok(())
    }
}

/// A candidate's walkable score: the mean walkable probability over its footprint samples that
/// project into the image, and how many did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootprintScore {
    /// Mean walkable probability, in [0, 1]; `None` with fewer than `min_samples` in view.
    pub walkable: Option<f64>,
    /// Samples that projected into the image.
    pub samples_in_view: usize,
    /// Samples taken (in view or not).
    pub samples: usize,
}

/// Scores `path` (robot frame, origin excluded: the footprint starts at the robot) on `mask`,
/// the prediction for an image taken by `camera`; the mask may cover a resized image of the
/// camera's (pixel coordinates are scaled).
pub fn footprint_score(
    mask: &WalkableMask,
    camera: &CameraModel,
    path: &Path2,
    footprint: &Footprint,
) -> FootprintScore {
    footprint_score_from(mask, camera, Point2::origin(), path, footprint)
}

/// [`footprint_score`] of a path that starts at `start` (same frame) instead of the origin: a
/// path of a later frame moved into the image's frame by odometry.
pub fn footprint_score_from(
    mask: &WalkableMask,
    camera: &CameraModel,
    start: Point2,
    path: &Path2,
    footprint: &Footprint,
) -> FootprintScore {
    let k = camera.intrinsics();
    let (mw, mh) = mask.image_size();
    let (sx, sy) = (f64::from(mw) / f64::from(k.width), f64::from(mh) / f64::from(k.height));
    let (mut sum, mut in_view, mut samples) = (0.0, 0usize, 0usize);
    let mut prev = start;
    let mut carry = 0.0;
    for p in path.points() {
        let seg = p - prev;
        let len = seg.norm();
        if len > 1e-9 {
            let dir = seg / len;
            let normal = nalgebra::Vector2::new(-dir.y, dir.x);
            let mut s = carry;
            while s < len {
                let c = prev + dir * s;
                if (c - start).norm() <= footprint.max_range_m {
                    for off in [-footprint.half_width_m, 0.0, footprint.half_width_m] {
                        let q = c + normal * off;
                        samples += 1;
                        if let Some(uv) = camera.project(&Point3::new(q.x, q.y, footprint.ground_z_m))
                            && camera.contains(&uv)
                            && let Some(v) = mask.at(uv.x * sx, uv.y * sy)
                        {
                            sum += v;
                            in_view += 1;
                        }
                    }
                }
                s += footprint.step_m;
            }
            carry = s - len;
        }
        prev = *p;
    }
    let walkable = (in_view >= footprint.min_samples.max(1)).then(|| sum / in_view as f64);
    FootprintScore { walkable, samples_in_view: in_view, samples }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_over_the_walkable_half_scores_high() {
        let camera = CameraModel::d435i_on_husky().resized(160, 90).unwrap();
        // left half of the image walkable
        let mut prob = vec![0.0f32; 16 * 9];
        for y in 0..9 {
            for x in 0..8 {
                prob[y * 16 + x] = 1.0;
            }
        }
        let mask = WalkableMask::new(16, 9, (160, 90), prob);
        let left = Path2::from_xy(&[(2.0, 0.8), (4.0, 1.6), (6.0, 2.4)]).unwrap();
        let right = Path2::from_xy(&[(2.0, -0.8), (4.0, -1.6), (6.0, -2.4)]).unwrap();
        let f = Footprint::default();
        let (l, r) = (footprint_score(&mask, &camera, &left, &f), footprint_score(&mask, &camera, &right, &f));
        assert!(l.walkable.unwrap() > 0.8, "{l:?}");
        assert!(r.walkable.unwrap() < 0.2, "{r:?}");
        // a path behind the robot is never in view
        let back = Path2::from_xy(&[(-2.0, 0.0), (-4.0, 0.0)]).unwrap();
        let b = footprint_score(&mask, &camera, &back, &f);
        assert_eq!(b.walkable, None);
        assert_eq!(b.samples_in_view, 0);
        assert!(b.samples > 0);
        assert!(Footprint { step_m: 0.0, ..f }.validate().is_err());
    }
}
