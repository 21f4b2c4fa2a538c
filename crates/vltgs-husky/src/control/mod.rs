//! The 20 Hz side of the loop: which path is tracked, what a selector's answer does to it, the
//! fast planner that re-scores each generation ([`Controller::replan`]) and the recovery when
//! progress stalls.

use std::time::Duration;

use vltgs_core::{CandidateId, Path2, Point2, PointCloud, Pose2};
use vltgs_dwa::{DwaConfig, Footprint, ObstacleField, ObstacleMemory, PathTracker, TrackStatus};
use vltgs_vlm::{Selection, VlmError};

use crate::perception::Prepared;
use crate::profile::PlannerProfile;
use crate::{HuskyError, Profile};

mod fast;
mod recovery;

pub use fast::Replan;
use recovery::Recovery;
pub use recovery::RecoveryPhase;

/// Who picked the path being tracked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChoiceSource {
    /// The selector's answer.
    Selector,
    /// The shortest-to-goal heuristic, because the selector failed or was late and there was
    /// no path to keep.
    Fallback,
    /// The fast planner ([`Controller::replan`]): a path of the newest generation.
    Planner,
    /// The straight line to the goal, near it with the way clear.
    Goal,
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

#[cfg(test)]
impl Choice {
    /// A selector's pick of `path` (robot frame at the identity pose, time 0): for tests.
    pub(crate) fn picked(path: Path2) -> Self {
        Choice {
            stamp_s: 0.0,
            odom_from_robot: Pose2::IDENTITY,
            id: CandidateId::new(0),
            candidate: CandidateId::new(0),
            path,
            source: ChoiceSource::Selector,
        }
    }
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
    let fallback = prepared.fallback_id().and_then(|id| prepared.candidate(id).map(|c| (id, c)));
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

/// The DWA tracker, the choice it follows, the selector's latest pick (the planner's advice)
/// and the recovery behaviour.
#[derive(Debug)]
pub struct Controller {
    tracker: PathTracker,
    current: Option<Choice>,
    advice: Option<Choice>,
    ticks: u64,
    planner: PlannerProfile,
    /// The goal in the odometry frame, from the last generation.
    goal_odom: Option<Point2>,
    recovery: Option<Recovery>,
    recoveries: usize,
    /// When and where the robot last moved `stall_m` (`None`: from the next tick on).
    stall_mark: Option<(f64, Point2)>,
    /// Where the last recovery started (odometry frame): one that starts there again escalates.
    last_recovery_at: Option<Point2>,
    /// The footprint's rear overhang and half width, metres.
    rear_extent: (f64, f64),
    /// Obstacles near the robot from recent scans (`[planner] memory_s`), and the field that
    /// takes each scan's obstacle points out by the DWA's rule.
    memory: Option<(ObstacleMemory, ObstacleField, DwaConfig)>,
    /// Obstacle points of the current cycle (scan and memory), robot frame.
    points: Vec<Point2>,
    /// Half the camera's horizontal field of view, radians (`[planner] look_s`).
    half_fov: f64,
    /// When the last look started.
    last_look_s: Option<f64>,
    /// Looks started so far.
    looks: usize,
    /// The goal distance when the robot last came 1 m nearer to the goal (or a look started),
    /// and when (`[planner] look_after_s`).
    closer_mark: Option<(f64, f64)>,
}

impl Controller {
    /// A controller with the profile's DWA and `[planner]` settings.
    pub fn new(profile: &Profile) -> Result<Self, HuskyError> {
        let dwa = profile.dwa_config();
        let rear_extent = match dwa.footprint {
            Footprint::Rectangle { rear, half_width, .. } => (rear, half_width),
            Footprint::Circle { radius } => (radius, radius),
        };
        Ok(Controller {
            tracker: PathTracker::new(dwa)?,
            current: None,
            advice: None,
            ticks: 0,
            planner: profile.planner,
            goal_odom: None,
            recovery: None,
            recoveries: 0,
            stall_mark: None,
            last_recovery_at: None,
            rear_extent,
            memory: if profile.planner.memory_s > 0.0 {
                let m = ObstacleMemory::new(profile.planner.memory_s, profile.planner.memory_radius_m, 0.1);
                Some((m, ObstacleField::for_config(&dwa)?, dwa))
            } else {
                None
            },
            points: Vec::new(),
            half_fov: 0.5 * profile.camera_model()?.intrinsics().hfov(),
            last_look_s: None,
            looks: 0,
            closer_mark: None,
        })
    }

