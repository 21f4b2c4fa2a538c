//! What a run reports to its observers: one record per selection, control cycle, fault and
//! batch of dropped messages, and the [`LoopSink`] that receives them. A module of its own so
//! that the loop (`runner`) and the watchdogs both use it without depending on each other.

use std::sync::Arc;
use std::time::Duration;

use vltgs_core::Twist2;
use vltgs_dwa::TrackStatus;
use vltgs_vlm::{Selection, VlmError};

use crate::HuskyError;
use crate::control::{Choice, ChoiceSource, Outcome, Replan};
use crate::perception::Prepared;

/// One selection, from the frame to what it did.
#[derive(Debug, Clone)]
pub struct DecisionRecord {
    /// What the selector was shown.
    pub prepared: Arc<Prepared>,
    /// Its answer, or why there was none (typed: a deadline, a transport error, a refusal
    /// can be told apart and counted).
    pub result: Result<Selection, VlmError>,
    /// What the answer did.
    pub outcome: Outcome,
    /// Loop time at which it was applied, seconds.
    pub applied_at_s: f64,
}

/// One control cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    /// Loop time, seconds.
    pub now_s: f64,
    /// The command sent.
    pub command: Twist2,
    /// The tracker's status.
    pub status: TrackStatus,
    /// Id of the candidate tracked, if any.
    pub tracking: Option<vltgs_core::CandidateId>,
    /// The recovery phase running, if any (its command is `command`).
    pub recovery: Option<crate::control::RecoveryPhase>,
    /// Time the cycle's work took (sense, DWA, command).
    pub work: Duration,
}

/// One switch of the fast planner ([`crate::Controller::replan`]): on a LiDAR frame, another
/// path than the one tracked scored best, or the robot began heading for the goal.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanRecord {
    /// Loop time, seconds.
    pub now_s: f64,
    /// What is tracked from now on (robot frame of its generation).
    pub choice: Choice,
    /// The switch as the planner reported it ([`Replan::Switched`]).
    pub replan: Replan,
}

impl ReplanRecord {
    /// One line: who won, with which score, against the path it replaced and the selector's
    /// pick, e.g. `planner: path 3 of 5 (score 6.10, progress 6.8 m, clearance 1.4 m); tracked
    /// 4.90; pick 5.20 (2.0 m from the winner)` (a path the planner rejected, an obstacle too
    /// near it, scores `rejected`).
    pub fn summary(&self) -> String {
        let Replan::Switched { source, scores, tracked_at, advice_at } = &self.replan else {
            return "no switch".into();
        };
        let who = match source {
            ChoiceSource::Goal => return "goal: heading for the goal (the scan shows the way free)".into(),
            ChoiceSource::Selector => "selector's pick",
            ChoiceSource::Planner => "planner",
            ChoiceSource::Fallback => "fallback",
        };
        let score = |i: usize| {
            scores.get(i).filter(|s| !s.rejected).map_or("rejected".to_string(), |s| format!("{:.2}", s.total))
        };
        let won = self.choice.id.index();
        let generated = self.replan.generated();
        let mut text = match scores.get(won) {
            Some(s) if won < generated => format!(
                "{who}: path {won} of {} (score {:.2}, progress {:.1} m, clearance {:.1} m)",
                generated, s.total, s.progress_m, s.clearance_m
            ),
            Some(s) => format!(
                "{who} (score {:.2}, progress {:.1} m, clearance {:.1} m)",
                s.total, s.progress_m, s.clearance_m
            ),
            None => who.to_string(),
        };
        if let Some(t) = tracked_at {
            text.push_str(&format!("; tracked {}", score(*t)));
        }
        if let Some(a) = advice_at.filter(|&a| a != won) {
            let away = scores.get(won).map_or(0.0, |s| s.advice_m);
            text.push_str(&format!("; pick {} ({away:.1} m from the winner)", score(a)));
        }
        text
    }
}

/// Observes a run (logs, pictures, checks). Every method has an empty default.
pub trait LoopSink {
    /// A selection came back (or failed) and was resolved.
    fn decision(&mut self, _record: &DecisionRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// The fast planner switched paths on a LiDAR frame.
    fn replan(&mut self, _record: &ReplanRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// A control cycle ran.
    fn tick(&mut self, _record: &TickRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// Perception failed on a frame (the loop goes on).
    fn perception_error(&mut self, _stamp_s: f64, _error: &HuskyError) {}
    /// A fault started (the robot brakes) or cleared ([`crate::watchdog`]).
    fn fault(&mut self, _record: &FaultRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// Messages of one topic were dropped (at most one call per topic per second).
    fn input_dropped(&mut self, _record: &DroppedRecord) -> Result<(), HuskyError> {
        Ok(())
    }
}

/// A sink that keeps every record in memory (tests, analyses of short runs).
#[derive(Debug, Default, Clone)]
pub struct Collect {
    /// Every control cycle.
    pub ticks: Vec<TickRecord>,
    /// Every decision.
    pub decisions: Vec<DecisionRecord>,
    /// Every switch of the fast planner.
    pub replans: Vec<ReplanRecord>,
    /// Every fault start and clearance.
    pub faults: Vec<FaultRecord>,
    /// Every drop record.
    pub drops: Vec<DroppedRecord>,
    /// Every perception error: the frame's stamp and the message.
    pub perception_errors: Vec<(f64, String)>,
}

impl LoopSink for Collect {
    fn decision(&mut self, record: &DecisionRecord) -> Result<(), HuskyError> {
        self.decisions.push(record.clone());
        Ok(())
    }
    fn replan(&mut self, record: &ReplanRecord) -> Result<(), HuskyError> {
        self.replans.push(record.clone());
        Ok(())
    }
    fn tick(&mut self, record: &TickRecord) -> Result<(), HuskyError> {
        self.ticks.push(*record);
        Ok(())
    }
    fn perception_error(&mut self, stamp_s: f64, error: &HuskyError) {
        self.perception_errors.push((stamp_s, error.to_string()));
    }
    fn fault(&mut self, record: &FaultRecord) -> Result<(), HuskyError> {
        self.faults.push(record.clone());
        Ok(())
    }
    fn input_dropped(&mut self, record: &DroppedRecord) -> Result<(), HuskyError> {
        self.drops.push(record.clone());
        Ok(())
    }
}

/// A sink that keeps nothing.
#[derive(Debug, Default)]
pub struct NoSink;
impl LoopSink for NoSink {}

/// A fault starting or clearing.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultRecord {
    /// Loop time, seconds.
    pub at_s: f64,
    /// What is wrong (every stale input, or the dead thread), or what was wrong when cleared.
    pub cause: String,
    /// `true` when the fault starts (the robot brakes), `false` when it clears.
    pub active: bool,
}

/// Dropped messages of one topic since its last record (at most one record a second).
#[derive(Debug, Clone, PartialEq)]
pub struct DroppedRecord {
    /// Loop time, seconds.
    pub at_s: f64,
    /// The topic.
    pub topic: String,
    /// Dropped since the last record of this topic.
    pub count: u64,
    /// Dropped on this topic since the start.
    pub total: u64,
    /// The newest reason.
    pub reason: String,
}
