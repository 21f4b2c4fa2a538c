//! The schedules of Algorithm 1: a real-time one (live robots, replays) and a simulated-time
//! one (closed loop in vltgs-sim).
//!
//! Real time ([`run_realtime`]): the calling thread is the control thread, ticking the DWA at
//! the profile's rate on absolute deadlines. A perception thread runs the generator on every
//! LiDAR frame and, whenever the selector is idle, prepares the next query. The selector runs on
//! its own worker ([`AsyncSelection`]) with at most one request in flight; the control thread
//! polls it once per tick (never blocking), applies the answer and at once asks for the next
//! query, as the paper re-prompts.
//!
//! Simulated time ([`run_simulated`]): one thread, a virtual clock advanced by one control
//! period per tick. Each answer is applied [`LoopConfig::simulated_latency`] after its frame (at
//! least the selector's real latency), which models a VLM without waiting for one.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::time::Duration;

use vltgs_core::{PointCloud, Twist2};
use vltgs_dwa::TrackStatus;
use vltgs_vlm::{Selection, VlmError};

use crate::HuskyError;
use crate::control::{Controller, Outcome, resolve};
use crate::perception::{Goal, GoalResolver, Prepared};
use crate::profile::WatchdogProfile;
pub use crate::records::{Collect, DecisionRecord, LoopSink, NoSink, ReplanRecord, TickRecord};

use crate::robot::Robot;
use crate::watchdog::{Tick, Watchdog};

mod jitter;
mod realtime;
mod simulated;
mod threaded;

pub use jitter::Jitter;
pub use realtime::run_realtime;
pub use simulated::{FrameSelector, run_simulated};
pub use threaded::ThreadedSink;

/// Scheduling limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Control period (1 / 20 Hz by default).
    pub period: Duration,
    /// Time limit of one selection, handed to the selector as its deadline.
    pub selector_budget: Duration,
    /// An answer about a frame older than this is late.
    pub max_answer_age: Duration,
    /// Stop after this long on the loop's clock, whatever the robot says.
    pub max_duration: Duration,
    /// [`run_simulated`] only: each answer is applied this long (simulated time) after its
    /// frame, or after the selector's measured latency when that is longer.
    pub simulated_latency: Duration,
    /// Input ages, the fault timeout and the stop's repetition ([`crate::watchdog`]).
    pub watchdog: WatchdogProfile,
    /// The run ends (after braking to a stop) once a frame puts the goal this close to the
    /// robot, metres (1 m by default; the simulator's arrival radius).
    pub arrival_radius_m: f64,
}

impl LoopConfig {
    /// The profile's rate and selector limits, at most `max_duration`.
    pub fn from_profile(profile: &crate::Profile, max_duration: Duration) -> Self {
        LoopConfig {
            period: profile.control_period(),
            selector_budget: Duration::from_secs_f64(profile.selector.deadline_s),
            max_answer_age: Duration::from_secs_f64(profile.selector.max_answer_age_s),
            max_duration,
            simulated_latency: Duration::from_secs(2),
            watchdog: profile.watchdog,
            arrival_radius_m: 1.0,
        }
    }
}

/// Totals of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopReport {
    /// Control cycles run.
    pub ticks: u64,
    /// Selections resolved.
    pub decisions: usize,
    /// Answers applied.
    pub applied: usize,
    /// Heuristic fallbacks.
    pub fallbacks: usize,
    /// Failed or late answers with the current path kept.
    pub kept: usize,
    /// Longest time between two consecutive control cycles (real time: wall clock), seconds.
    pub max_tick_gap_s: f64,
    /// Control deadlines skipped because the loop was late past half a period (real time
    /// only: a late loop skips ahead rather than run cycles back to back).
    pub missed_ticks: u64,
    /// How late each control cycle started after its deadline (real time only).
    pub jitter: Jitter,
    /// Faults that made the robot brake ([`crate::watchdog`]).
    pub faults: usize,
    /// Messages dropped per topic (`robot` for failed `sense` calls).
    pub dropped: BTreeMap<String, u64>,
    /// Selections abandoned because the selector did not answer by its deadline and a grace
    /// period (a hung selector; the loop tracked on, without asking again until it returned).
    pub abandoned: usize,
    /// Times the fast planner switched to another path ([`crate::Controller::replan`]).
    pub switches: usize,
    /// Recoveries started (progress stalled).
    pub recoveries: usize,
    /// Turns to look towards a goal out of the camera's view (`[planner] look_s`).
    pub looks: usize,
    /// A frame put the goal within [`LoopConfig::arrival_radius_m`].
    pub arrived: bool,
    /// The run ended because the operator asked ([`crate::Sensed::stop_requested`]).
    pub operator_stop: bool,
    /// Loop time at the end, seconds.
    pub duration_s: f64,
}

