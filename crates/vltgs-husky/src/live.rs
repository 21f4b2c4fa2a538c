//! A live robot's messages → what the loop senses: stamps tied to the loop's clock, frames made
//! by the same [`Synchroniser`] as in replay, every input's arrival time for the watchdogs, and
//! messages that do not decode dropped and counted instead of ending the run.
//!
//! Transport-free, so that the ROS 2 robot (`ros2::Ros2Robot`, feature `ros2`) and the tests that
//! inject faults into it run exactly this code.
//!
//! Clocks: header stamps are on the robot's clock (wall or simulated). The loop's clock is tied
//! to it once, at the first message: `loop time = stamp - (first stamp - now_s at its
//! arrival)`. Messages with a zero stamp are stamped with their arrival time. An input's age is
//! measured from its newest valid message's stamp, so a driver that goes on publishing old data
//! is as stale as one that stopped; but never from later than its arrival on the loop's own
//! clock: one message stamped ahead (a driver on another clock, a glitch, or a tie made on a
//! message that waited in a queue) would otherwise make its input look fresh until the loop's
//! clock caught up, and hold that input's brake off.

use std::sync::Arc;

use vltgs_core::{PointCloud, Pose2};
use vltgs_io::msg::{NavSatFix, Odometry, PointCloud2};
use vltgs_io::{CameraImage, OdomSample, SensorEvent, Stamped, SyncConfig, SyncedFrame, Synchroniser};

use crate::perception::SensorFrame;
use crate::profile::TopicProfile;
use crate::robot::Sensed;
use crate::watchdog::{Arrivals, Dropped};

/// Odometry samples closer than this are not added to the velocity history (10 Hz, with slack
/// for jitter).
const ODOM_HISTORY_PERIOD_NS: u64 = 95_000_000;

/// The loop's view of a live robot's topics: see the module docs.
#[derive(Debug)]
pub struct LiveInputs {
    topics: TopicProfile,
    sync: Synchroniser,
    offset_ns: Option<i128>,
    last_history_odom_ns: Option<u64>,
    pose: Pose2,
    scan: Option<Arc<PointCloud>>,
    events: Vec<SensorEvent>,
    ready: Option<SensorFrame>,
    arrivals: Arrivals,
    dropped: Vec<Dropped>,
    received: [usize; 4],
}

impl LiveInputs {
    /// Inputs on the profile's topics (the names label drops).
    pub fn new(topics: &TopicProfile) -> Self {
        LiveInputs {
            topics: topics.clone(),
            sync: Synchroniser::new(SyncConfig::default()),
            offset_ns: None,
            last_history_odom_ns: None,
            pose: Pose2::IDENTITY,
            scan: None,
            events: Vec::new(),
            ready: None,
            arrivals: Arrivals::default(),
            dropped: Vec::new(),
            received: [0; 4],
        }
    }

    /// Valid messages taken so far on the LiDAR, odometry, camera and GPS topics.
    pub fn received(&self) -> [usize; 4] {
        self.received
    }

    /// The robot-clock time of "now" (`now_s` on the loop's clock), ns, once the clocks are
    /// tied (after the first message).
    pub fn robot_now_ns(&self, now_s: f64) -> Option<i128> {
        self.offset_ns.map(|offset| (now_s.max(0.0) * 1e9) as i128 + offset)
    }

    /// The robot-clock stamp of a message, ns.
    fn robot_ns(&mut self, stamp_ns: u64, now_s: f64) -> u64 {
        let now_ns = (now_s.max(0.0) * 1e9) as i128;
        let offset = *self.offset_ns.get_or_insert(if stamp_ns == 0 { 0 } else { stamp_ns as i128 - now_ns });
        match stamp_ns {
            0 => (now_ns + offset).max(0) as u64,
            ns => ns,
        }
    }

    fn loop_s(&self, robot_ns: u64) -> f64 {
        (robot_ns as i128 - self.offset_ns.unwrap_or(0)) as f64 * 1e-9
    }

    /// When a message stamped `robot_ns` that arrived at `now_s` counts as taken for the
    /// watchdogs, loop seconds: its stamp, but no later than its arrival.
    fn arrival_s(&self, robot_ns: u64, now_s: f64) -> f64 {
        self.loop_s(robot_ns).min(now_s.max(0.0))
    }

    /// A message on `topic` could not be used (for transports whose own decoding fails).
    pub fn drop_message(&mut self, topic: &str, reason: impl std::fmt::Display) {
        self.dropped.push(Dropped { topic: topic.to_string(), reason: reason.to_string() });
    }

    /// A LiDAR scan arrived at `now_s`.
    pub fn lidar(&mut self, msg: &PointCloud2, now_s: f64) {
        match msg.to_cloud() {
            Ok(cloud) => {
                let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
                let cloud = Arc::new(cloud);
                self.scan = Some(cloud.clone());
                self.received[0] += 1;
                self.arrivals.lidar_s = Some(self.arrival_s(t, now_s));
                self.events.push(SensorEvent::Scan(Stamped::new(t, cloud)));
            }
            Err(e) => self.drop_message(&self.topics.lidar.clone(), e),
        }
    }

