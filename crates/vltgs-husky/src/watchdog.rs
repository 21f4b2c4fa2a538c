//! The loop's watchdogs: how old each input is, what the loop does when one is too old, and
//! what becomes of input that does not decode.
//!
//! The rules (the defaults are in [`WatchdogProfile`]):
//! - **Odometry, LiDAR** (and **GPS** when the goal is a GPS fix) older than their maximum age
//!   brake the robot to a stop within the profile's deceleration ([`vltgs_dwa::PathTracker::halt`]);
//!   the path is kept and tracking resumes when fresh data arrive. A stale odometry would make
//!   the tracker believe the robot stands still and command it forward; a stale scan hides
//!   what moved into the way.
//! - A **camera** image older than its maximum age is not shown to the selector: the heuristic
//!   decides and the outcome says why (`Prepared::unaskable`). The robot keeps driving the
//!   geometrically safe candidates.
//! - A **perception thread** that holds a frame for [`WatchdogProfile::perception_max_wait_s`]
//!   without an answer (wedged in the generator, the clearance search or the overlay) brakes
//!   the robot until it answers; a dead one ends the run (below).
//! - A braking fault that lasts [`WatchdogProfile::fault_timeout_s`] ends the run
//!   ([`HuskyError::Fault`]); a fault that cannot clear (the perception thread died) ends it as
//!   soon as the robot has stopped. Either way the last command is a zero twist.
//! - A message that does not decode, and a `Robot::sense` that fails, are dropped and counted
//!   per topic ([`DroppedRecord`], at most one record per topic per second), never fatal.

use std::collections::BTreeMap;

use std::sync::Arc;

use vltgs_core::{PointCloud, Pose2};

use crate::HuskyError;
use crate::profile::WatchdogProfile;
use crate::records::LoopSink;
pub use crate::records::{DroppedRecord, FaultRecord};
use crate::robot::Sensed;
pub use crate::robot::{Arrivals, Dropped, Input};

#[derive(Debug)]
struct DropCount {
    total: u64,
    unlogged: u64,
    last_log_s: f64,
    reason: String,
}

/// What the control side may use this tick.
#[derive(Debug, Clone)]
pub struct Tick {
    /// The newest odometry (`odom_from_robot`), possibly stale when [`Tick::halt`] is set.
    pub odom_from_robot: Pose2,
    /// The newest scan.
    pub scan: Option<Arc<PointCloud>>,
    /// A frame that completed since the last tick.
    pub frame: Option<crate::SensorFrame>,
    /// The source has nothing more to give.
    pub finished: bool,
    /// Brake instead of tracking: a fault is active.
    pub halt: bool,
    /// The operator asked to stop.
    pub stop_requested: bool,
    /// The robot was put somewhere else ([`Sensed::relocated`]).
    pub relocated: bool,
}

/// Watches the inputs of one run: see the module docs.
#[derive(Debug)]
pub struct Watchdog {
    limits: WatchdogProfile,
    watch_gps: bool,
    odom: Pose2,
    scan: Option<Arc<PointCloud>>,
    arrivals: Arrivals,
    active: Option<(String, f64)>,
    permanent: Option<String>,
    dropped: BTreeMap<String, DropCount>,
    faults: usize,
    perception_waiting_s: Option<f64>,
}

impl Watchdog {
    /// A watchdog with the profile's limits; `watch_gps` when the goal is a GPS fix.
    pub fn new(limits: WatchdogProfile, watch_gps: bool) -> Self {
        Watchdog {
            limits,
            watch_gps,
            odom: Pose2::IDENTITY,
            scan: None,
            arrivals: Arrivals::default(),
            active: None,
            permanent: None,
            dropped: BTreeMap::new(),
            faults: 0,
            perception_waiting_s: None,
        }
    }

    /// A frame that wants an answer went to the perception thread at `now_s` (the wait starts
    /// with the oldest unanswered one).
    pub fn perception_sent(&mut self, now_s: f64) {
        self.perception_waiting_s.get_or_insert(now_s);
    }

    /// The perception thread answered (anything: it is alive and not wedged).
    pub fn perception_answered(&mut self) {
        self.perception_waiting_s = None;
    }

