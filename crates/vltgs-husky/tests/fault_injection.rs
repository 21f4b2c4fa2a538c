//! Faults injected into a live robot, in real time, through the same code the ROS 2 robot runs:
//! a kinematic Husky publishes ROS messages (odometry at 20 Hz, PointCloud2 and NavSatFix at
//! 10 Hz, camera images at 5 Hz) into [`LiveInputs`], exactly as `Ros2Robot` does from DDS, and
//! the loop drives it with `run_realtime`. Each test breaks one thing for a while and checks
//! that the robot stops within its stopping time, that no control cycle is late by more than a
//! period, and that the run resumes (or ends) as documented in `vltgs_husky::watchdog`.
//!
//! The robot is cheap on purpose, as a real one costs the control thread nothing: it follows
//! each command exactly, its scan is a ring of ground returns (no obstacles) and its camera
//! image a constant picture. The generator is a constant fan (the faults concern the loop, not
//! the network; the MTG network in the loop is covered by `loop_schedule` and `sim_loop`). The
//! runs are serialised: each measures real-time behaviour and must not share the two cores with
//! another.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use image::RgbImage;
use vltgs_core::{EnuPoint, GeoFix, LidarPoint, LocalTangentPlane, Path2, PointCloud, Pose2, Twist2};
use vltgs_husky::latest::LatestWriter;
use vltgs_husky::live::LiveInputs;
use vltgs_husky::{
    Collect, Controller, DecisionRecord, Goal, GoalResolver, HuskyError, LoopConfig, LoopReport, Outcome, Perception,
    Profile, Robot, Sensed, TrajectoryGenerator, run_realtime,
};
use vltgs_io::CameraImage;
use vltgs_io::msg::{Header, Image, NavSatFix, Odometry, PointCloud2};
use vltgs_vlm::{Heuristic, Selection, SelectionQuery, Selector, VlmError};

/// One real-time run at a time (see the module docs).
static SERIAL: Mutex<()> = Mutex::new(());

/// The robot clock runs 1000 s ahead of the loop's, as a robot's would.
const ROBOT_CLOCK_OFFSET_NS: u64 = 1_000_000_000_000;

/// What to break, and when (loop seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    None,
    FrozenOdometry,
    FrozenLidar,
    NanOdometry,
    /// Every 10th PointCloud2, for the whole run.
    MalformedCloudEvery10th,
    CameraGap,
    PerceptionPanic,
    SelectorHang,
    /// One odometry message stamped 5 s ahead, then none until the fault ends.
    OdometryAhead5s,
    /// One stamped an hour ahead, then none.
    OdometryAhead1h,
    /// The generator blocks for 20 s at its first call 1.5 s or more after the run starts.
    PerceptionHang,
    /// The command topic's reader stops acknowledging: every write blocks 100 ms and fails
    /// (RustDDS's reliable `WhenFull`), then it recovers.
    StalledCommandReader,
}

/// The command writer of [`Fault::StalledCommandReader`]: the robot's `command` goes through
/// the same latest-value writer as `Ros2Robot`'s, into a reader that stalls.
struct StallingTransport {
    writer: LatestWriter<(f64, Twist2)>,
    stalled: Arc<AtomicBool>,
    received: Arc<Mutex<Vec<(f64, Twist2)>>>,
}

impl StallingTransport {
    fn new() -> Self {
        let stalled = Arc::new(AtomicBool::new(false));
        let received = Arc::new(Mutex::new(Vec::new()));
        let (s, r) = (stalled.clone(), received.clone());
        let writer = LatestWriter::spawn("test-cmd", move |(t, c): (f64, Twist2)| {
            if s.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(100));
                return Err("the reader's window is full".to_string());
            }
            r.lock().unwrap().push((t, c));
            Ok(())
        })
        .unwrap();
        StallingTransport { writer, stalled, received }
    }
}

const FAULT_FROM_S: f64 = 2.0;
const FAULT_UNTIL_S: f64 = 3.5;

/// A kinematic Husky seen through ROS messages.
struct LiveSim {
    pose: Pose2,
    command: Twist2,
    now_s: f64,
    inputs: LiveInputs,
    fault: Fault,
    plane: LocalTangentPlane,
    scan: PointCloud,
    image: RgbImage,
    clouds: u64,
    next_scan_s: f64,
    next_camera_s: f64,
    commands: Vec<(f64, Twist2)>,
    sent_ahead: bool,
    transport: Option<StallingTransport>,
    slowest_command: Duration,
}

