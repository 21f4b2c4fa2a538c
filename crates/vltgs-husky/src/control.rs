//! The 20 Hz side of the loop: which path is tracked, and what a selector's answer does to it.

use std::time::Duration;

use vltgs_core::{CandidateId, Path2, PointCloud, Pose2};
use vltgs_dwa::{PathTracker, TrackStatus};
use vltgs_vlm::{Selection, VlmError};

use crate::perception::Prepared;
use crate::{HuskyError, Profile};

/// Who picked the path being tracked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChoiceSource {
    /// The selector's answer.
    Selector,
    /// The shortest-to-goal heuristic, because the selector failed or was late and there was
    /// no path to keep.
    Fallback,
}

/// A path to track, in the robot frame of the frame it was chosen on.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// Stamp of the frame, seconds.
    pub stamp_s: f64,
    /// Odometry at that frame.
    pub odom_from_robot: Pose2,
    /// The candidate's number as drawn and offered to the selector.
    pub id: CandidateId,
    /// The same candidate's id in the goal-ordered pool ([`Prepared::candidates`]); differs
    /// from `id` when candidates before it were out of the camera's view.
    pub candidate: CandidateId,
    /// The path, robot frame at `stamp_s`, origin excluded.
    pub path: Path2,
    /// Who picked it.
    pub source: ChoiceSource,
}

/// What became of one selection.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The selector's answer replaces the tracked path.
    Applied(Choice),
    /// The selector failed or was late and a path was being tracked: it is kept.
    Kept {
        /// Why the answer was not used.
        reason: String,
    },
    /// The selector failed or was late and nothing was being tracked: the heuristic's pick.
    Fallback {
        /// The heuristic's choice.
        choice: Choice,
        /// Why the answer was not used.
        reason: String,
    },
}

impl Outcome {
    /// The path to start tracking, if any.
    pub fn choice(&self) -> Option<&Choice> {
        match self {
            Outcome::Applied(c) | Outcome::Fallback { choice: c, .. } => Some(c),
            Outcome::Kept { .. } => None,
        }
    }
}

/// Decides what an answer does. `age` is how old the frame is when the answer arrives; an
/// answer older than `max_age` is late.
pub fn resolve(
    prepared: &Prepared,
    result: &Result<Selection, VlmError>,
    age: Duration,
    max_age: Duration,
    tracking: bool,
) -> Outcome {
    let reason = match result {
        Ok(sel) if age <= max_age => match prepared.candidate(sel.id) {
            Some(c) => {
                return Outcome::Applied(Choice {
                    stamp_s: prepared.stamp_s,
                    odom_from_robot: prepared.odom_from_robot,
                    id: sel.id,
                    candidate: c.id,
                    path: c.path.clone(),
                    source: ChoiceSource::Selector,
                });
            }
            None => format!("answer {} is not a candidate", sel.id),
        },
        Ok(sel) => format!(
            "answer {} came {:.1} s after the frame (limit {:.1} s)",
            sel.id,
            age.as_secs_f64(),
            max_age.as_secs_f64()
        ),
        Err(e) => e.to_string(),
    };
    if tracking {
        return Outcome::Kept { reason };
    }
    let fallback = prepared.heuristic_id().and_then(|id| prepared.candidate(id).map(|c| (id, c)));
    match fallback {
        Some((id, c)) => Outcome::Fallback {
            choice: Choice {
                stamp_s: prepared.stamp_s,
                odom_from_robot: prepared.odom_from_robot,
                id,
                candidate: c.id,
                path: c.path.clone(),
                source: ChoiceSource::Fallback,
            },
            reason,
        },
        None => Outcome::Kept { reason: format!("{reason}; no candidate to fall back on") },
    }
}

/// The DWA tracker and the choice it follows.
#[derive(Debug)]
pub struct Controller {
    tracker: PathTracker,
    current: Option<Choice>,
    ticks: u64,
}

impl Controller {
    /// A controller with the profile's DWA settings.
    pub fn new(profile: &Profile) -> Result<Self, HuskyError> {
        Ok(Controller { tracker: PathTracker::new(profile.dwa_config())?, current: None, ticks: 0 })
    }

    /// Starts tracking `choice` (moved into the current frame by odometry, inside the tracker).
    pub fn apply(&mut self, choice: &Choice) -> Result<(), HuskyError> {
        self.tracker.set_path(&choice.path, choice.odom_from_robot)?;
        self.current = Some(choice.clone());
        Ok(())
    }

    /// The choice being tracked.
    pub fn current(&self) -> Option<&Choice> {
        self.current.as_ref()
    }

    /// Whether a path is being tracked.
    pub fn is_tracking(&self) -> bool {
        self.current.is_some()
    }

    /// One control cycle: odometry now and the newest scan (LiDAR frame). On arrival at the
    /// path's end the choice is done with: nothing is tracked until the next one, so a failed
    /// answer then falls back to the heuristic rather than "keep" a finished path.
    pub fn tick(&mut self, odom_from_robot: Pose2, scan: &PointCloud) -> Result<TrackStatus, HuskyError> {
        self.tracker.update_odometry(odom_from_robot)?;
        let status = self.tracker.step(scan)?;
        if matches!(status, TrackStatus::Arrived { .. }) {
            self.current = None;
        }
        self.ticks += 1;
        Ok(status)
    }

    /// One control cycle that only brakes (an input is stale): the path is kept.
    pub fn halt(&mut self) -> Result<TrackStatus, HuskyError> {
        let status = self.tracker.halt()?;
        self.ticks += 1;
        Ok(status)
    }

    /// Control cycles run so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The tracker (rollouts, remaining length).
    pub fn tracker(&self) -> &PathTracker {
        &self.tracker
    }
}
