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
use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use vltgs_core::{PointCloud, Twist2};
use vltgs_dwa::TrackStatus;
use vltgs_vlm::{AsyncSelection, Selection, Selector, VlmError};

use crate::HuskyError;
use crate::control::{Controller, Outcome, resolve};
use crate::perception::{GoalResolver, Perception, Prepared, SensorFrame};
use crate::robot::Robot;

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
        }
    }
}

/// One selection, from the frame to what it did.
#[derive(Debug, Clone)]
pub struct DecisionRecord {
    /// What the selector was shown.
    pub prepared: Arc<Prepared>,
    /// Its answer, or why there was none.
    pub result: Result<Selection, String>,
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
    pub tracking: Option<u32>,
    /// Time the cycle's work took (sense, DWA, command).
    pub work: Duration,
}

/// Observes a run (logs, pictures, checks). Every method has an empty default.
pub trait LoopSink {
    /// A selection came back (or failed) and was resolved.
    fn decision(&mut self, _record: &DecisionRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// A control cycle ran.
    fn tick(&mut self, _record: &TickRecord) -> Result<(), HuskyError> {
        Ok(())
    }
    /// Perception failed on a frame (the loop goes on).
    fn perception_error(&mut self, _stamp_s: f64, _error: &HuskyError) {}
}

/// A sink that keeps nothing.
#[derive(Debug, Default)]
pub struct NoSink;
impl LoopSink for NoSink {}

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

fn control_tick(
    robot: &mut dyn Robot,
    controller: &mut Controller,
    now_s: f64,
    odom: vltgs_core::Pose2,
    scan: Option<&PointCloud>,
) -> Result<(Twist2, TrackStatus), HuskyError> {
    let empty = PointCloud::default();
    let status = controller.tick(odom, scan.unwrap_or(&empty))?;
    let command = status.command();
    robot.command(now_s, command)?;
    Ok((command, status))
}

enum FromPerception {
    Prepared(Box<Prepared>),
    Failed(f64, HuskyError),
}

/// Runs `body` with the robot and, however it ends (its result, an error, a panic), commands
/// [`Twist2::ZERO`] at the loop's last clock reading: no exit leaves the robot driving its last
/// command. A panic is resumed after the stop.
fn stop_after<T>(
    robot: &mut dyn Robot,
    body: impl FnOnce(&mut dyn Robot, &Cell<f64>) -> Result<T, HuskyError>,
) -> Result<T, HuskyError> {
    let clock = Cell::new(0.0);
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| body(&mut *robot, &clock)));
    let stop = robot.command(clock.get(), Twist2::ZERO);
    match outcome {
        Ok(result) => {
            let value = result?;
            stop.map(|()| value)
        }
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

/// Runs the loop in real time until the robot finishes (and no selection is in flight) or
/// `config.max_duration` passes, then stops the robot (also on error and panic). The robot is
/// used from the calling thread only.
pub fn run_realtime(
    robot: &mut dyn Robot,
    mut perception: Perception,
    selector: impl Selector + 'static,
    goal: GoalResolver,
    controller: &mut Controller,
    config: &LoopConfig,
    sink: &mut dyn LoopSink,
) -> Result<LoopReport, HuskyError> {
    stop_after(robot, move |robot, clock| {
        let mut worker = AsyncSelection::spawn(selector);
        let (frame_tx, frame_rx) = mpsc::channel::<(SensorFrame, bool)>();
        let (prep_tx, prep_rx) = mpsc::channel::<FromPerception>();
        let mut goal = goal;
        let perception_thread = std::thread::Builder::new()
            .name("vltgs-husky-perception".into())
            .spawn(move || {
                while let Ok(mut job) = frame_rx.recv() {
                    // Behind? Take the newest frame; a query is wanted if any queued frame asked.
                    while let Ok(newer) = frame_rx.try_recv() {
                        job = (newer.0, job.1 || newer.1);
                    }
                    let (frame, want_query) = job;
                    // Algorithm 1 pools the generations of consecutive *selection cycles*: a frame
                    // enters the candidate buffer only when a cycle starts (a query is wanted), so
                    // the t pooled generations are one selector answer apart, not one LiDAR frame.
                    if !want_query {
                        continue;
                    }
                    let result = goal.in_robot_frame(&frame).and_then(|g| {
                        perception.push(&frame)?;
                        perception.prepare(&frame, g).map(Some)
                    });
                    let msg = match result {
                        Ok(Some(p)) => FromPerception::Prepared(Box::new(p)),
                        Ok(None) => continue,
                        Err(e) => FromPerception::Failed(frame.stamp_s, e),
                    };
                    if prep_tx.send(msg).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| HuskyError::file("perception thread", e))?;

        let start = Instant::now();
        let mut report = LoopReport::default();
        let mut want_query = true; // the control side asked for a query and none has arrived yet
        let mut asked = false; // a frame was sent with want_query since the last prepared query
        let mut in_flight: Option<Arc<Prepared>> = None;
        let mut last_tick: Option<Instant> = None;
        let mut k: u32 = 0;
        let result = 'ticks: loop {
            let deadline = start + config.period * k;
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
            let tick_start = Instant::now();
            let now_s = tick_start.duration_since(start).as_secs_f64();
            clock.set(now_s);
            if let Some(prev) = last_tick {
                report.max_tick_gap_s = report.max_tick_gap_s.max(tick_start.duration_since(prev).as_secs_f64());
            }
            last_tick = Some(tick_start);

            let sensed = match robot.sense(now_s) {
                Ok(s) => s,
                Err(e) => break Err(e),
            };
            if let Some(mut frame) = sensed.frame.clone() {
                let ask = want_query && !asked;
                if ask && frame.image.is_none() {
                    match robot.camera_image() {
                        Ok(img) => frame.image = img,
                        Err(e) => break Err(e),
                    }
                }
                asked |= ask;
                // The perception thread ends only with this function: a send cannot fail before.
                let _ = frame_tx.send((frame, ask));
            }
            while let Ok(msg) = prep_rx.try_recv() {
                match msg {
                    FromPerception::Prepared(p) => {
                        asked = false;
                        if let Some(why) = p.unaskable() {
                            // No camera image: no question; decide now, as a failed answer would.
                            let decided = decide(Arc::from(p), Err(why), now_s, config, controller, &mut report, sink);
                            if let Err(e) = decided {
                                break 'ticks Err(e);
                            }
                            continue;
                        }
                        if !worker.is_busy() && in_flight.is_none() {
                            let p: Arc<Prepared> = Arc::from(p);
                            if let Err(e) = worker.submit(p.query.clone(), config.selector_budget) {
                                sink.perception_error(p.stamp_s, &HuskyError::Vlm(e));
                            } else {
                                want_query = false;
                                in_flight = Some(p);
                            }
                        }
                    }
                    FromPerception::Failed(stamp, e) => {
                        asked = false;
                        sink.perception_error(stamp, &e);
                    }
                }
            }
            if let Some(result) = worker.poll() {
                if let Some(p) = in_flight.take()
                    && let Err(e) = decide(p, result, now_s, config, controller, &mut report, sink)
                {
                    break Err(e);
                }
                want_query = true;
            }
            let (command, status) =
                match control_tick(robot, controller, now_s, sensed.odom_from_robot, sensed.scan.as_deref()) {
                    Ok(x) => x,
                    Err(e) => break Err(e),
                };
            report.ticks += 1;
            let record = TickRecord {
                now_s,
                command,
                status,
                tracking: controller.current().map(|c| c.id),
                work: tick_start.elapsed(),
            };
            if let Err(e) = sink.tick(&record) {
                break Err(e);
            }
            report.duration_s = now_s;
            let done = sensed.finished && in_flight.is_none() && !asked;
            if done || now_s >= config.max_duration.as_secs_f64() {
                break Ok(());
            }
            k += 1;
        };
        drop(frame_tx);
        // The thread exits once its channel closes; it may be finishing one frame.
        let _ = perception_thread.join();
        result.map(|()| report)
    })
}

/// What an answer (or the reason there is none) does at `now_s`: resolved against the frame's
/// age, applied to the controller, counted and recorded.
fn decide(
    p: Arc<Prepared>,
    result: Result<Selection, VlmError>,
    now_s: f64,
    config: &LoopConfig,
    controller: &mut Controller,
    report: &mut LoopReport,
    sink: &mut dyn LoopSink,
) -> Result<(), HuskyError> {
    let age = Duration::from_secs_f64((now_s - p.stamp_s).max(0.0));
    let outcome = resolve(&p, &result, age, config.max_answer_age, controller.is_tracking());
    if let Some(c) = outcome.choice() {
        controller.apply(c)?;
    }
    report.count(&outcome);
    sink.decision(&DecisionRecord {
        prepared: p,
        result: result.map_err(|e| e.to_string()),
        outcome,
        applied_at_s: now_s,
    })
}

/// Runs the loop on a simulated clock: `config.period` per tick, as fast as the machine goes.
/// Each answer is applied `config.simulated_latency` after its frame (simulated time), or after
/// the selector's measured latency when that is longer. However it ends, the robot is then
/// stopped.
pub fn run_simulated(
    robot: &mut dyn Robot,
    perception: &mut Perception,
    selector: &dyn Selector,
    goal: &mut GoalResolver,
    controller: &mut Controller,
    config: &LoopConfig,
    sink: &mut dyn LoopSink,
) -> Result<LoopReport, HuskyError> {
    stop_after(robot, |robot, clock| {
        let mut report = LoopReport::default();
        let mut pending: Option<(Arc<Prepared>, Result<Selection, VlmError>, f64)> = None;
        let period = config.period.as_secs_f64();
        let mut k: u64 = 0;
        loop {
            let now_s = k as f64 * period;
            clock.set(now_s);
            let sensed = robot.sense(now_s)?;
            if let Some(mut frame) = sensed.frame.clone() {
                // A generation enters the pool only when a selection cycle starts (Algorithm 1).
                let result = goal.in_robot_frame(&frame).and_then(|g| {
                    if pending.is_some() {
                        return Ok(None);
                    }
                    perception.push(&frame)?;
                    if frame.image.is_none() {
                        frame.image = robot.camera_image()?;
                    }
                    perception.prepare(&frame, g).map(Some)
                });
                match result {
                    Ok(Some(p)) => {
                        let (answer, apply_at) = match p.unaskable() {
                            // No camera image: no question, decided at once.
                            Some(why) => (Err(why), now_s),
                            None => {
                                let answer = selector.select_within(&p.query, config.selector_budget);
                                let measured = answer.as_ref().map_or(config.selector_budget, |s| s.latency);
                                (answer, now_s + config.simulated_latency.max(measured).as_secs_f64())
                            }
                        };
                        pending = Some((Arc::new(p), answer, apply_at));
                    }
                    Ok(None) => {}
                    Err(e) => sink.perception_error(frame.stamp_s, &e),
                }
            }
            if pending.as_ref().is_some_and(|(_, _, at)| now_s + 1e-9 >= *at) {
                let Some((p, result, _)) = pending.take() else { unreachable!("checked just above") };
                decide(p, result, now_s, config, controller, &mut report, sink)?;
            }
            let work = Instant::now();
            let (command, status) =
                control_tick(robot, controller, now_s, sensed.odom_from_robot, sensed.scan.as_deref())?;
            report.ticks += 1;
            report.max_tick_gap_s = period;
            sink.tick(&TickRecord {
                now_s,
                command,
                status,
                tracking: controller.current().map(|c| c.id),
                work: work.elapsed(),
            })?;
            report.duration_s = now_s;
            if sensed.finished || now_s >= config.max_duration.as_secs_f64() {
                return Ok(report);
            }
            k += 1;
        }
    })
}