    /// The inputs too old at `now_s`, each with its age (`None`: never received) and limit.
    pub fn stale(&self, now_s: f64) -> Vec<(Input, Option<f64>, f64)> {
        let w = &self.limits;
        let mut watched = vec![(Input::Odometry, w.odometry_max_age_s), (Input::Lidar, w.lidar_max_age_s)];
        if self.watch_gps {
            watched.push((Input::Gps, w.gps_max_age_s));
        }
        watched
            .into_iter()
            .filter_map(|(input, limit)| {
                let age = self.arrivals.of(input).map(|t| (now_s - t).max(0.0));
                (age.is_none_or(|a| a > limit)).then_some((input, age, limit))
            })
            .collect()
    }

    /// A fault that cannot clear (a dead thread): the robot brakes and the run ends once it
    /// stands still.
    pub fn raise_permanent(&mut self, cause: impl Into<String>) {
        self.permanent.get_or_insert_with(|| cause.into());
    }

    /// The permanent fault, if one was raised.
    pub fn permanent(&self) -> Option<&str> {
        self.permanent.as_deref()
    }

    /// When the fault now active started, loop seconds.
    pub fn fault_since(&self) -> Option<f64> {
        self.active.as_ref().map(|(_, since)| *since)
    }

    /// Faults started so far.
    pub fn faults(&self) -> usize {
        self.faults
    }

    /// Messages dropped per topic so far.
    pub fn dropped(&self) -> BTreeMap<String, u64> {
        self.dropped.iter().map(|(k, v)| (k.clone(), v.total)).collect()
    }

    /// Takes what the robot sensed at `now_s` (or why it could not), records drops and fault
    /// transitions in `sink`, and says what the control side may use. An error when a fault
    /// has lasted the profile's `fault_timeout_s`.
    pub fn observe(
        &mut self,
        now_s: f64,
        sensed: Result<Sensed, HuskyError>,
        sink: &mut dyn LoopSink,
    ) -> Result<Tick, HuskyError> {
        let mut stop_requested = false;
        let mut relocated = false;
        let (frame, finished) = match sensed {
            Ok(s) => {
                for d in &s.dropped {
                    self.count_drop(&d.topic, &d.reason);
                }
                self.arrivals.merge(&s.arrivals);
                self.odom = s.odom_from_robot;
                relocated = s.relocated;
                if s.scan.is_some() || relocated {
                    // After a relocation the last scan shows another place.
                    self.scan = s.scan;
                }
                stop_requested = s.stop_requested;
                (s.frame, s.finished)
            }
            Err(e) => {
                self.count_drop("robot", &e.to_string());
                (None, false)
            }
        };
        self.log_drops(now_s, sink)?;
        let cause = match &self.permanent {
            Some(p) => Some(p.clone()),
            None => {
                let mut causes: Vec<String> = self
                    .stale(now_s)
                    .iter()
                    .map(|(input, age, limit)| match age {
                        Some(a) => format!("{input} {a:.2} s old (limit {limit:.2} s)"),
                        None => format!("no {input} yet"),
                    })
                    .collect();
                let limit = self.limits.perception_max_wait_s;
                if let Some(since) = self.perception_waiting_s
                    && now_s - since > limit
                {
                    causes.push(format!(
                        "perception thread {:.2} s without an answer (limit {limit:.2} s)",
                        now_s - since
                    ));
                }
                (!causes.is_empty()).then(|| causes.join(", "))
            }
        };
        match (&self.active, cause) {
            (None, Some(cause)) => {
                self.faults += 1;
                sink.fault(&FaultRecord { at_s: now_s, cause: cause.clone(), active: true })?;
                self.active = Some((cause, now_s));
            }
            (Some((was, _)), None) => {
                sink.fault(&FaultRecord { at_s: now_s, cause: was.clone(), active: false })?;
                self.active = None;
            }
            (Some((_, since)), Some(cause)) => {
                let since = *since;
                if now_s - since >= self.limits.fault_timeout_s {
                    return Err(HuskyError::Fault { cause, seconds: now_s - since });
                }
                self.active = Some((cause, since));
            }
            (None, None) => {}
        }
        Ok(Tick {
            odom_from_robot: self.odom,
            scan: self.scan.clone(),
            frame,
            finished,
            halt: self.active.is_some(),
            stop_requested,
            relocated,
        })
    }

    /// Records each topic's new drops, once a second per topic.
    fn log_drops(&mut self, now_s: f64, sink: &mut dyn LoopSink) -> Result<(), HuskyError> {
        for (topic, c) in &mut self.dropped {
            if c.unlogged > 0 && now_s - c.last_log_s >= 1.0 {
                sink.input_dropped(&DroppedRecord {
                    at_s: now_s,
                    topic: topic.clone(),
                    count: c.unlogged,
                    total: c.total,
                    reason: c.reason.clone(),
                })?;
                c.unlogged = 0;
                c.last_log_s = now_s;
            }
        }
        Ok(())
    }

