//! The simulated-time schedule: one thread, a virtual clock advanced by one control period per
//! tick.

use std::sync::Arc;
use std::time::Instant;

use std::time::Duration;

use vltgs_vlm::{Selection, Selector, VlmError};

use super::{Guard, LoopConfig, LoopReport, LoopSink, ReplanRecord, Steer, TickRecord, control_tick, stop_after};
use crate::HuskyError;
use crate::control::{Controller, Replan};
use crate::perception::{GoalResolver, Perception, Prepared};
use crate::robot::Robot;

/// What answers a prepared frame on the simulated clock: any [`Selector`] (it sees the
/// query: the image and the numbers drawn), or a benchmark's ground-truth oracle, which also
/// reads the prepared candidates and their pose (`vltgs_eval::closed_loop::GroundTruthOracle`; no
/// robot has what it reads).
pub trait FrameSelector {
    /// Chooses one of the numbers drawn on `prepared`'s image within `budget`.
    ///
    /// # Errors
    /// As [`Selector::select`].
    fn select_frame(&self, prepared: &Prepared, budget: Duration) -> Result<Selection, VlmError>;
}

impl<S: Selector + ?Sized> FrameSelector for S {
    fn select_frame(&self, prepared: &Prepared, budget: Duration) -> Result<Selection, VlmError> {
        self.select_within(&prepared.query, budget)
    }
}

/// Runs the loop on a simulated clock: `config.period` per tick, as fast as the machine goes.
/// Each answer is applied `config.simulated_latency` after its frame (simulated time), or after
/// the selector's measured latency when that is longer. The watchdogs work as in
/// [`super::run_realtime`], on the simulated clock. However it ends, the robot is then stopped.
pub fn run_simulated(
    robot: &mut dyn Robot,
    perception: &mut Perception,
    selector: &dyn FrameSelector,
    goal: &mut GoalResolver,
    controller: &mut Controller,
    config: &LoopConfig,
    sink: &mut dyn LoopSink,
) -> Result<LoopReport, HuskyError> {
    let mut guard = Guard::new(config, goal);
    stop_after(robot, config.watchdog.stop_repeat_s, |robot, clock| {
        let mut report = LoopReport::default();
        let mut pending: Option<(Arc<Prepared>, Result<Selection, VlmError>, f64)> = None;
        let period = config.period.as_secs_f64();
        let mut k: u64 = 0;
        let result = loop {
            let now_s = k as f64 * period;
            clock.set(now_s);
            let tick = match guard.sense(robot, now_s, config, sink, &mut report) {
                Ok(Some(t)) => t,
                Ok(None) => break Ok(()),
                Err(e) => break Err(e),
            };
            if tick.relocated {
                // An operator put the robot elsewhere: what was pooled, tracked or asked is about
                // another place.
                perception.reset();
                pending = None;
                if let Err(e) = controller.reset() {
                    break Err(e);
                }
            }
            let mut switched = None;
            if let Some(mut frame) = tick.frame.clone() {
                let planning = controller.plans();
                let result = goal.in_robot_frame(&frame).and_then(|g| {
                    let cycle_starts = pending.is_none();
                    if !(planning || cycle_starts || perception.pool_due(frame.stamp_s)) {
                        return Ok(None);
                    }
                    // With the planner on, every LiDAR frame is generated on and re-scored.
                    let generation = perception.generate(&frame)?;
                    if planning {
                        let replan = controller.replan(&generation, g, now_s)?;
                        if let (Replan::Switched { .. }, Some(choice)) = (&replan, controller.current()) {
                            report.switches += 1;
                            switched = Some(ReplanRecord { now_s, choice: choice.clone(), replan });
                        }
                    }
                    // A generation enters the pool only when a selection cycle starts (Algorithm 1),
                    // or as often as the profile's `candidates.pool_period_s` asks.
                    if !cycle_starts {
                        if perception.pool_due(frame.stamp_s) {
                            perception.pool(&generation)?;
                        }
                        return Ok(None);
                    }
                    perception.pool(&generation)?;
                    if frame.image.is_none() {
                        frame.image = robot.camera_image()?;
                        frame.image_stamp_s = frame.image.as_ref().map(|_| frame.stamp_s);
                    }
                    perception.prepare(&frame, g).map(Some)
                });
                match result {
                    Ok(Some(p)) => {
                        let (answer, apply_at) = match p.unaskable() {
                            // No (current) camera image: no question, decided at once.
                            Some(why) => (Err(why), now_s),
                            None => {
                                let answer = selector.select_frame(&p, config.selector_budget);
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
            if let Some(r) = switched
                && let Err(e) = sink.replan(&r)
            {
                break Err(e);
            }
            if pending.as_ref().is_some_and(|(_, _, at)| now_s + 1e-9 >= *at) {
                let Some((p, result, _)) = pending.take() else { unreachable!("checked just above") };
                let steer = Steer { config, controller: &mut *controller, report: &mut report, sink: &mut *sink };
                if let Err(e) = steer.decide(p, result, now_s) {
                    break Err(e);
                }
            }
            let work = Instant::now();
            let (command, status) = match control_tick(robot, controller, now_s, &tick) {
                Ok(x) => x,
                Err(e) => break Err(e),
            };
            report.ticks += 1;
            report.max_tick_gap_s = period;
            if let Err(e) = sink.tick(&TickRecord {
                now_s,
                command,
                status,
                tracking: controller.current().map(|c| c.id),
                recovery: controller.recovery(),
                work: work.elapsed(),
            }) {
                break Err(e);
            }
            report.duration_s = now_s;
            if guard.at_goal(command, &mut report) {
                break Ok(());
            }
            if tick.finished || now_s >= config.max_duration.as_secs_f64() {
                break Ok(());
            }
            k += 1;
        };
        guard.totals(&mut report);
        report.recoveries = controller.recoveries();
        report.looks = controller.looks();
        result.map(|()| report)
    })
}
