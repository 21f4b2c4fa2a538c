//! The walkable-ground model in the perception: one mask per camera image, kept for the
//! generations after it, and placed by odometry so that a later frame's paths are scored on it.

use vltgs_core::{Path2, Point2, Pose2};
use vltgs_walkable::{FootprintScore, LearnedSelector, WalkableView};

use super::{Perception, SensorFrame};
use crate::HuskyError;

/// How long a walkable-ground mask serves the planner after its image, seconds: the simulator
/// renders images only for the selector's questions (every answer, 2 s by default) and a live
/// camera may drop frames; older masks show ground the robot has mostly passed.
pub const WALKABLE_MAX_AGE_S: f64 = 5.0;

/// A walkable-ground mask and where the robot was when its image was taken, so that the paths
/// of a later frame are scored on it after moving them into that frame by odometry.
#[derive(Debug, Clone)]
pub struct PlacedView {
    /// The image's stamp, seconds.
    pub stamp_s: f64,
    /// Odometry when the image was taken.
    pub odom_from_robot: Pose2,
    /// The mask.
    pub view: WalkableView,
}

impl PlacedView {
    /// The walkable score of `path`, given in the robot frame at `odom_from_robot`.
    pub fn score(&self, odom_from_robot: &Pose2, path: &Path2) -> FootprintScore {
        let view_from_robot = self.odom_from_robot.inverse() * *odom_from_robot;
        let moved: Vec<Point2> = path.points().iter().map(|p| view_from_robot.transform_point(p)).collect();
        match Path2::new(moved) {
            // the footprint starts at the robot, which is the image's origin only at its frame
            Ok(p) => self.view.score_from(view_from_robot.transform_point(&Point2::origin()), &p),
            Err(_) => FootprintScore { walkable: None, samples_in_view: 0, samples: 0 },
        }
    }
}

impl Perception {
    /// Scores every prepared frame's offer with `learned` (the walkable-ground model:
    /// [`super::Prepared::learned`], the loop's fallback, and the scores `learned` answers from when it
    /// is also the selector; [`crate::selector_setup`] gives both). `None`: no scoring.
    pub fn with_learned(mut self, learned: Option<LearnedSelector>) -> Self {
        self.learned = learned;
        self
    }

    /// The walkable-ground mask for `frame`: made from its image (once per stamp), else the
    /// newest one while it is younger than [`WALKABLE_MAX_AGE_S`]; `None` without a learned
    /// scorer.
    pub(super) fn walkable_for(&self, frame: &SensorFrame) -> Result<Option<PlacedView>, HuskyError> {
        let Some(learned) = &self.learned else { return Ok(None) };
        let mut last = self.last_walkable.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let (Some(image), false) =
            (frame.image.as_deref(), last.as_ref().is_some_and(|v| v.stamp_s == frame.stamp_s))
        {
            *last = Some(PlacedView {
                stamp_s: frame.stamp_s,
                odom_from_robot: frame.odom_from_robot,
                view: learned.view(image)?,
            });
        }
        Ok(last.as_ref().filter(|v| (frame.stamp_s - v.stamp_s).abs() <= WALKABLE_MAX_AGE_S).cloned())
    }
}
