//! The benchmark's per-decision trace, and every failure and non-arrival classified by cause.
//!
//! The trace is what the loop knew at each selection (no ground truth); the classification
//! also reads where the robot drove and the world's goal, so it is an analysis of the
//! benchmark, not something a robot could compute.

use serde::Serialize;
use vltgs_core::Point2;
use vltgs_dwa::TrackStatus;
use vltgs_husky::sim::DriveFailure;
use vltgs_husky::{DecisionRecord, HuskyError, LoopSink, Outcome, TickRecord};

/// A candidate "shortens the way to the goal" when it ends at least this much closer to the
/// goal than the robot is, metres.
pub const PROGRESS_MARGIN_M: f64 = 1.0;

/// One selection, as the loop saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecisionTrace {
    /// Loop time the answer was applied, seconds.
    pub applied_s: f64,
    /// Stamp of the frame the selector was shown, seconds.
    pub frame_s: f64,
    /// Odometry pose at the frame (the simulator's odometry is the world frame): x, y, yaw.
    pub pose: [f64; 3],
    /// Straight-line distance to the goal, metres.
    pub goal_distance_m: f64,
    /// Bearing of the goal in the robot frame, degrees (0 ahead, positive left).
    pub goal_bearing_deg: f64,
    /// Whether the goal's bearing lies inside the camera's horizontal field of view.
    pub goal_in_view: bool,
    /// Paths the generator proposed on this frame.
    pub generated: usize,
    /// Candidates in the pool after dedup.
    pub pooled: usize,
    /// Candidates offered to the selector (in view; all for `Offer::All` and with the inset).
    pub offered: usize,
    /// Some offered candidate ends at least [`PROGRESS_MARGIN_M`] closer to the goal.
    pub offered_progress: bool,
    /// Some pooled candidate (offered or not) does.
    pub pooled_progress: bool,
    /// Pool index of the candidate the outcome tracks (none when the path was kept).
    pub chosen: Option<usize>,
    /// `applied`, `kept` or `fallback`.
    pub outcome: &'static str,
    /// Age of the pick being tracked when this answer came, seconds.
    pub pick_age_s: Option<f64>,
}

/// Control cycles per DWA status over a drive.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct StatusCounts {
    /// Tracking a path.
    pub drive: u64,
    /// Every rollout collided: braking.
    pub no_valid_rollout: u64,
    /// At the tracked path's end.
    pub arrived: u64,
    /// No path.
    pub idle: u64,
    /// Braking for a fault or at the goal.
    pub halted: u64,
}

/// A [`LoopSink`] that keeps the decision trace and, per control cycle, the DWA status.
#[derive(Debug, Clone)]
pub struct TraceSink {
    half_fov: f64,
    /// Every selection.
    pub decisions: Vec<DecisionTrace>,
    /// Per control cycle: loop time and status.
    pub ticks: Vec<(f64, TrackStatus)>,
    tracked_stamp: Option<f64>,
}

impl TraceSink {
    /// A trace for a camera of horizontal field of view `hfov` (radians).
    pub fn new(hfov: f64) -> Self {
        TraceSink { half_fov: 0.5 * hfov, decisions: Vec::new(), ticks: Vec::new(), tracked_stamp: None }
    }

    /// Control cycles per status.
    pub fn status_counts(&self) -> StatusCounts {
        let mut c = StatusCounts::default();
        for (_, s) in &self.ticks {
            match s {
                TrackStatus::Drive { .. } => c.drive += 1,
                TrackStatus::NoValidRollout { .. } => c.no_valid_rollout += 1,
                TrackStatus::Arrived { .. } => c.arrived += 1,
                TrackStatus::Idle { .. } => c.idle += 1,
                TrackStatus::Halted { .. } => c.halted += 1,
            }
        }
        c
    }
}

impl LoopSink for TraceSink {
    fn decision(&mut self, r: &DecisionRecord) -> Result<(), HuskyError> {
        let p = &r.prepared;
        let goal_distance = p.goal.coords.norm();
        let bearing = p.goal.y.atan2(p.goal.x);
        let progress = |k: &usize| p.candidates[*k].goal_distance <= goal_distance - PROGRESS_MARGIN_M;
        let (chosen, outcome) = match &r.outcome {
            Outcome::Applied(c) => (Some(c.candidate.index()), "applied"),
            Outcome::Fallback { choice, .. } => (Some(choice.candidate.index()), "fallback"),
            Outcome::Kept { .. } => (None, "kept"),
        };
        self.decisions.push(DecisionTrace {
            applied_s: r.applied_at_s,
            frame_s: p.stamp_s,
            pose: [p.odom_from_robot.x, p.odom_from_robot.y, p.odom_from_robot.theta],
            goal_distance_m: goal_distance,
            goal_bearing_deg: bearing.to_degrees(),
            goal_in_view: bearing.abs() <= self.half_fov,
            generated: p.generated.len(),
            pooled: p.candidates.len(),
            offered: p.shown.len(),
            offered_progress: p.shown.iter().any(progress),
            pooled_progress: (0..p.candidates.len()).any(|k| progress(&k)),
            chosen,
            outcome,
            pick_age_s: self.tracked_stamp.map(|t| r.applied_at_s - t),
        });
        if let Some(c) = r.outcome.choice() {
            self.tracked_stamp = Some(c.stamp_s);
        }
        Ok(())
    }

