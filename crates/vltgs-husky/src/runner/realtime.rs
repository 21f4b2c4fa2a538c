//! The real-time schedule: the calling thread ticks the controller on absolute deadlines; the
//! generator and the selector run on their own threads.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::mpsc::{self, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vltgs_core::{Point2, Twist2};
use vltgs_vlm::{AsyncSelection, Selector, VlmError};

use super::jitter::JitterMeter;
use super::{Guard, LoopConfig, LoopReport, LoopSink, TickRecord, control_tick, decide, stop_after};
use crate::HuskyError;
use crate::control::{Controller, Replan};
use crate::perception::{Generation, GoalResolver, Perception, Prepared, SensorFrame};
use crate::robot::Robot;

/// A selection is abandoned this long after its budget: a selector that ignores its deadline
/// must not freeze the choice of paths for good.
const ABANDON_GRACE: Duration = Duration::from_secs(1);

enum FromPerception {
    /// A frame's generation and the goal in its robot frame, for the fast planner.
    Generated(Box<Generation>, Point2),
    Prepared(Box<Prepared>),
    /// Preparing a query failed.
    Failed(f64, HuskyError),
    /// Pooling a frame between cycles failed (no query was waiting on it).
    PoolFailed(f64, HuskyError),
}

/// Runs the loop in real time until the robot finishes (and no selection is in flight) or
/// `config.max_duration` passes, then stops the robot (also on error and panic). The robot is
/// used from the calling thread only.
///
/// The watchdogs ([`crate::watchdog`]) brake the robot while an input is stale and end the
/// run when a fault lasts; a perception thread that dies is such a fault. A late cycle is run
/// once and the deadlines it overran are skipped ([`LoopReport::missed_ticks`]).
pub fn run_realtime(
    robot: &mut dyn Robot,
    perception: Perception,
    selector: impl Selector + 'static,
    goal: GoalResolver,
    controller: &mut Controller,
    config: &LoopConfig,
    sink: &mut dyn LoopSink,
) -> Result<LoopReport, HuskyError> {
    let mut guard = Guard::new(config, &goal);
    let perception_slot: RefCell<Option<JoinHandle<()>>> = RefCell::new(None);
    let slot = &perception_slot;
    let result = stop_after(robot, config.watchdog.stop_repeat_s, move |robot, clock| {
        let perception_slot = slot;
        let mut worker = AsyncSelection::spawn(selector);
        let (frame_tx, frame_rx) = mpsc::channel::<(SensorFrame, bool)>();
        let (prep_tx, prep_rx) = mpsc::channel::<FromPerception>();
        let planning = controller.plans();
        let mut perception_thread = Some(spawn_perception(perception, goal, planning, frame_rx, prep_tx)?);
        let mut jitter = JitterMeter::new();
        let period = config.period.as_secs_f64();

        let start = Instant::now();
        let mut report = LoopReport::default();
        let mut want_query = true; // the control side asked for a query and none has arrived yet
        let mut asked = false; // a frame was sent with want_query since the last prepared query
        let mut in_flight: Option<(Arc<Prepared>, Instant)> = None;
        let mut abandoned = false; // the worker still runs a selection the loop gave up on
        let mut last_tick: Option<Instant> = None;
        let mut k: u64 = 0;
        let result = 'ticks: loop {
            let deadline = start + config.period.saturating_mul(u32::try_from(k).unwrap_or(u32::MAX));
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
            let tick_start = Instant::now();
            jitter.add(tick_start.saturating_duration_since(deadline).as_secs_f64());
            let now_s = tick_start.duration_since(start).as_secs_f64();
            clock.set(now_s);
            if let Some(prev) = last_tick {
                report.max_tick_gap_s = report.max_tick_gap_s.max(tick_start.duration_since(prev).as_secs_f64());
            }
            last_tick = Some(tick_start);

            let tick = match guard.sense(robot, now_s, config, sink, &mut report) {
                Ok(Some(t)) => t,
                Ok(None) => break Ok(()),
                Err(e) => break Err(e),
            };
            if tick.relocated
                && let Err(e) = controller.reset()
            {
                break Err(e);
            }
            if let Some(mut frame) = tick.frame.clone() {
                let ask = want_query && !asked;
                if ask && frame.image.is_none() {
                    match robot.camera_image() {
                        Ok(img) => {
                            frame.image_stamp_s = img.as_ref().map(|_| frame.stamp_s);
                            frame.image = img;
                        }
                        Err(e) => sink.perception_error(frame.stamp_s, &e),
                    }
                }
                asked |= ask;
                if ask || planning {
                    guard.watchdog.perception_sent(now_s);
                }
                if frame_tx.send((frame, ask)).is_err() {
                    guard.watchdog.raise_permanent(perception_death(&mut perception_thread));
                }
            }
            loop {
                let msg = match prep_rx.try_recv() {
                    Ok(msg) => msg,
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        guard.watchdog.raise_permanent(perception_death(&mut perception_thread));
                        break;
                    }
                };
                guard.watchdog.perception_answered();
                match msg {
                    FromPerception::Generated(g, goal) => match controller.replan(&g, goal, now_s) {
                        Ok(Replan::Switched { .. }) => report.switches += 1,
                        Ok(_) => {}
                        Err(e) => sink.perception_error(g.stamp_s, &e),
                    },
                    FromPerception::Prepared(p) => {
                        asked = false;
                        if let Some(why) = p.unaskable() {
                            // No (current) camera image: no question; decide now, as a failed answer would.
                            let decided = decide(Arc::from(p), Err(why), now_s, config, controller, &mut report, sink);
                            if let Err(e) = decided {
                                break 'ticks Err(e);
                            }
                            continue;
                        }
                        if in_flight.is_some() {
                            continue;
                        }
                        let p: Arc<Prepared> = Arc::from(p);
                        if worker.is_busy() {
                            // Still stuck on a question given up on: decide without the selector.
                            if let Err(e) = decide(p, Err(VlmError::Busy), now_s, config, controller, &mut report, sink)
                            {
                                break 'ticks Err(e);
                            }
                        } else if let Err(e) = worker.submit(p.query.clone(), config.selector_budget) {
                            sink.perception_error(p.stamp_s, &HuskyError::Vlm(e));
                        } else {
                            want_query = false;
                            in_flight = Some((p, Instant::now()));
                        }
                    }
                    FromPerception::Failed(stamp, e) => {
                        asked = false;
                        sink.perception_error(stamp, &e);
                    }
                    FromPerception::PoolFailed(stamp, e) => sink.perception_error(stamp, &e),
                }
            }
            if let Some(result) = worker.poll() {
                if abandoned {
                    // The answer to a selection given up on: too late to mean anything.
                    abandoned = false;
                } else if let Some((p, _)) = in_flight.take()
                    && let Err(e) = decide(p, result, now_s, config, controller, &mut report, sink)
                {
                    break Err(e);
                }
                want_query = true;
            } else if let Some((_, sent)) = &in_flight
                && sent.elapsed() > config.selector_budget.saturating_add(ABANDON_GRACE)
            {
                // A selector that ignores its deadline: decide as for a late answer, track on.
                let (p, sent) = in_flight.take().unwrap_or_else(|| unreachable!("matched just above"));
                let late = VlmError::DeadlineExceeded {
                    elapsed: sent.elapsed(),
                    attempts: 1,
                    last: "the selector did not return by its deadline; the loop gave up on it".into(),
                };
                abandoned = true;
                want_query = true;
                report.abandoned += 1;
                if let Err(e) = decide(p, Err(late), now_s, config, controller, &mut report, sink) {
                    break Err(e);
                }
            }
            let (command, status) = match control_tick(robot, controller, now_s, &tick) {
                Ok(x) => x,
                Err(e) => break Err(e),
            };
            report.ticks += 1;
            let record = TickRecord {
                now_s,
                command,
                status,
                tracking: controller.current().map(|c| c.id),
                recovery: controller.recovery(),
                work: tick_start.elapsed(),
            };
            if let Err(e) = sink.tick(&record) {
                break Err(e);
            }
            report.duration_s = now_s;
            if let Some(cause) = guard.watchdog.permanent()
                && command == Twist2::ZERO
            {
                let seconds = now_s - guard.watchdog.fault_since().unwrap_or(now_s);
                break Err(HuskyError::Fault { cause: cause.to_string(), seconds });
            }
            if guard.at_goal(command, &mut report) {
                break Ok(());
            }
            let done = tick.finished && in_flight.is_none() && !asked;
            if done || now_s >= config.max_duration.as_secs_f64() {
                break Ok(());
            }
            // A late cycle skips the deadlines it overran by more than half a period instead
            // of running cycles back to back to catch up.
            let elapsed = start.elapsed().as_secs_f64();
            let next = (((elapsed - 0.5 * period) / period).ceil().max(0.0) as u64).max(k + 1);
            report.missed_ticks += next - k - 1;
            k = next;
        };
        drop(frame_tx);
        // Joined after the stop (below): the thread may be wedged.
        *perception_slot.borrow_mut() = perception_thread;
        report.jitter = jitter.summary();
        guard.totals(&mut report);
        report.recoveries = controller.recoveries();
        result.map(|()| report)
    });
    // The stop is out; now the perception thread, which exits once its channel closes (it may
    // be finishing a frame). A wedged one is left behind rather than waited on for ever.
    if let Some(t) = perception_slot.into_inner() {
        let waited = Instant::now();
        while !t.is_finished() && waited.elapsed() < PERCEPTION_JOIN_GRACE {
            std::thread::sleep(Duration::from_millis(5));
        }
        if t.is_finished() {
            let _ = t.join();
        }
    }
    result
}