    /// An odometry message arrived at `now_s`; non-finite poses and twists are dropped.
    pub fn odometry(&mut self, msg: &Odometry, now_s: f64) {
        let sample = msg.pose2().and_then(|pose| Ok(OdomSample { odom_from_robot: pose, twist: msg.twist2()? }));
        let sample = match sample {
            Ok(s) => s,
            Err(e) => return self.drop_message(&self.topics.odometry.clone(), e),
        };
        let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
        self.pose = sample.odom_from_robot;
        self.received[1] += 1;
        self.arrivals.odometry_s = Some(self.arrival_s(t, now_s));
        if self.last_history_odom_ns.is_none_or(|last| t >= last + ODOM_HISTORY_PERIOD_NS) {
            self.last_history_odom_ns = Some(t);
            self.events.push(SensorEvent::Odometry(Stamped::new(t, sample)));
        }
    }

    /// A camera image (stamped `stamp_ns` on the robot's clock) arrived at `now_s`. It is
    /// decoded only if a frame uses it.
    pub fn camera(&mut self, stamp_ns: u64, image: CameraImage, now_s: f64) {
        let t = self.robot_ns(stamp_ns, now_s);
        self.received[2] += 1;
        self.arrivals.camera_s = Some(self.arrival_s(t, now_s));
        self.events.push(SensorEvent::Image(Stamped::new(t, Arc::new(image))));
    }

    /// A GNSS message arrived at `now_s`; one without a fix (status below `STATUS_FIX`) counts
    /// as received but not as a fix.
    pub fn gps(&mut self, msg: &NavSatFix, now_s: f64) {
        match msg.to_geo_fix() {
            Ok(fix) => {
                let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
                self.received[3] += 1;
                if let Some(fix) = fix {
                    self.arrivals.gps_s = Some(self.arrival_s(t, now_s));
                    self.events.push(SensorEvent::Fix(Stamped::new(t, fix)));
                }
            }
            Err(e) => self.drop_message(&self.topics.gps.clone(), e),
        }
    }

    /// Moves the messages taken so far through the synchroniser and decodes the newest frame
    /// that completed (its image too; one that does not decode is dropped and the frame goes
    /// on without it). A newer frame replaces one not yet taken: a loop that falls behind gets
    /// the newest. The heavy part of [`LiveInputs::sensed`], for a thread of its own.
    pub fn advance(&mut self) {
        // The synchroniser wants arrival order by time; topics were drained one after another.
        let mut events = std::mem::take(&mut self.events);
        events.sort_by_key(event_stamp);
        let frame: Option<SyncedFrame> = events.into_iter().flat_map(|e| self.sync.push(e)).last();
        if let Some(f) = frame {
            self.ready = Some(self.sensor_frame(f));
        }
    }

    /// What the loop senses now, without decoding anything: the newest pose and scan, the
    /// frame [`LiveInputs::advance`] made ready (if any), arrivals and drops since the last
    /// call.
    pub fn take_sensed(&mut self) -> Sensed {
        Sensed {
            odom_from_robot: self.pose,
            scan: self.scan.clone(),
            frame: self.ready.take(),
            finished: false,
            arrivals: self.arrivals,
            dropped: std::mem::take(&mut self.dropped),
            stop_requested: false,
            relocated: false,
        }
    }

    /// [`LiveInputs::advance`], then [`LiveInputs::take_sensed`].
    pub fn sensed(&mut self) -> Sensed {
        self.advance();
        self.take_sensed()
    }

    fn sensor_frame(&mut self, f: SyncedFrame) -> SensorFrame {
        let image = match f.image.as_ref().map(|img| img.value.to_rgb()) {
            Some(Ok(rgb)) => Some((Arc::new(rgb), f.image.as_ref().map_or(f.stamp_ns, |i| i.stamp_ns))),
            Some(Err(e)) => {
                self.drop_message(&self.topics.camera.clone(), e);
                None
            }
            None => None,
        };
        SensorFrame {
            stamp_s: self.loop_s(f.stamp_ns),
            scans: f.scans.iter().map(|s| s.value.clone()).collect(),
            velocities: f.velocities.iter().map(|v| v.value).collect(),
            odom_from_robot: f.odom_from_robot.map_or(self.pose, |p| p.value),
            image_stamp_s: image.as_ref().map(|(_, ns)| self.loop_s(*ns)),
            image: image.map(|(rgb, _)| rgb),
            fix: f.fix.map(|x| x.value),
        }
    }
}

fn event_stamp(e: &SensorEvent) -> u64 {
    match e {
        SensorEvent::Scan(s) => s.stamp_ns,
        SensorEvent::Image(s) => s.stamp_ns,
        SensorEvent::Odometry(s) => s.stamp_ns,
        SensorEvent::Fix(s) => s.stamp_ns,
        SensorEvent::Command(s) => s.stamp_ns,
    }
}