    fn tick(&mut self, r: &TickRecord) -> Result<(), HuskyError> {
        self.ticks.push((r.now_s, r.status));
        Ok(())
    }
}

/// Why a drive needed a person or did not arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// The goal's bearing was outside the camera's view.
    GoalOutsideView,
    /// The goal was in view but no offered candidate shortened the way to it.
    NoProgressOffered,
    /// The robot came within 3 m of the goal and did not arrive (overshoot, circling).
    Overshoot,
    /// The robot drove to and fro: over the last 30 s it ended less than a third of the
    /// distance it drove from where it was.
    Oscillation,
    /// Stopped at an obstacle: the DWA found no collision-free rollout most of the time.
    StuckAtObstacle,
    /// The DWA could not follow the tracked path (no valid rollout, or nothing to track) just
    /// before the event.
    DwaCannotFollow,
    /// A candidate offered and making progress was tracked, and it led there (the generator's
    /// path, or the selector's pick, crossed what it should not).
    TrackedPathLedThere,
    /// None of the above (slow but steady progress when the time ran out).
    Other,
}

impl Cause {
    /// Every cause, in table order.
    pub const ALL: [Cause; 8] = [
        Cause::GoalOutsideView,
        Cause::NoProgressOffered,
        Cause::Overshoot,
        Cause::Oscillation,
        Cause::StuckAtObstacle,
        Cause::DwaCannotFollow,
        Cause::TrackedPathLedThere,
        Cause::Other,
    ];

    /// The column name.
    pub fn name(self) -> &'static str {
        match self {
            Cause::GoalOutsideView => "goal outside view",
            Cause::NoProgressOffered => "no progress offered",
            Cause::Overshoot => "overshoot near goal",
            Cause::Oscillation => "oscillation",
            Cause::StuckAtObstacle => "stuck at obstacle",
            Cause::DwaCannotFollow => "DWA cannot follow",
            Cause::TrackedPathLedThere => "tracked path led there",
            Cause::Other => "other",
        }
    }
}

/// One failure (or the non-arrival) of a drive and its cause.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CauseRecord {
    /// `collision`, `off`, `stuck` or `no_arrival`.
    pub event: &'static str,
    /// Loop time of the event, seconds (the end of the drive for `no_arrival`).
    pub at_s: f64,
    /// Its cause.
    pub cause: Cause,
}

/// What [`classify`] reads of one drive.
#[derive(Debug, Clone, Copy)]
pub struct DriveFacts<'a> {
    /// The decision trace and control cycles.
    pub sink: &'a TraceSink,
    /// The failures, in order.
    pub failures: &'a [DriveFailure],
    /// Whether the goal was reached.
    pub arrived: bool,
    /// Positions, one per LiDAR period (10 Hz), world frame.
    pub trace: &'a [Point2],
    /// The goal, world frame (ground truth: the analysis only).
    pub goal: Point2,
    /// Loop time at the end, seconds.
    pub end_s: f64,
}

/// Seconds before an event that its classification looks at.
const WINDOW_S: f64 = 3.0;

/// Classifies every failure and the non-arrival of a drive.
pub fn classify(f: &DriveFacts<'_>) -> Vec<CauseRecord> {
    let mut out = Vec::new();
    for failure in f.failures {
        let (event, at_s) = match *failure {
            DriveFailure::Collision { at_s, .. } => ("collision", at_s),
            DriveFailure::LeftTraversable { at_s, .. } => ("off", at_s),
            DriveFailure::Stuck { at_s, .. } => ("stuck", at_s),
        };
        let blocked = blocked_share(f.sink, at_s - WINDOW_S, at_s);
        let decision = last_decision(f.sink, at_s);
        let view = |d: &DecisionTrace| {
            if !d.goal_in_view {
                Some(Cause::GoalOutsideView)
            } else if !d.offered_progress {
                Some(Cause::NoProgressOffered)
            } else {
                None
            }
        };
        let cause = match event {
            "stuck" if blocked > 0.5 => Cause::StuckAtObstacle,
            "stuck" => decision.and_then(view).unwrap_or(Cause::Oscillation),
            _ if blocked > 0.3 => Cause::DwaCannotFollow,
            _ => decision.and_then(view).unwrap_or(Cause::TrackedPathLedThere),
        };
        out.push(CauseRecord { event, at_s, cause });
    }
    if !f.arrived {
        out.push(CauseRecord { event: "no_arrival", at_s: f.end_s, cause: no_arrival_cause(f) });
    }
    out
}

