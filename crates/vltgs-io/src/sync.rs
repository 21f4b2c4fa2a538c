//! Turning sensor streams into frames, sans-io: push stamped messages in arrival order, take
//! frames out in scan order.
//!
//! A frame is made for each LiDAR scan once `scans_per_frame` scans are in (the CVAE sees the
//! last three), holding the image nearest in time to the newest scan (within
//! `max_image_offset_ns`), the last `velocities_per_frame` odometry velocities at or before it,
//! and the latest odometry pose, GPS fix and command at or before it. A frame is held back
//! until messages `max_image_offset_ns` newer than its scan have arrived, so a slightly later
//! image or a late odometry message still makes it in.

use std::collections::VecDeque;
use std::sync::Arc;

use image::RgbImage;
use vltgs_core::{GeoFix, PointCloud, Pose2, Twist2};

use crate::Result;
use crate::msg::{CompressedImage, Image};

/// A value with its measurement time.
#[derive(Debug, Clone, PartialEq)]
pub struct Stamped<T> {
    /// Measurement time, nanoseconds since the epoch (the header stamp).
    pub stamp_ns: u64,
    /// The value.
    pub value: T,
}

impl<T> Stamped<T> {
    /// A stamped value.
    pub fn new(stamp_ns: u64, value: T) -> Self {
        Self { stamp_ns, value }
    }
}

/// A camera image as recorded; decode with [`CameraImage::to_rgb`] only when needed.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraImage {
    /// Uncompressed.
    Raw(Image),
    /// JPEG or PNG.
    Compressed(CompressedImage),
}

impl CameraImage {
    /// The image as RGB.
    pub fn to_rgb(&self) -> Result<RgbImage> {
        match self {
            Self::Raw(i) => i.to_rgb(),
            Self::Compressed(c) => c.to_rgb(),
        }
    }
}

/// One odometry reading in planar form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdomSample {
    /// The robot's odometry pose (`odom` from `base_link` in ROS), metres and radians.
    pub odom_from_robot: Pose2,
    /// Body velocity, m/s and rad/s.
    pub twist: Twist2,
}

/// A message for the synchroniser.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorEvent {
    /// A LiDAR scan (sensor frame).
    Scan(Stamped<Arc<PointCloud>>),
    /// A camera image.
    Image(Stamped<Arc<CameraImage>>),
    /// An odometry reading.
    Odometry(Stamped<OdomSample>),
    /// A GPS fix.
    Fix(Stamped<GeoFix>),
    /// A velocity command.
    Command(Stamped<Twist2>),
}

impl SensorEvent {
    fn stamp_ns(&self) -> u64 {
        match self {
            Self::Scan(s) => s.stamp_ns,
            Self::Image(s) => s.stamp_ns,
            Self::Odometry(s) => s.stamp_ns,
            Self::Fix(s) => s.stamp_ns,
            Self::Command(s) => s.stamp_ns,
        }
    }
}

/// Everything the planner needs at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct SyncedFrame {
    /// The newest scan's stamp, nanoseconds.
    pub stamp_ns: u64,
    /// The last scans, oldest first; the last one is at `stamp_ns`.
    pub scans: Vec<Stamped<Arc<PointCloud>>>,
    /// The image nearest in time to `stamp_ns`, if one is within the configured offset.
    pub image: Option<Stamped<Arc<CameraImage>>>,
    /// The last odometry velocities at or before `stamp_ns`, oldest first (fewer at the start).
    pub velocities: Vec<Stamped<Twist2>>,
    /// The latest odometry pose at or before `stamp_ns`.
    pub odom_from_robot: Option<Stamped<Pose2>>,
    /// The latest GPS fix at or before `stamp_ns`.
    pub fix: Option<Stamped<GeoFix>>,
    /// The latest velocity command at or before `stamp_ns`.
    pub command: Option<Stamped<Twist2>>,
}

/// Synchroniser settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SyncConfig {
    /// Scans per frame (the paper's CVAE takes 3).
    pub scans_per_frame: usize,
    /// Odometry velocities per frame (the paper uses 10).
    pub velocities_per_frame: usize,
    /// The farthest an image may be from the scan, nanoseconds (default 0.2 s).
    pub max_image_offset_ns: u64,
    /// Make a frame for every `stride`-th scan (1 = every scan).
    pub stride: usize,
}

impl Default for SyncConfig {
    fn default() -> Self {
        Self { scans_per_frame: 3, velocities_per_frame: 10, max_image_offset_ns: 200_000_000, stride: 1 }
    }
}

/// A time-sorted buffer.
#[derive(Debug, Clone)]
struct History<T> {
    items: VecDeque<Stamped<T>>,
}

impl<T: Clone> History<T> {
    fn new() -> Self {
        Self { items: VecDeque::new() }
    }

    fn insert(&mut self, s: Stamped<T>) {
        // arrival is nearly sorted: search from the back
        let at = self.items.iter().rposition(|x| x.stamp_ns <= s.stamp_ns).map_or(0, |i| i + 1);
        self.items.insert(at, s);
    }