    fn count_drop(&mut self, topic: &str, reason: &str) {
        let c = self.dropped.entry(topic.to_string()).or_insert(DropCount {
            total: 0,
            unlogged: 0,
            last_log_s: f64::NEG_INFINITY,
            reason: String::new(),
        });
        c.total += 1;
        c.unlogged += 1;
        reason.clone_into(&mut c.reason);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Collect, NoSink};

    fn sensed(at: Arrivals) -> Result<Sensed, HuskyError> {
        Ok(Sensed { arrivals: at, ..Sensed::default() })
    }

    #[test]
    fn stale_odometry_halts_and_fresh_data_resume() {
        let mut w = Watchdog::new(WatchdogProfile::default(), false);
        let mut rec = Collect::default();
        assert!(!w.observe(0.0, sensed(Arrivals::all_at(0.0)), &mut rec).unwrap().halt);
        // Odometry stops at 0.0; LiDAR goes on.
        let lidar_only = |t| Arrivals { lidar_s: Some(t), ..Arrivals::default() };
        assert!(!w.observe(0.1, sensed(lidar_only(0.1)), &mut rec).unwrap().halt);
        let t = w.observe(0.2, sensed(lidar_only(0.2)), &mut rec).unwrap();
        assert!(t.halt);
        assert_eq!(rec.faults.len(), 1);
        assert!(rec.faults[0].active && rec.faults[0].cause.contains("odometry 0.20 s old"), "{:?}", rec.faults);
        assert!(w.observe(0.25, sensed(Arrivals::all_at(0.25)), &mut rec).map(|t| !t.halt).unwrap());
        assert_eq!(rec.faults.len(), 2);
        assert!(!rec.faults[1].active);
        assert_eq!(w.faults(), 1);
    }

    #[test]
    fn a_fault_that_lasts_ends_the_run_and_gps_is_watched_only_for_gps_goals() {
        let limits = WatchdogProfile { fault_timeout_s: 1.0, ..WatchdogProfile::default() };
        let mut w = Watchdog::new(limits, true);
        let no_gps = |t| Arrivals { gps_s: None, ..Arrivals::all_at(t) };
        assert!(w.observe(0.0, sensed(no_gps(0.0)), &mut NoSink).unwrap().halt);
        assert!(w.observe(0.5, sensed(no_gps(0.5)), &mut NoSink).unwrap().halt);
        let e = w.observe(1.0, sensed(no_gps(1.0)), &mut NoSink).unwrap_err();
        assert!(e.to_string().contains("no GPS yet"), "{e}");
        let mut w = Watchdog::new(limits, false);
        assert!(!w.observe(0.0, sensed(no_gps(0.0)), &mut NoSink).unwrap().halt);
    }

    #[test]
    fn drops_are_counted_per_topic_and_recorded_once_a_second() {
        let mut w = Watchdog::new(WatchdogProfile::default(), false);
        let mut rec = Collect::default();
        for k in 0..40 {
            let t = k as f64 * 0.05;
            let mut s = Sensed { arrivals: Arrivals::all_at(t), ..Sensed::default() };
            s.dropped.push(Dropped { topic: "/points".into(), reason: format!("bad field table {k}") });
            let tick = w.observe(t, Ok(s), &mut rec).unwrap();
            assert!(!tick.halt);
            if k % 10 == 0 {
                let e = HuskyError::Goal("injected".into());
                w.observe(t, Err(e), &mut rec).unwrap();
            }
        }
        assert_eq!(w.dropped().get("/points"), Some(&40));
        assert_eq!(w.dropped().get("robot"), Some(&4));
        let points: Vec<_> = rec.drops.iter().filter(|d| d.topic == "/points").collect();
        // At 0 s, 1 s (the 20 drops since), and nothing more before 2 s.
        assert_eq!(points.iter().map(|d| d.count).collect::<Vec<_>>(), [1, 20]);
        assert_eq!(points[1].total, 21);
        assert!(points[1].reason.contains("bad field table 20"));
    }

    #[test]
    fn a_permanent_fault_halts_for_good() {
        let mut w = Watchdog::new(WatchdogProfile::default(), false);
        w.raise_permanent("perception thread died");
        let t = w.observe(0.0, sensed(Arrivals::all_at(0.0)), &mut NoSink).unwrap();
        assert!(t.halt);
        assert_eq!(w.permanent(), Some("perception thread died"));
    }
}