impl LiveSim {
    fn new(fault: Fault, profile: &Profile) -> (Self, GoalResolver) {
        let origin = GeoFix::new(47.3769, 8.5417, 400.0).unwrap();
        let plane = LocalTangentPlane::new(origin);
        // The goal 40 m east, where the robot faces (odometry x = east).
        let goal = GoalResolver::new(Goal::Gps(plane.to_fix(&EnuPoint { east: 40.0, north: 0.0 })));
        // Ground returns 4-8 m around, on the LiDAR's 16 rings' worth of azimuths.
        let z = -(profile.lidar.xyz[2] as f32);
        let scan = PointCloud::new(
            (0..720)
                .map(|k| {
                    let a = k as f32 * 0.5f32.to_radians();
                    let r = 4.0 + (k % 5) as f32;
                    LidarPoint::xyz(r * a.cos(), r * a.sin(), z)
                })
                .collect(),
        );
        let image = RgbImage::from_fn(profile.camera.width, profile.camera.height, |x, y| {
            image::Rgb([(x % 256) as u8, (y % 256) as u8, 120])
        });
        let robot = LiveSim {
            pose: Pose2::IDENTITY,
            command: Twist2::new(0.5, 0.0),
            now_s: 0.0,
            inputs: LiveInputs::new(&profile.topics),
            fault,
            plane,
            scan,
            image,
            clouds: 0,
            next_scan_s: 0.0,
            next_camera_s: 0.0,
            commands: Vec::new(),
            sent_ahead: false,
            transport: (fault == Fault::StalledCommandReader).then(StallingTransport::new),
            slowest_command: Duration::ZERO,
        };
        (robot, goal)
    }

    fn faulty(&self, fault: Fault, now_s: f64) -> bool {
        self.fault == fault && (FAULT_FROM_S..FAULT_UNTIL_S).contains(&now_s)
    }
}

fn header(now_s: f64, frame: &str) -> Header {
    Header::new(ROBOT_CLOCK_OFFSET_NS + (now_s * 1e9) as u64, frame)
}

impl Robot for LiveSim {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        // The robot follows the held command exactly.
        self.pose = self.pose.compose(&self.command.integrate((now_s - self.now_s).max(0.0)));
        self.now_s = now_s;
        let ahead_s = match self.fault {
            Fault::OdometryAhead5s => 5.0,
            Fault::OdometryAhead1h => 3600.0,
            _ => 0.0,
        };
        if ahead_s > 0.0 && self.faulty(self.fault, now_s) {
            // a driver on another clock (or a glitch): one message from the future, then silence
            if !self.sent_ahead {
                self.sent_ahead = true;
                let odom =
                    Odometry::from_planar(header(now_s + ahead_s, "odom"), "base_link", &self.pose, &self.command);
                self.inputs.odometry(&odom, now_s);
            }
        } else if !self.faulty(Fault::FrozenOdometry, now_s) {
            let mut odom = Odometry::from_planar(header(now_s, "odom"), "base_link", &self.pose, &self.command);
            if self.faulty(Fault::NanOdometry, now_s) {
                odom.pose.pose.position.x = f64::NAN; // an EKF that diverged
            }
            self.inputs.odometry(&odom, now_s);
        }
        if now_s >= self.next_scan_s {
            self.next_scan_s += 0.1;
            if !self.faulty(Fault::FrozenLidar, now_s) {
                let mut msg = PointCloud2::from_cloud(&self.scan, header(now_s, "velodyne"));
                self.clouds += 1;
                if self.fault == Fault::MalformedCloudEvery10th && self.clouds.is_multiple_of(10) {
                    msg.fields.retain(|f| f.name != "x"); // a driver with a bad field table
                }
                self.inputs.lidar(&msg, now_s);
            }
            let fix = self.plane.to_fix(&EnuPoint { east: self.pose.x, north: self.pose.y });
            self.inputs.gps(&NavSatFix::from_geo_fix(&fix, header(now_s, "gps")), now_s);
        }
        if now_s >= self.next_camera_s {
            self.next_camera_s += 0.2;
            if !self.faulty(Fault::CameraGap, now_s) {
                let msg = Image::from_rgb(&self.image, header(now_s, "camera"));
                self.inputs.camera(msg.header.stamp.as_nanos(), CameraImage::Raw(msg), now_s);
            }
        }
        Ok(self.inputs.sensed())
    }

    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        let t = Instant::now();
        self.commands.push((now_s, command));
        self.command = command;
        if let Some(transport) = &self.transport {
            transport.stalled.store(self.faulty(Fault::StalledCommandReader, now_s), Ordering::SeqCst);
            // A failed write is the transport's news; the loop drives on (the next put says).
            let _ = transport.writer.put((now_s, command));
        }
        self.slowest_command = self.slowest_command.max(t.elapsed());
        Ok(())
    }
}