    /// Index one past the last item at or before `t`.
    fn end_at(&self, t: u64) -> usize {
        self.items.partition_point(|x| x.stamp_ns <= t)
    }

    fn last_n_at_or_before(&self, t: u64, n: usize) -> Vec<Stamped<T>> {
        let end = self.end_at(t);
        self.items.range(end.saturating_sub(n)..end).cloned().collect()
    }

    fn nearest(&self, t: u64, max_offset: u64) -> Option<Stamped<T>> {
        let end = self.end_at(t);
        let before = end.checked_sub(1).and_then(|i| self.items.get(i));
        let after = self.items.get(end);
        let best = match (before, after) {
            (Some(b), Some(a)) => Some(if t - b.stamp_ns <= a.stamp_ns - t { b } else { a }),
            (b, a) => b.or(a),
        };
        best.filter(|s| s.stamp_ns.abs_diff(t) <= max_offset).cloned()
    }

    /// Drops items that no frame at or after `t` can use, keeping `keep` at or before `t`.
    fn prune(&mut self, t: u64, keep: usize) {
        let drop = self.end_at(t).saturating_sub(keep);
        self.items.drain(..drop);
    }
}

/// The frame synchroniser (see the module docs).
#[derive(Debug, Clone)]
pub struct Synchroniser {
    config: SyncConfig,
    window: VecDeque<Stamped<Arc<PointCloud>>>,
    scans_seen: usize,
    pending: VecDeque<Vec<Stamped<Arc<PointCloud>>>>,
    images: History<Arc<CameraImage>>,
    odometry: History<OdomSample>,
    fixes: History<GeoFix>,
    commands: History<Twist2>,
    watermark: u64,
}

impl Synchroniser {
    /// A synchroniser; counts of zero are taken as one.
    pub fn new(config: SyncConfig) -> Self {
        let config =
            SyncConfig { scans_per_frame: config.scans_per_frame.max(1), stride: config.stride.max(1), ..config };
        Self {
            config,
            window: VecDeque::new(),
            scans_seen: 0,
            pending: VecDeque::new(),
            images: History::new(),
            odometry: History::new(),
            fixes: History::new(),
            commands: History::new(),
            watermark: 0,
        }
    }

    /// Takes one message; returns the frames it completed, in scan order.
    pub fn push(&mut self, event: SensorEvent) -> Vec<SyncedFrame> {
        self.watermark = self.watermark.max(event.stamp_ns());
        match event {
            SensorEvent::Scan(s) => {
                self.window.push_back(s);
                if self.window.len() > self.config.scans_per_frame {
                    self.window.pop_front();
                }
                self.scans_seen += 1;
                let full = self.window.len() == self.config.scans_per_frame;
                let k = self.scans_seen - self.config.scans_per_frame.min(self.scans_seen);
                if full && k.is_multiple_of(self.config.stride) {
                    self.pending.push_back(self.window.iter().cloned().collect());
                }
            }
            SensorEvent::Image(s) => self.images.insert(s),
            SensorEvent::Odometry(s) => self.odometry.insert(s),
            SensorEvent::Fix(s) => self.fixes.insert(s),
            SensorEvent::Command(s) => self.commands.insert(s),
        }
        let mut out = Vec::new();
        while let Some(scans) = self.pending.front() {
            let t = scans.last().map_or(0, |s| s.stamp_ns);
            if self.watermark < t.saturating_add(self.config.max_image_offset_ns) {
                break;
            }
            if let Some(scans) = self.pending.pop_front() {
                out.push(self.make_frame(scans));
            }
        }
        self.prune();
        out
    }

    /// Completes every frame still waiting (at the end of a recording).
    pub fn finish(&mut self) -> Vec<SyncedFrame> {
        let pending: Vec<_> = self.pending.drain(..).collect();
        pending.into_iter().map(|s| self.make_frame(s)).collect()
    }

    fn make_frame(&self, scans: Vec<Stamped<Arc<PointCloud>>>) -> SyncedFrame {
        let t = scans.last().map_or(0, |s| s.stamp_ns);
        let odom = self.odometry.last_n_at_or_before(t, self.config.velocities_per_frame);
        SyncedFrame {
            stamp_ns: t,
            image: self.images.nearest(t, self.config.max_image_offset_ns),
            velocities: odom.iter().map(|o| Stamped::new(o.stamp_ns, o.value.twist)).collect(),
            odom_from_robot: odom.last().map(|o| Stamped::new(o.stamp_ns, o.value.odom_from_robot)),
            fix: self.fixes.last_n_at_or_before(t, 1).pop(),
            command: self.commands.last_n_at_or_before(t, 1).pop(),
            scans,
        }
    }