fn no_arrival_cause(f: &DriveFacts<'_>) -> Cause {
    let nearest = f.trace.iter().map(|p| (p - f.goal).norm()).fold(f64::INFINITY, f64::min);
    if nearest < 3.0 {
        return Cause::Overshoot;
    }
    // The trace is at 10 Hz: its last 300 points are the last 30 s.
    let tail = &f.trace[f.trace.len().saturating_sub(300)..];
    let driven: f64 = tail.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let net = match (tail.first(), tail.last()) {
        (Some(a), Some(b)) => (b - a).norm(),
        _ => 0.0,
    };
    if driven > 3.0 && net < driven / 3.0 {
        return Cause::Oscillation;
    }
    let late: Vec<&DecisionTrace> = f.sink.decisions.iter().filter(|d| d.applied_s >= f.end_s - 30.0).collect();
    let share = |pred: &dyn Fn(&DecisionTrace) -> bool| {
        if late.is_empty() { 0.0 } else { late.iter().filter(|d| pred(d)).count() as f64 / late.len() as f64 }
    };
    if share(&|d| !d.goal_in_view) > 0.5 {
        Cause::GoalOutsideView
    } else if share(&|d| !d.offered_progress) > 0.5 {
        Cause::NoProgressOffered
    } else if blocked_share(f.sink, f.end_s - 30.0, f.end_s) > 0.5 {
        Cause::StuckAtObstacle
    } else {
        Cause::Other
    }
}

/// Share of the control cycles in `[from_s, to_s]` without a path to drive (no valid rollout,
/// nothing to track).
fn blocked_share(sink: &TraceSink, from_s: f64, to_s: f64) -> f64 {
    let (mut n, mut blocked) = (0usize, 0usize);
    for (t, s) in &sink.ticks {
        if *t >= from_s && *t <= to_s {
            n += 1;
            blocked += usize::from(matches!(s, TrackStatus::NoValidRollout { .. } | TrackStatus::Idle { .. }));
        }
    }
    if n == 0 { 0.0 } else { blocked as f64 / n as f64 }
}

fn last_decision(sink: &TraceSink, at_s: f64) -> Option<&DecisionTrace> {
    sink.decisions.iter().rev().find(|d| d.applied_s <= at_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::Twist2;

    fn decision(t: f64, in_view: bool, progress: bool) -> DecisionTrace {
        DecisionTrace {
            applied_s: t,
            frame_s: t - 2.0,
            pose: [0.0; 3],
            goal_distance_m: 20.0,
            goal_bearing_deg: if in_view { 0.0 } else { 90.0 },
            goal_in_view: in_view,
            generated: 5,
            pooled: 8,
            offered: 3,
            offered_progress: progress,
            pooled_progress: true,
            chosen: Some(0),
            outcome: "applied",
            pick_age_s: None,
        }
    }

    #[test]
    fn failures_and_non_arrival_get_their_causes() {
        let mut sink = TraceSink::new(70f64.to_radians());
        sink.decisions = vec![decision(2.0, false, false), decision(10.0, true, false), decision(20.0, true, true)];
        let drive = TrackStatus::Drive { command: Twist2::ZERO, best: 0 };
        let blocked = TrackStatus::NoValidRollout { command: Twist2::ZERO };
        sink.ticks =
            (0..800).map(|k| (k as f64 * 0.05, if (580..620).contains(&k) { blocked } else { drive })).collect();
        let p = Point2::origin();
        let failures = [
            DriveFailure::Collision { at_s: 5.0, position: p },
            DriveFailure::LeftTraversable { at_s: 12.0, position: p },
            DriveFailure::Collision { at_s: 30.0, position: p },
            DriveFailure::Collision { at_s: 25.0, position: p },
        ];
        // Straight on at 0.5 m/s, 40 m from a goal it never nears.
        let trace: Vec<Point2> = (0..400).map(|k| Point2::new(0.05 * k as f64, 0.0)).collect();
        let facts = DriveFacts {
            sink: &sink,
            failures: &failures,
            arrived: false,
            trace: &trace,
            goal: Point2::new(60.0, 0.0),
            end_s: 40.0,
        };
        let causes: Vec<Cause> = classify(&facts).iter().map(|c| c.cause).collect();
        assert_eq!(
            causes,
            [
                Cause::GoalOutsideView,
                Cause::NoProgressOffered,
                Cause::DwaCannotFollow,
                Cause::TrackedPathLedThere,
                Cause::Other
            ]
        );
        // Circling near the goal is an overshoot; to and fro far from it an oscillation.
        let near = DriveFacts { goal: Point2::new(20.0, 2.0), ..facts };
        assert_eq!(classify(&near).last().map(|c| c.cause), Some(Cause::Overshoot));
        let back_and_forth: Vec<Point2> = (0..400)
            .map(|k| {
                Point2::new(if (k / 20) % 2 == 0 { 0.05 * (k % 20) as f64 } else { 1.0 - 0.05 * (k % 20) as f64 }, 0.0)
            })
            .collect();
        let osc = DriveFacts { trace: &back_and_forth, failures: &[], ..facts };
        assert_eq!(classify(&osc).last().map(|c| c.cause), Some(Cause::Oscillation));
    }
}
