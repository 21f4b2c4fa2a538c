//! The real-time schedule: the calling thread ticks the controller on absolute deadlines; the
//! generator and the selector run on their own threads.

use std::cell::{Cell, RefCell};
use std::sync::Arc;
use std::sync::mpsc::{self, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vltgs_core::{Point2, Twist2};
use vltgs_vlm::{AsyncSelection, Selector, VlmError};

use super::jitter::JitterMeter;
use super::{Guard, LoopConfig, LoopReport, LoopSink, ReplanRecord, Steer, TickRecord, control_tick, stop_after};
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
    let perception_slot: RefCell<Option<JoinHandle<()>>> = RefCell::new(None);
    let slot = &perception_slot;
    let result = stop_after(robot, config.watchdog.stop_repeat_s, move |robot, clock| {
        let mut run = RealtimeLoop::start(perception, selector, goal, controller, config, sink)?;
        let period = config.period.as_secs_f64();
        let mut k: u64 = 0;
        let result = loop {
            let deadline = run.start + config.period.saturating_mul(u32::try_from(k).unwrap_or(u32::MAX));
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
            match run.tick(robot, clock, deadline) {
                Ok(Flow::Go) => {}
                Ok(Flow::End) => break Ok(()),
                Err(e) => break Err(e),
            }
            // A late cycle skips the deadlines it overran by more than half a period instead
            // of running cycles back to back to catch up.
            let elapsed = run.start.elapsed().as_secs_f64();
            let next = (((elapsed - 0.5 * period) / period).ceil().max(0.0) as u64).max(k + 1);
            run.report.missed_ticks += next - k - 1;
            k = next;
        };
        let (report, perception_thread) = run.finish();
        // Joined after the stop (below): the thread may be wedged.
        *slot.borrow_mut() = perception_thread;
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

/// Whether the loop goes on after a cycle.
enum Flow {
    Go,
    End,
}

/// Where the selection cycle stands, seen from the control side.
struct SelectionState {
    /// The control side asked for a query and none has arrived yet.
    want_query: bool,
    /// A frame was sent with `want_query` since the last prepared query.
    asked: bool,
    /// The query the selector works on, and when it was submitted.
    in_flight: Option<(Arc<Prepared>, Instant)>,
    /// The worker still runs a selection the loop gave up on.
    abandoned: bool,
}

/// One real-time run: the control side's state between cycles. Each [`RealtimeLoop::tick`]
/// is one control cycle: sense, hand the frame to perception, take what perception and the
/// selector have finished, track, record.
struct RealtimeLoop<'r, 's> {
    config: &'r LoopConfig,
    controller: &'r mut Controller,
    sink: &'r mut (dyn LoopSink + 's),
    guard: Guard,
    report: LoopReport,
    worker: AsyncSelection,
    frame_tx: mpsc::Sender<(SensorFrame, bool)>,
    prep_rx: mpsc::Receiver<FromPerception>,
    perception_thread: Option<JoinHandle<()>>,
    /// The fast planner runs: perception generates on every frame.
    planning: bool,
    selection: SelectionState,
    jitter: JitterMeter,
    start: Instant,
    last_tick: Option<Instant>,
}

impl<'r, 's> RealtimeLoop<'r, 's> {
    /// Spawns the selector's worker and the perception thread; the clock starts now.
    fn start(
        perception: Perception,
        selector: impl Selector + 'static,
        goal: GoalResolver,
        controller: &'r mut Controller,
        config: &'r LoopConfig,
        sink: &'r mut (dyn LoopSink + 's),
    ) -> Result<Self, HuskyError> {
        let guard = Guard::new(config, &goal);
        let worker = AsyncSelection::spawn(selector);
        let (frame_tx, frame_rx) = mpsc::channel::<(SensorFrame, bool)>();
        let (prep_tx, prep_rx) = mpsc::channel::<FromPerception>();
        let planning = controller.plans();
        let perception_thread = Some(spawn_perception(perception, goal, planning, frame_rx, prep_tx)?);
        Ok(RealtimeLoop {
            config,
            controller,
            sink,
            guard,
            report: LoopReport::default(),
            worker,
            frame_tx,
            prep_rx,
            perception_thread,
            planning,
            selection: SelectionState { want_query: true, asked: false, in_flight: None, abandoned: false },
            jitter: JitterMeter::new(),
            start: Instant::now(),
            last_tick: None,
        })
    }

    /// One control cycle, started at its `deadline` (or late).
    fn tick(&mut self, robot: &mut dyn Robot, clock: &Cell<f64>, deadline: Instant) -> Result<Flow, HuskyError> {
        let tick_start = Instant::now();
        self.jitter.add(tick_start.saturating_duration_since(deadline).as_secs_f64());
        let now_s = tick_start.duration_since(self.start).as_secs_f64();
        clock.set(now_s);
        if let Some(prev) = self.last_tick {
            self.report.max_tick_gap_s = self.report.max_tick_gap_s.max(tick_start.duration_since(prev).as_secs_f64());
        }
        self.last_tick = Some(tick_start);

        let Some(tick) = self.guard.sense(robot, now_s, self.config, &mut *self.sink, &mut self.report)? else {
            return Ok(Flow::End);
        };
        if tick.relocated {
            self.controller.reset()?;
        }
        if let Some(frame) = tick.frame.clone() {
            self.send_frame(robot, frame, now_s);
        }
        self.take_perception(now_s)?;
        self.take_answer(now_s)?;
        let (command, status) = control_tick(robot, self.controller, now_s, &tick)?;
        self.report.ticks += 1;
        let record = TickRecord {
            now_s,
            command,
            status,
            tracking: self.controller.current().map(|c| c.id),
            recovery: self.controller.recovery(),
            work: tick_start.elapsed(),
        };
        self.sink.tick(&record)?;
        self.report.duration_s = now_s;
        if let Some(cause) = self.guard.watchdog.permanent()
            && command == Twist2::ZERO
        {
            let seconds = now_s - self.guard.watchdog.fault_since().unwrap_or(now_s);
            return Err(HuskyError::Fault { cause: cause.to_string(), seconds });
        }
        if self.guard.at_goal(command, &mut self.report) {
            return Ok(Flow::End);
        }
        let done = tick.finished && self.selection.in_flight.is_none() && !self.selection.asked;
        Ok(if done || now_s >= self.config.max_duration.as_secs_f64() { Flow::End } else { Flow::Go })
    }

    /// Hands a completed frame to the perception thread, with the camera's image when a query
    /// is wanted and none has been asked for yet.
    fn send_frame(&mut self, robot: &mut dyn Robot, mut frame: SensorFrame, now_s: f64) {
        let ask = self.selection.want_query && !self.selection.asked;
        if ask && frame.image.is_none() {
            match robot.camera_image() {
                Ok(img) => {
                    frame.image_stamp_s = img.as_ref().map(|_| frame.stamp_s);
                    frame.image = img;
                }
                Err(e) => self.sink.perception_error(frame.stamp_s, &e),
            }
        }
        self.selection.asked |= ask;
        if ask || self.planning {
            self.guard.watchdog.perception_sent(now_s);
        }
        if self.frame_tx.send((frame, ask)).is_err() {
            self.guard.watchdog.raise_permanent(perception_death(&mut self.perception_thread));
        }
    }

    /// What the perception thread finished since the last cycle: generations for the fast
    /// planner, queries for the selector, failures.
    fn take_perception(&mut self, now_s: f64) -> Result<(), HuskyError> {
        loop {
            let msg = match self.prep_rx.try_recv() {
                Ok(msg) => msg,
                Err(TryRecvError::Empty) => return Ok(()),
                Err(TryRecvError::Disconnected) => {
                    self.guard.watchdog.raise_permanent(perception_death(&mut self.perception_thread));
                    return Ok(());
                }
            };
            self.guard.watchdog.perception_answered();
            match msg {
                FromPerception::Generated(g, goal) => match self.controller.replan(&g, goal, now_s) {
                    Ok(replan @ Replan::Switched { .. }) => {
                        self.report.switches += 1;
                        if let Some(choice) = self.controller.current() {
                            let record = ReplanRecord { now_s, choice: choice.clone(), replan };
                            self.sink.replan(&record)?;
                        }
                    }
                    Ok(_) => {}
                    Err(e) => self.sink.perception_error(g.stamp_s, &e),
                },
                FromPerception::Prepared(p) => self.query(p, now_s)?,
                FromPerception::Failed(stamp, e) => {
                    self.selection.asked = false;
                    self.sink.perception_error(stamp, &e);
                }
                FromPerception::PoolFailed(stamp, e) => self.sink.perception_error(stamp, &e),
            }
        }
    }

    /// A prepared query: asked of the selector when it is free, else decided without it.
    fn query(&mut self, p: Box<Prepared>, now_s: f64) -> Result<(), HuskyError> {
        self.selection.asked = false;
        if let Some(why) = p.unaskable() {
            // No (current) camera image: no question; decide now, as a failed answer would.
            return self.steer().decide(Arc::from(p), Err(why), now_s);
        }
        if self.selection.in_flight.is_some() {
            return Ok(());
        }
        let p: Arc<Prepared> = Arc::from(p);
        if self.worker.is_busy() {
            // Still stuck on a question given up on: decide without the selector.
            return self.steer().decide(p, Err(VlmError::Busy), now_s);
        }
        if let Err(e) = self.worker.submit(p.query.clone(), self.config.selector_budget) {
            self.sink.perception_error(p.stamp_s, &HuskyError::Vlm(e));
        } else {
            self.selection.want_query = false;
            self.selection.in_flight = Some((p, Instant::now()));
        }
        Ok(())
    }

    /// The selector's answer, if it has one; a selection past its budget and grace is given up.
    fn take_answer(&mut self, now_s: f64) -> Result<(), HuskyError> {
        if let Some(result) = self.worker.poll() {
            self.selection.want_query = true;
            if self.selection.abandoned {
                // The answer to a selection given up on: too late to mean anything.
                self.selection.abandoned = false;
            } else if let Some((p, _)) = self.selection.in_flight.take() {
                self.steer().decide(p, result, now_s)?;
            }
            return Ok(());
        }
        let overdue = self
            .selection
            .in_flight
            .as_ref()
            .is_some_and(|(_, sent)| sent.elapsed() > self.config.selector_budget.saturating_add(ABANDON_GRACE));
        // Taken only when overdue: the query stays in flight until its answer otherwise.
        if let Some((p, sent)) = self.selection.in_flight.take_if(|_| overdue) {
            // A selector that ignores its deadline: decide as for a late answer, track on.
            let late = VlmError::DeadlineExceeded {
                elapsed: sent.elapsed(),
                attempts: 1,
                last: "the selector did not return by its deadline; the loop gave up on it".into(),
            };
            self.selection.abandoned = true;
            self.selection.want_query = true;
            self.report.abandoned += 1;
            self.steer().decide(p, Err(late), now_s)?;
        }
        Ok(())
    }

    fn steer(&mut self) -> Steer<'_, 's> {
        Steer {
            config: self.config,
            controller: &mut *self.controller,
            report: &mut self.report,
            sink: &mut *self.sink,
        }
    }

    /// The run's report, and the perception thread to join once the robot is stopped (the
    /// frame channel closes here, which ends the thread).
    fn finish(mut self) -> (LoopReport, Option<JoinHandle<()>>) {
        self.report.jitter = self.jitter.summary();
        self.guard.totals(&mut self.report);
        self.report.recoveries = self.controller.recoveries();
        self.report.looks = self.controller.looks();
        (std::mem::take(&mut self.report), self.perception_thread.take())
    }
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