/// Five straight-ish paths over ±30°, 8 m, whatever the scans: cheap and always valid.
#[derive(Debug)]
struct Fan {
    panic_after: Option<usize>,
    hang_from: Option<Instant>,
    hung_at: Arc<Mutex<Option<Instant>>>,
    calls: std::sync::atomic::AtomicUsize,
}

impl TrajectoryGenerator for Fan {
    fn inputs(&self) -> (usize, usize) {
        (3, 10)
    }
    fn generate(&self, _scans: &[PointCloud], _velocities: &[Twist2]) -> Result<Vec<Path2>, HuskyError> {
        let n = self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if self.panic_after.is_some_and(|k| n >= k) {
            panic!("injected generator panic");
        }
        if self.hang_from.is_some_and(|t| Instant::now() >= t) && self.hung_at.lock().unwrap().is_none() {
            *self.hung_at.lock().unwrap() = Some(Instant::now());
            std::thread::sleep(Duration::from_secs(20));
        }
        Ok((0..5)
            .map(|k| {
                let a = (-30.0 + 15.0 * k as f64).to_radians();
                let pts: Vec<(f64, f64)> =
                    (1..=16).map(|i| i as f64 * 0.5).map(|r| (r * a.cos(), r * a.sin())).collect();
                Path2::from_xy(&pts).unwrap()
            })
            .collect())
    }
}

/// Answers the heuristic's pick after `delay`; `hang` ignores its deadline for a minute.
struct Counting {
    hang: bool,
    asked: Arc<Mutex<Vec<f64>>>,
    start: Instant,
}

impl Selector for Counting {
    fn name(&self) -> String {
        "counting".into()
    }
    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        self.asked.lock().unwrap().push(self.start.elapsed().as_secs_f64());
        if self.hang {
            std::thread::sleep(Duration::from_secs(60));
        }
        Heuristic.select(query, deadline)
    }
}

struct Run {
    rec: Collect,
    result: Result<LoopReport, HuskyError>,
    commands: Vec<(f64, Twist2)>,
    asked: Vec<f64>,
    profile: Profile,
    /// Loop seconds at which the generator hung (about: measured from the call of the loop).
    hung_at_s: Option<f64>,
    /// Wall time of the whole call, the exit included.
    wall_s: f64,
    /// What a stalling reader received (Fault::StalledCommandReader).
    received: Vec<(f64, Twist2)>,
    slowest_command: Duration,
}

fn run(fault: Fault, seconds: f64) -> Run {
    let _serial = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let profile = Profile::husky();
    let (mut robot, goal) = LiveSim::new(fault, &profile);
    let hung_at = Arc::new(Mutex::new(None));
    let called = Instant::now();
    let fan = Fan {
        panic_after: (fault == Fault::PerceptionPanic).then_some(8),
        hang_from: (fault == Fault::PerceptionHang).then(|| called + Duration::from_millis(1500)),
        hung_at: hung_at.clone(),
        calls: Default::default(),
    };
    let perception = Perception::new(Arc::new(fan), &profile, Default::default()).unwrap();
    let mut controller = Controller::new(&profile).unwrap();
    let mut config = LoopConfig::from_profile(&profile, Duration::from_secs_f64(seconds));
    config.selector_budget = Duration::from_millis(500);
    let asked = Arc::new(Mutex::new(Vec::new()));
    let selector = Counting { hang: fault == Fault::SelectorHang, asked: asked.clone(), start: Instant::now() };
    let mut rec = Collect::default();
    let result = run_realtime(&mut robot, perception, selector, goal, &mut controller, &config, &mut rec);
    let wall_s = called.elapsed().as_secs_f64();
    let asked = asked.lock().unwrap().clone();
    let hung_at_s = hung_at.lock().unwrap().map(|t| t.duration_since(called).as_secs_f64());
    let received = robot.transport.as_ref().map_or(Vec::new(), |t| {
        t.writer.flush(Duration::from_secs(1));
        t.received.lock().unwrap().clone()
    });
    let slowest_command = robot.slowest_command;
    let run =
        Run { rec, result, commands: robot.commands, asked, profile, hung_at_s, wall_s, received, slowest_command };
    run.print(fault);
    run
}

