//! Sources of sensor data and sinks of velocity commands behind one small trait.

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use image::RgbImage;
use vltgs_core::{PointCloud, Pose2, Twist2};
use vltgs_io::{Recording, SyncConfig, TopicMap};

use crate::HuskyError;
use crate::perception::SensorFrame;

/// A watched input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Input {
    /// Wheel/IMU odometry.
    Odometry,
    /// The LiDAR.
    Lidar,
    /// The camera.
    Camera,
    /// The GNSS receiver.
    Gps,
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Input::Odometry => "odometry",
            Input::Lidar => "LiDAR",
            Input::Camera => "camera",
            Input::Gps => "GPS",
        })
    }
}

/// When the newest valid message of each input was taken, loop seconds (`None`: none yet).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Arrivals {
    /// Odometry.
    pub odometry_s: Option<f64>,
    /// LiDAR scan.
    pub lidar_s: Option<f64>,
    /// Camera image.
    pub camera_s: Option<f64>,
    /// GNSS fix.
    pub gps_s: Option<f64>,
}

impl Arrivals {
    /// Every input fresh at `now_s` (sources that make their data on demand, as a simulator).
    pub fn all_at(now_s: f64) -> Self {
        Arrivals { odometry_s: Some(now_s), lidar_s: Some(now_s), camera_s: Some(now_s), gps_s: Some(now_s) }
    }

    /// The time of `input`'s newest message.
    pub fn of(&self, input: Input) -> Option<f64> {
        match input {
            Input::Odometry => self.odometry_s,
            Input::Lidar => self.lidar_s,
            Input::Camera => self.camera_s,
            Input::Gps => self.gps_s,
        }
    }

    /// Keeps, per input, the newer of the two.
    pub fn merge(&mut self, newer: &Arrivals) {
        let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        self.odometry_s = max(self.odometry_s, newer.odometry_s);
        self.lidar_s = max(self.lidar_s, newer.lidar_s);
        self.camera_s = max(self.camera_s, newer.camera_s);
        self.gps_s = max(self.gps_s, newer.gps_s);
    }
}

/// A message a robot could not use (it did not decode, or held a non-finite value).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dropped {
    /// The topic (or `robot` for a failed `sense`).
    pub topic: String,
    /// Why it was dropped.
    pub reason: String,
}

/// What a robot reports at one control cycle.
#[derive(Debug, Clone, Default)]
pub struct Sensed {
    /// Odometry now (`odom_from_robot`).
    pub odom_from_robot: Pose2,
    /// The newest LiDAR scan (LiDAR frame), for the controller.
    pub scan: Option<Arc<PointCloud>>,
    /// A LiDAR frame that completed since the last call (3 scans, velocities, image, fix).
    pub frame: Option<SensorFrame>,
    /// The source has nothing more to give (end of a recording, end of a route).
    pub finished: bool,
    /// When the newest valid message of each input was taken (loop seconds), for the
    /// watchdogs: an input the source does not report is taken as never received.
    pub arrivals: Arrivals,
    /// Messages dropped since the last call (they did not decode or held non-finite values).
    pub dropped: Vec<Dropped>,
    /// The operator asked to stop (Ctrl-C, an e-stop button): the loop ends at once, with a
    /// stop.
    pub stop_requested: bool,
    /// The robot was put somewhere else since the last call (an operator's intervention in
    /// the simulator): the loop forgets its pooled candidates, tracked path and pick.
    pub relocated: bool,
}

/// A robot: the loop reads it and drives it. `now_s` is the loop's clock in seconds from the
/// start of the run (wall time for live robots and replays, simulated time in the simulator).
pub trait Robot {
    /// What arrived up to `now_s`.
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError>;
    /// Drive `command` from `now_s` until the next command.
    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError>;
    /// The camera image now, for sources that render images only on demand (the simulator);
    /// sources whose frames carry images return `None`.
    fn camera_image(&mut self) -> Result<Option<Arc<RgbImage>>, HuskyError> {
        Ok(None)
    }
    /// The run is over: command a stop. The loop calls this on every exit (a normal end, an
    /// error, a panic). `repeat_s` is how long a robot whose transport may lose a message
    /// should keep repeating it (ROS 2 best-effort subscribers); the default sends one.
    fn stop(&mut self, now_s: f64, repeat_s: f64) -> Result<(), HuskyError> {
        let _ = repeat_s;
        self.command(now_s, Twist2::ZERO)
    }
}