/// How long the loop waits for the perception thread after the stop before it leaves it.
const PERCEPTION_JOIN_GRACE: Duration = Duration::from_secs(1);

/// The perception thread: generation on every frame when the fast planner runs (`planning`),
/// else only when a selection cycle starts; pooling when a cycle starts.
fn spawn_perception(
    mut perception: Perception,
    mut goal: GoalResolver,
    planning: bool,
    frame_rx: mpsc::Receiver<(SensorFrame, bool)>,
    prep_tx: mpsc::Sender<FromPerception>,
) -> Result<JoinHandle<()>, HuskyError> {
    std::thread::Builder::new()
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
                let pool_due = perception.pool_due(frame.stamp_s);
                if !(want_query || planning || pool_due) {
                    continue;
                }
                let generated = goal.in_robot_frame(&frame).and_then(|g| Ok((perception.generate(&frame)?, g)));
                let (generation, g) = match generated {
                    Ok(x) => x,
                    Err(e) => {
                        let msg = if want_query {
                            FromPerception::Failed(frame.stamp_s, e)
                        } else {
                            FromPerception::PoolFailed(frame.stamp_s, e)
                        };
                        if prep_tx.send(msg).is_err() {
                            break;
                        }
                        continue;
                    }
                };
                if planning && prep_tx.send(FromPerception::Generated(Box::new(generation.clone()), g)).is_err() {
                    break;
                }
                if !want_query {
                    // A profile may pool more often than once per cycle (`candidates.pool_period_s`).
                    if pool_due
                        && let Err(e) = perception.pool(&generation)
                        && prep_tx.send(FromPerception::PoolFailed(frame.stamp_s, e)).is_err()
                    {
                        break;
                    }
                    continue;
                }
                let result = perception.pool(&generation).and_then(|()| perception.prepare(&frame, g));
                let msg = match result {
                    Ok(p) => FromPerception::Prepared(Box::new(p)),
                    Err(e) => FromPerception::Failed(frame.stamp_s, e),
                };
                if prep_tx.send(msg).is_err() {
                    break;
                }
            }
        })
        .map_err(|e| HuskyError::file("perception thread", e))
}

/// Why the perception thread is gone (it ends early only by a panic).
fn perception_death(thread: &mut Option<JoinHandle<()>>) -> String {
    let why = match thread.take().map(JoinHandle::join) {
        Some(Err(panic)) => panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into()),
        _ => "it ended".into(),
    };
    format!("the perception thread died ({why})")
}