impl Run {
    fn report(&self) -> &LoopReport {
        self.result.as_ref().unwrap_or_else(|e| panic!("{e}"))
    }

    fn period(&self) -> f64 {
        self.profile.control_period().as_secs_f64()
    }

    /// Seconds from `from_s` to the first zero command at or after it.
    fn time_to_stop(&self, from_s: f64) -> Option<f64> {
        self.commands.iter().find(|(t, c)| *t >= from_s && *c == Twist2::ZERO).map(|(t, _)| t - from_s)
    }

    /// The longest the robot may take to stop after a fault starts: the input's age limit,
    /// braking from the fastest speed at the profile's deceleration, and two control periods.
    fn stopping_budget(&self, max_age_s: f64) -> f64 {
        let d = &self.profile.dwa;
        max_age_s + (d.v_max / d.accel).max(d.omega_max / d.alpha) + 2.0 * self.period()
    }

    fn driving_at(&self, t0: f64, t1: f64) -> bool {
        self.commands.iter().any(|(t, c)| (t0..t1).contains(t) && c.v > 0.05)
    }

    fn assert_ticks_on_time(&self) {
        let gap = self.rec.ticks.windows(2).map(|w| w[1].now_s - w[0].now_s).fold(0.0, f64::max);
        assert!(gap <= 2.0 * self.period() + 0.01, "a control cycle came {gap:.3} s after the one before");
    }

    fn print(&self, fault: Fault) {
        let gap = self.rec.ticks.windows(2).map(|w| w[1].now_s - w[0].now_s).fold(0.0, f64::max);
        let stop = self.time_to_stop(FAULT_FROM_S).map_or("-".into(), |s| format!("{s:.2} s"));
        match &self.result {
            Ok(r) => println!(
                "{fault:?}: {} ticks, max gap {gap:.3} s, missed {}, jitter p50 {:.1} ms p99 {:.1} ms max {:.1} ms, \
                 faults {}, dropped {:?}, stop after {stop}",
                r.ticks,
                r.missed_ticks,
                r.jitter.p50_s * 1e3,
                r.jitter.p99_s * 1e3,
                r.jitter.max_s * 1e3,
                r.faults,
                r.dropped
            ),
            Err(e) => println!("{fault:?}: ended with `{e}`, max gap {gap:.3} s, stop after {stop}"),
        }
    }
}

/// The stop of a braking fault, its end, and the robot driving again after it.
fn assert_brakes_and_resumes(run: &Run, max_age_s: f64, cause: &str) {
    let report = run.report();
    run.assert_ticks_on_time();
    assert!(run.driving_at(1.0, FAULT_FROM_S), "drove before the fault");
    let stop = run.time_to_stop(FAULT_FROM_S).expect("the robot stopped");
    assert!(stop <= run.stopping_budget(max_age_s), "stopped {stop:.2} s after the fault");
    // Stopped until the fault ended, then driving again.
    let stopped_at = FAULT_FROM_S + stop;
    assert!(
        run.commands.iter().filter(|(t, _)| (stopped_at..FAULT_UNTIL_S).contains(t)).all(|(_, c)| *c == Twist2::ZERO),
        "moved while the fault lasted"
    );
    assert!(run.driving_at(FAULT_UNTIL_S, FAULT_UNTIL_S + 1.5), "did not resume");
    let started: Vec<_> = run.rec.faults.iter().filter(|f| f.active).collect();
    assert_eq!(started.len(), 1, "{:?}", run.rec.faults);
    assert!(started[0].cause.contains(cause), "{}", started[0].cause);
    assert!(run.rec.faults.iter().any(|f| !f.active && f.at_s >= FAULT_UNTIL_S), "the fault cleared");
    assert_eq!(report.faults, 1);
    assert_eq!(run.commands.last().map(|c| c.1), Some(Twist2::ZERO));
}

#[test]
fn a_clean_run_drives_without_faults_and_on_time() {
    let run = run(Fault::None, 4.0);
    let report = run.report();
    run.assert_ticks_on_time();
    assert_eq!(report.faults, 0, "{:?}", run.rec.faults);
    assert!(report.dropped.is_empty());
    assert!(report.applied >= 3, "{report:?}");
    assert!(run.driving_at(1.0, 4.0));
    assert!(report.jitter.samples >= 70 && report.jitter.p99_s < run.period(), "{:?}", report.jitter);
}