    /// Starts tracking `choice` (moved into the current frame by odometry, inside the tracker).
    /// A selector's (or the fallback's) choice is also the planner's advice from now on.
    pub fn apply(&mut self, choice: &Choice) -> Result<(), HuskyError> {
        if self.recovery.is_some() {
            // The pick is about a frame from before the stall; the recovery ends by planning afresh.
            return Ok(());
        }
        self.tracker.set_path(&choice.path, choice.odom_from_robot)?;
        self.current = Some(choice.clone());
        if matches!(choice.source, ChoiceSource::Selector | ChoiceSource::Fallback) {
            self.advice = Some(choice.clone());
        }
        Ok(())
    }

    /// Whether the fast planner runs (`[planner] enabled`): the loop then generates on every
    /// LiDAR frame and calls [`Controller::replan`].
    pub fn plans(&self) -> bool {
        self.planner.enabled
    }

    /// Forgets the tracked path, the pick and any recovery, and plans from standing still: the
    /// robot was put somewhere else ([`crate::Sensed::relocated`]).
    pub fn reset(&mut self) -> Result<(), HuskyError> {
        self.tracker.clear_path();
        self.tracker.set_velocity(vltgs_core::Twist2::ZERO)?;
        self.current = None;
        self.advice = None;
        self.recovery = None;
        self.stall_mark = None;
        self.last_recovery_at = None;
        // `closer_mark` is kept on purpose: after an operator puts the robot back, the old mark
        // (usually stale) lets it turn at once to look for a goal out of view. Clearing it made
        // the robot wait 5 s first and cost the oracle an arrival in protocol (b) (22 December,
        // docs/BENCHMARK.md).
        if let Some((memory, ..)) = &mut self.memory {
            memory.clear();
        }
        Ok(())
    }

    /// The selector's latest pick, which the planner is pulled towards.
    pub fn advice(&self) -> Option<&Choice> {
        self.advice.as_ref()
    }

    /// The choice being tracked.
    pub fn current(&self) -> Option<&Choice> {
        self.current.as_ref()
    }

    /// Whether a path is being tracked.
    pub fn is_tracking(&self) -> bool {
        self.current.is_some()
    }

    /// One control cycle at loop time `now_s`: odometry now and the newest scan (LiDAR
    /// frame). On arrival at the path's end the choice is done with: nothing is tracked until
    /// the next one, so a failed answer then falls back to the heuristic rather than "keep" a
    /// finished path. While a recovery runs ([`Controller::recovery`]) its command is sent and
    /// the tracker, holding no path, reports [`TrackStatus::Idle`].
    pub fn tick(&mut self, now_s: f64, odom_from_robot: Pose2, scan: &PointCloud) -> Result<TrackStatus, HuskyError> {
        self.tracker.update_odometry(odom_from_robot)?;
        if let Some(command) = self.recover(now_s, odom_from_robot) {
            self.tracker.set_velocity(command)?;
            self.ticks += 1;
            return Ok(TrackStatus::Idle { command });
        }
        let status = match &mut self.memory {
            None => self.tracker.step(scan)?,
            Some((memory, field, dwa)) => {
                field.rebuild_from_cloud(scan, &dwa.lidar, &dwa.footprint);
                memory.insert(now_s, odom_from_robot, field.points());
                self.points.clear();
                self.points.extend_from_slice(field.points());
                // Remembered points under the footprint are the robot's own ground now.
                let footprint = dwa.footprint;
                self.points.extend(
                    memory.near(now_s, odom_from_robot).into_iter().filter(|p| !footprint.contains(p.x, p.y, 0.05)),
                );
                self.tracker.step_with_points(&self.points)?
            }
        };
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