/// A recording replayed on the loop's clock: frames are released when their time comes (relative
/// to the first frame), commands are collected, and the robot does not move under them.
#[derive(Debug)]
pub struct ReplayRobot {
    frames: Vec<SensorFrame>,
    next: usize,
    start_ns: u64,
    linger_s: f64,
    pose: Pose2,
    scan: Option<Arc<PointCloud>>,
    arrivals: Arrivals,
    commands: Vec<(f64, Twist2)>,
}

impl ReplayRobot {
    /// Reads every frame of a recording (3 scans and 10 velocities each, as [`SyncConfig`]'s
    /// defaults) with the topics of `topics`.
    pub fn open(path: impl AsRef<Path>, topics: &TopicMap) -> Result<Self, HuskyError> {
        let path = path.as_ref();
        let rec = Recording::open(path)?;
        Self::from_recording(&rec, topics, &path.display().to_string())
    }

    /// Frames of an opened recording; `name` is used in errors.
    pub fn from_recording(rec: &Recording, topics: &TopicMap, name: &str) -> Result<Self, HuskyError> {
        let mut frames = Vec::new();
        let mut start_ns = None;
        for f in rec.frames(topics, SyncConfig::default())? {
            let f = f?;
            let t0 = *start_ns.get_or_insert(f.stamp_ns);
            let image = match &f.image {
                Some(img) => Some(Arc::new(img.value.to_rgb()?)),
                None => None,
            };
            let loop_s = |ns: u64| ns.saturating_sub(t0) as f64 * 1e-9;
            frames.push(SensorFrame {
                stamp_s: loop_s(f.stamp_ns),
                image_stamp_s: f.image.as_ref().map(|i| loop_s(i.stamp_ns)),
                scans: f.scans.iter().map(|s| s.value.clone()).collect(),
                velocities: f.velocities.iter().map(|v| v.value).collect(),
                odom_from_robot: f.odom_from_robot.map_or(Pose2::IDENTITY, |p| p.value),
                image,
                fix: f.fix.map(|x| x.value),
            });
        }
        if frames.is_empty() {
            return Err(HuskyError::Recording {
                what: name.to_string(),
                reason: format!(
                    "no complete frame (3 scans on {} and 10 odometry samples on {})",
                    topics.lidar, topics.odometry
                ),
            });
        }
        Ok(ReplayRobot {
            frames,
            next: 0,
            start_ns: start_ns.unwrap_or(0),
            linger_s: 0.0,
            pose: Pose2::IDENTITY,
            scan: None,
            arrivals: Arrivals::default(),
            commands: Vec::new(),
        })
    }

    /// Keep reporting the last frame's scan for `seconds` after it before finishing (so that
    /// the last selection can come back and the controller can act on it).
    pub fn with_linger(mut self, seconds: f64) -> Self {
        self.linger_s = seconds.max(0.0);
        self
    }

    /// The same recording with its camera images dropped: what the loop does when the camera
    /// is gone (it must not ask a VLM about lines on a grey frame).
    pub fn without_images(mut self) -> Self {
        self.frames.iter_mut().for_each(|f| {
            f.image = None;
            f.image_stamp_s = None;
        });
        self
    }

    /// The frames.
    pub fn frames(&self) -> &[SensorFrame] {
        &self.frames
    }

    /// Stamp of the first frame, ns since the epoch (the loop's time 0).
    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }

    /// The commands received, with the loop time they were sent at.
    pub fn commands(&self) -> &[(f64, Twist2)] {
        &self.commands
    }
}

impl Robot for ReplayRobot {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        let mut frame = None;
        // A loop that falls behind gets the newest frame, as from a live robot.
        while self.next < self.frames.len() && self.frames[self.next].stamp_s <= now_s {
            frame = Some(self.frames[self.next].clone());
            self.next += 1;
        }
        if let Some(f) = &frame {
            self.pose = f.odom_from_robot;
            self.scan = f.scans.last().cloned();
            // A recording's odometry, scan and fix arrive with its frames.
            self.arrivals.odometry_s = Some(f.stamp_s);
            self.arrivals.lidar_s = Some(f.stamp_s);
            self.arrivals.gps_s = f.fix.map(|_| f.stamp_s).or(self.arrivals.gps_s);
            self.arrivals.camera_s = f.image_stamp_s.or(self.arrivals.camera_s);
        }
        let last = self.frames.last().map_or(0.0, |f| f.stamp_s);
        Ok(Sensed {
            odom_from_robot: self.pose,
            scan: self.scan.clone(),
            frame,
            finished: self.next >= self.frames.len() && now_s >= last + self.linger_s,
            arrivals: self.arrivals,
            dropped: Vec::new(),
            stop_requested: false,
            relocated: false,
        })
    }

    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        self.commands.push((now_s, command));
        Ok(())
    }
}