#[test]
fn frozen_odometry_brakes_and_resumes() {
    let run = run(Fault::FrozenOdometry, 5.5);
    assert_brakes_and_resumes(&run, run.profile.watchdog.odometry_max_age_s, "odometry");
}

#[test]
fn an_odometry_message_stamped_ahead_counts_from_its_arrival_and_the_silence_after_it_brakes() {
    for fault in [Fault::OdometryAhead5s, Fault::OdometryAhead1h] {
        let run = run(fault, 5.5);
        assert_brakes_and_resumes(&run, run.profile.watchdog.odometry_max_age_s, "odometry");
    }
}

#[test]
fn a_hung_perception_thread_brakes_and_the_stop_does_not_wait_for_it() {
    let run = run(Fault::PerceptionHang, 5.0);
    let report = run.report();
    run.assert_ticks_on_time();
    let hung = run.hung_at_s.expect("the generator hung");
    let max_wait = run.profile.watchdog.perception_max_wait_s;
    let fault = run.rec.faults.iter().find(|f| f.active).expect("a fault");
    assert!(fault.cause.contains("perception thread"), "{}", fault.cause);
    assert!(
        fault.at_s <= hung + max_wait + 2.0 * run.period() + 0.05,
        "fault at {:.2} s, hung at {hung:.2} s",
        fault.at_s
    );
    let stop = run.time_to_stop(hung).expect("the robot stopped");
    assert!(stop <= run.stopping_budget(max_wait), "stopped {stop:.2} s after the hang");
    assert!(
        run.commands.iter().filter(|(t, _)| *t >= hung + stop).all(|(_, c)| *c == Twist2::ZERO),
        "moved while hung"
    );
    assert_eq!(report.faults, 1);
    // The stop went out and the loop returned: it did not wait the 20 s for the thread.
    assert_eq!(run.commands.last().map(|c| c.1), Some(Twist2::ZERO));
    let limit = 5.0 + run.profile.watchdog.stop_repeat_s + 1.0 + 1.0;
    assert!(run.wall_s < limit, "returned after {:.2} s", run.wall_s);
    println!(
        "hung at {hung:.2} s: fault after {:.2} s, stopped after {stop:.2} s, returned after {:.2} s",
        fault.at_s - hung,
        run.wall_s
    );
}

#[test]
fn a_stalled_command_reader_holds_up_no_cycle_and_gets_the_stop_when_it_recovers() {
    let run = run(Fault::StalledCommandReader, 5.0);
    let report = run.report();
    run.assert_ticks_on_time();
    assert!(report.jitter.p99_s < run.period(), "{:?}", report.jitter);
    // A blocked write takes 100 ms: a command call far under that did not wait on it (the
    // bound leaves room for a busy 2-core machine preempting the thread).
    assert!(run.slowest_command < Duration::from_millis(25), "a command took {:?}", run.slowest_command);
    // Nothing reached the reader while it stalled; after, the newest commands, the stop last.
    let during: Vec<_> = run.received.iter().filter(|(t, _)| (FAULT_FROM_S + 0.2..FAULT_UNTIL_S).contains(t)).collect();
    assert!(during.is_empty(), "{during:?}");
    assert!(run.received.iter().any(|(t, c)| *t >= FAULT_UNTIL_S && c.v > 0.05), "the reader got commands again");
    assert_eq!(run.received.last().map(|c| c.1), Some(Twist2::ZERO), "the stop reached the reader");
    println!(
        "stalled reader: jitter p99 {:.1} ms, slowest command {:?}, {} commands received",
        report.jitter.p99_s * 1e3,
        run.slowest_command,
        run.received.len()
    );
}

#[test]
fn frozen_lidar_brakes_and_resumes() {
    let run = run(Fault::FrozenLidar, 5.5);
    assert_brakes_and_resumes(&run, run.profile.watchdog.lidar_max_age_s, "LiDAR");
}

#[test]
fn nan_odometry_is_dropped_counted_and_brakes() {
    let run = run(Fault::NanOdometry, 5.5);
    assert_brakes_and_resumes(&run, run.profile.watchdog.odometry_max_age_s, "odometry");
    // 1.5 s of 20 Hz odometry, all dropped, recorded at most once a second.
    let dropped = run.report().dropped.get("/odometry/filtered").copied().unwrap_or_default();
    assert!((25..=32).contains(&dropped), "{:?}", run.report().dropped);
    let records: Vec<_> = run.rec.drops.iter().filter(|d| d.topic == "/odometry/filtered").collect();
    assert!((1..=3).contains(&records.len()) && records[0].reason.contains("not finite"), "{records:?}");
}

