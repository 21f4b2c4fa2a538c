//! [`Prepared`]: what the selector was shown for one frame, and what the loop falls back on.

use std::time::Duration;

use vltgs_candidates::Candidate;
use vltgs_core::{CandidateId, Path2, Point2, Pose2};
use vltgs_overlay::{EncodedImage, Overlay};
use vltgs_vlm::{SelectionQuery, VlmError};
use vltgs_walkable::CandidateScore;

/// Everything that was shown to the selector for one frame.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The frame's stamp, seconds.
    pub stamp_s: f64,
    /// Odometry at the frame: the candidates are in this robot frame.
    pub odom_from_robot: Pose2,
    /// The goal in this robot frame, metres.
    pub goal: Point2,
    /// The paths the generator proposed for this frame (robot frame), after the LiDAR
    /// clearance step when it is on (up to K: the step drops paths it cuts too short).
    pub generated: Vec<Path2>,
    /// The pooled candidates in goal order (id 0 ends closest to the goal).
    pub candidates: Vec<Candidate>,
    /// The annotated camera image: only the candidates in view, numbered 0..m without gaps.
    pub overlay: Overlay,
    /// For each number drawn (and offered to the selector), the index in `candidates` of the
    /// candidate behind it: with candidates 1 and 4 out of view, `[0, 2, 3]`.
    pub shown: Vec<usize>,
    /// The overlay as sent (JPEG).
    pub jpeg: EncodedImage,
    /// The query for the selector: ids are the numbers drawn, `0..shown.len()`.
    pub query: SelectionQuery,
    /// Stamps of the generations in the candidate buffer when the frame was prepared, newest
    /// first, seconds: one per selection cycle (Algorithm 1's t generations).
    pub pooled_stamps: Vec<f64>,
    /// Whether the frame had a camera image (without one the overlay is drawn on grey, for the
    /// log, and the selector is not asked: [`Prepared::unaskable`]).
    pub camera_image: bool,
    /// How much older than the frame its camera image is, seconds (`None`: no image, or a
    /// source that does not say).
    pub image_age_s: Option<f64>,
    /// The profile's `watchdog.camera_max_age_s`: an older image is not shown to the selector.
    pub camera_max_age_s: f64,
    /// Generator time.
    pub generate_time: Duration,
    /// Pool + shortlist + overlay + JPEG time (and the walkable-ground model's, when on).
    pub prepare_time: Duration,
    /// The walkable-ground model's score of each number drawn, when the perception has a
    /// learned scorer ([`super::Perception::with_learned`]) and the frame a camera image; else empty.
    pub learned: Vec<CandidateScore>,
}

impl Prepared {
    /// The candidate behind the number `id` drawn on the image (what a selector answers).
    pub fn candidate(&self, id: CandidateId) -> Option<&Candidate> {
        self.shown.get(id.index()).and_then(|&k| self.candidates.get(k))
    }

    /// Why the selector must not be asked about this frame, when it must not: without a camera
    /// image the overlay is lines on grey, and a VLM's pick among them would be a guess that
    /// the loop would then drive. The loop resolves such a frame at once with this error, so
    /// the heuristic's pick is used (or the current path kept) and the outcome says why.
    ///
    /// An image older than `camera_max_age_s` (a camera that stopped while the LiDAR goes on)
    /// is treated the same way: what it shows is no longer in front of the robot.
    pub fn unaskable(&self) -> Option<VlmError> {
        if !self.camera_image {
            return Some(VlmError::InvalidQuery {
                reason: "no camera image with this frame: the selector was not asked".into(),
            });
        }
        match self.image_age_s {
            Some(age) if age > self.camera_max_age_s => Some(VlmError::InvalidQuery {
                reason: format!(
                    "the camera image is {age:.2} s older than the frame (limit {:.2} s): the selector was not asked",
                    self.camera_max_age_s
                ),
            }),
            _ => None,
        }
    }

    /// The number drawn for the pooled candidate with index `k`, if it was drawn.
    pub fn drawn_number(&self, k: usize) -> Option<CandidateId> {
        self.shown.iter().position(|&s| s == k).map(CandidateId::new)
    }

    /// What the shortest-to-goal heuristic picks among the visible candidates (all when none
    /// is visible).
    pub fn heuristic_id(&self) -> Option<CandidateId> {
        vltgs_vlm::closest(self.query.candidates()).map(|c| c.id)
    }

    /// What the loop falls back on when the selector's answer is late or fails: the
    /// walkable-ground model's pick when the frame was scored ([`Prepared::learned`]: the most
    /// walkable footprint, ties within 0.1 by goal order), else [`Prepared::heuristic_id`].
    pub fn fallback_id(&self) -> Option<CandidateId> {
        if self.learned.is_empty() {
            return self.heuristic_id();
        }
        vltgs_walkable::pick_in_goal_order(&self.learned, self.query.candidates(), vltgs_walkable::DEFAULT_TOLERANCE)
            .or_else(|| self.heuristic_id())
    }
}