impl LoopReport {
    fn count(&mut self, outcome: &Outcome) {
        self.decisions += 1;
        match outcome {
            Outcome::Applied(_) => self.applied += 1,
            Outcome::Fallback { .. } => self.fallbacks += 1,
            Outcome::Kept { .. } => self.kept += 1,
        }
    }
}

/// The control side's guard of a run, the same in both schedules: the watchdogs, the
/// operator's stop, and the arrival at the goal.
struct Guard {
    watchdog: Watchdog,
    arrival: GoalResolver,
    arrived: bool,
}

impl Guard {
    fn new(config: &LoopConfig, goal: &GoalResolver) -> Self {
        Guard {
            watchdog: Watchdog::new(config.watchdog, matches!(goal.goal(), Goal::Gps(_))),
            // Placed on every frame (the perception side sees only the frames it prepares).
            arrival: goal.clone(),
            arrived: false,
        }
    }

    /// What the control side may use at `now_s`, braking at the goal; `None` when the
    /// operator asked to stop.
    fn sense(
        &mut self,
        robot: &mut dyn Robot,
        now_s: f64,
        config: &LoopConfig,
        sink: &mut dyn LoopSink,
        report: &mut LoopReport,
    ) -> Result<Option<Tick>, HuskyError> {
        let mut tick = self.watchdog.observe(now_s, robot.sense(now_s), sink)?;
        if tick.stop_requested {
            report.operator_stop = true;
            return Ok(None);
        }
        if let Some(frame) = &tick.frame {
            let near = self.arrival.in_robot_frame(frame).is_ok_and(|g| g.coords.norm() <= config.arrival_radius_m);
            self.arrived |= near;
        }
        // At the goal: brake to a stop, then end.
        tick.halt |= self.arrived;
        Ok(Some(tick))
    }

    /// Whether the run is over at the goal (arrived, and the stop commanded).
    fn at_goal(&self, command: Twist2, report: &mut LoopReport) -> bool {
        report.arrived = self.arrived && command == Twist2::ZERO;
        report.arrived
    }

    fn totals(&self, report: &mut LoopReport) {
        report.faults = self.watchdog.faults();
        report.dropped = self.watchdog.dropped();
    }
}

/// One control cycle: track (or, with a fault active, brake) and send the command.
fn control_tick(
    robot: &mut dyn Robot,
    controller: &mut Controller,
    now_s: f64,
    tick: &Tick,
) -> Result<(Twist2, TrackStatus), HuskyError> {
    let status = if tick.halt {
        controller.halt()?
    } else {
        let empty = PointCloud::default();
        controller.tick(now_s, tick.odom_from_robot, tick.scan.as_deref().unwrap_or(&empty))?
    };
    let command = status.command();
    robot.command(now_s, command)?;
    Ok((command, status))
}

/// Runs `body` with the robot and, however it ends (its result, an error, a panic), stops the
/// robot ([`Robot::stop`], repeated for `repeat_s`) at the loop's last clock reading: no exit
/// leaves the robot driving its last command. A panic is resumed after the stop.
fn stop_after<T>(
    robot: &mut dyn Robot,
    repeat_s: f64,
    body: impl FnOnce(&mut dyn Robot, &Cell<f64>) -> Result<T, HuskyError>,
) -> Result<T, HuskyError> {
    let clock = Cell::new(0.0);
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| body(&mut *robot, &clock)));
    let stop = robot.stop(clock.get(), repeat_s);
    match outcome {
        Ok(result) => {
            let value = result?;
            stop.map(|()| value)
        }
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

/// What a decision acts on, in both schedules: the loop's settings, the controller the answer
/// steers, and the report and sink where it is counted and recorded.
struct Steer<'a, 'b> {
    config: &'a LoopConfig,
    controller: &'a mut Controller,
    report: &'a mut LoopReport,
    sink: &'a mut (dyn LoopSink + 'b),
}

impl Steer<'_, '_> {
    /// What an answer (or the reason there is none) does at `now_s`: resolved against the
    /// frame's age, applied to the controller, counted and recorded.
    fn decide(self, p: Arc<Prepared>, result: Result<Selection, VlmError>, now_s: f64) -> Result<(), HuskyError> {
        let age = Duration::from_secs_f64((now_s - p.stamp_s).max(0.0));
        let outcome = resolve(&p, &result, age, self.config.max_answer_age, self.controller.is_tracking());
        if let Some(c) = outcome.choice() {
            self.controller.apply(c)?;
        }
        self.report.count(&outcome);
        self.sink.decision(&DecisionRecord { prepared: p, result, outcome, applied_at_s: now_s })
    }
}