    fn prune(&mut self) {
        // the oldest instant a future frame can ask about
        let t = self.pending.front().and_then(|s| s.last()).or(self.window.back()).map_or(0, |s| s.stamp_ns);
        let horizon = t.saturating_sub(self.config.max_image_offset_ns);
        self.images.prune(horizon, 1);
        self.odometry.prune(t, self.config.velocities_per_frame.max(1));
        self.fixes.prune(t, 1);
        self.commands.prune(t, 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::LidarPoint;

    const MS: u64 = 1_000_000;

    fn scan(t: u64) -> SensorEvent {
        SensorEvent::Scan(Stamped::new(t, Arc::new(PointCloud::new(vec![LidarPoint::xyz(t as f32, 0.0, 0.0)]))))
    }
    fn image(t: u64) -> SensorEvent {
        let img = CameraImage::Compressed(CompressedImage { format: format!("{t}"), ..Default::default() });
        SensorEvent::Image(Stamped::new(t, Arc::new(img)))
    }
    fn odom(t: u64) -> SensorEvent {
        let s = OdomSample { odom_from_robot: Pose2::new(t as f64, 0.0, 0.0), twist: Twist2::new(t as f64, 0.0) };
        SensorEvent::Odometry(Stamped::new(t, s))
    }

    /// 10 Hz scans, 15 Hz images, 50 Hz odometry, 1 Hz GPS, over 3 s, pushed interleaved by time.
    fn run(config: SyncConfig) -> Vec<SyncedFrame> {
        let mut events = Vec::new();
        for i in 0..30 {
            events.push(scan(1000 * MS + i * 100 * MS));
        }
        for i in 0..45 {
            events.push(image(1000 * MS + 7 * MS + i * 66 * MS));
        }
        for i in 0..150 {
            events.push(odom(1000 * MS + i * 20 * MS));
        }
        for i in 0..3 {
            let fix = GeoFix::new(38.0 + i as f64 * 1e-5, -76.0, 0.0).unwrap();
            events.push(SensorEvent::Fix(Stamped::new(1000 * MS + i * 1000 * MS, fix)));
        }
        events.sort_by_key(SensorEvent::stamp_ns);
        let mut sync = Synchroniser::new(config);
        let mut frames: Vec<SyncedFrame> = events.into_iter().flat_map(|e| sync.push(e)).collect();
        frames.extend(sync.finish());
        frames
    }

    #[test]
    fn frames_have_three_scans_nearest_image_and_ten_velocities() {
        let frames = run(SyncConfig::default());
        assert_eq!(frames.len(), 28); // one per scan from the third on
        for w in frames.windows(2) {
            assert!(w[0].stamp_ns < w[1].stamp_ns);
        }
        for f in &frames {
            assert_eq!(f.scans.len(), 3);
            assert_eq!(f.scans[2].stamp_ns, f.stamp_ns);
            assert!(f.scans.windows(2).all(|w| w[1].stamp_ns - w[0].stamp_ns == 100 * MS));
            // brute-force nearest image
            let best = (0..45u64).map(|i| 1007 * MS + i * 66 * MS).min_by_key(|t| t.abs_diff(f.stamp_ns)).unwrap();
            assert_eq!(f.image.as_ref().unwrap().stamp_ns, best, "frame at {}", f.stamp_ns);
            assert_eq!(f.velocities.len(), 10);
            assert!(f.velocities.iter().all(|v| v.stamp_ns <= f.stamp_ns));
            assert_eq!(f.velocities[9].stamp_ns, f.stamp_ns); // odometry at the scan instant
            assert!(f.velocities.windows(2).all(|w| w[1].stamp_ns - w[0].stamp_ns == 20 * MS));
            let fix = f.fix.as_ref().unwrap();
            assert!(fix.stamp_ns <= f.stamp_ns && f.stamp_ns - fix.stamp_ns < 1000 * MS);
        }
        let strided = run(SyncConfig { stride: 5, ..Default::default() });
        assert_eq!(strided.len(), 6);
        assert_eq!(strided[1].stamp_ns - strided[0].stamp_ns, 500 * MS);
    }

    #[test]
    fn late_messages_and_missing_image() {
        let mut sync = Synchroniser::new(SyncConfig { scans_per_frame: 1, ..Default::default() });
        assert!(sync.push(scan(1000 * MS)).is_empty());
        // odometry stamped before the scan but arriving after it still counts
        assert!(sync.push(odom(990 * MS)).is_empty());
        // an image 150 ms later: within 200 ms
        assert!(sync.push(image(1150 * MS)).is_empty());
        let frames = sync.push(odom(1300 * MS));
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].velocities.len(), 1);
        assert_eq!(frames[0].odom_from_robot.as_ref().unwrap().value.x, 990e6);
        assert_eq!(frames[0].image.as_ref().unwrap().stamp_ns, 1150 * MS);
        // no image within 200 ms of this scan
        sync.push(scan(2000 * MS));
        let frames = sync.finish();
        assert_eq!(frames.len(), 1);
        assert!(frames[0].image.is_none());
        assert_eq!(frames[0].odom_from_robot.as_ref().unwrap().stamp_ns, 1300 * MS);
    }
}