#[test]
fn a_malformed_cloud_every_10th_message_is_dropped_and_the_robot_drives_on() {
    let run = run(Fault::MalformedCloudEvery10th, 4.0);
    let report = run.report();
    run.assert_ticks_on_time();
    assert_eq!(report.faults, 0, "one bad scan in ten leaves the LiDAR fresh: {:?}", run.rec.faults);
    let dropped = report.dropped.values().sum::<u64>();
    assert!((3..=4).contains(&dropped), "{:?}", report.dropped);
    assert!(run.driving_at(1.0, 4.0) && report.applied >= 3);
}

#[test]
fn a_camera_gap_stops_the_questions_not_the_robot() {
    let run = run(Fault::CameraGap, 5.5);
    let report = run.report();
    run.assert_ticks_on_time();
    assert_eq!(report.faults, 0, "{:?}", run.rec.faults);
    // The last image before the gap is from 1.8 s; the synchroniser attaches an image within
    // 0.2 s of a frame's scan, so frames from 2.0 s to 3.5 s have none: no question then, the
    // heuristic decides and says why, and the robot drives on.
    let unasked: Vec<_> = run
        .rec
        .decisions
        .iter()
        .filter(|d| d.result.as_ref().is_err_and(|e| e.to_string().contains("selector was not asked")))
        .collect();
    assert!(!unasked.is_empty(), "no decision without the camera");
    assert!(unasked.iter().all(|d| (1.95..3.75).contains(&d.prepared.stamp_s)), "{:?}", stamps(&unasked));
    assert!(unasked.iter().all(|d| !matches!(d.outcome, Outcome::Applied(_))));
    let gap_questions = run.asked.iter().filter(|t| (2.45..3.5).contains(*t)).count();
    assert_eq!(gap_questions, 0, "the selector was asked during the gap: {:?}", run.asked);
    assert!(run.driving_at(2.5, 3.5), "the robot stopped for the camera");
    assert!(run.asked.iter().any(|t| *t > 3.6), "questions resumed");
}

fn stamps(d: &[&DecisionRecord]) -> Vec<f64> {
    d.iter().map(|d| d.prepared.stamp_s).collect()
}

#[test]
fn a_perception_panic_stops_the_robot_and_ends_the_run() {
    let run = run(Fault::PerceptionPanic, 6.0);
    run.assert_ticks_on_time();
    let e = run.result.as_ref().expect_err("the run ends");
    assert!(e.to_string().contains("perception thread died (injected generator panic)"), "{e}");
    let died = run.rec.faults.iter().find(|f| f.active).expect("a fault record");
    let stop = run.time_to_stop(died.at_s).expect("stopped");
    assert!(stop <= run.stopping_budget(0.0), "stopped {stop:.2} s after the death");
    assert!(run.driving_at(0.5, died.at_s), "it was driving");
    assert_eq!(run.commands.last().map(|c| c.1), Some(Twist2::ZERO));
    assert!(run.commands.iter().filter(|(t, _)| *t > died.at_s + stop).all(|(_, c)| *c == Twist2::ZERO));
}

#[test]
fn a_hung_selector_is_given_up_on_and_the_robot_tracks_on() {
    let run = run(Fault::SelectorHang, 4.0);
    let report = run.report();
    run.assert_ticks_on_time();
    assert_eq!(run.asked.len(), 1, "one question, never answered: {:?}", run.asked);
    assert_eq!(report.abandoned, 1);
    let d = run.rec.decisions.first().expect("a decision for the hung question");
    assert!(
        d.result
            .as_ref()
            .is_err_and(|e| matches!(e, VlmError::DeadlineExceeded { .. }) && e.to_string().contains("did not return")),
        "{:?}",
        d.result
    );
    // Budget 0.5 s + 1 s grace: decided without the selector (the fast planner was already
    // tracking a path, so it is kept; without one the heuristic takes over) and the robot drove.
    assert!(matches!(d.outcome, Outcome::Kept { .. } | Outcome::Fallback { .. }), "{:?}", d.outcome);
    // (The selector's clock starts a little before the loop's: its times read a few ms late.)
    let gave_up = d.applied_at_s - run.asked[0];
    assert!((1.4..2.2).contains(&gave_up), "gave up {gave_up:.3} s after the question (at {:.2} s)", d.applied_at_s);
    assert!(run.driving_at(d.applied_at_s, 4.0));
}
