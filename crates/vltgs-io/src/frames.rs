//! Frames straight from a recording: decode the mapped topics and run the [`Synchroniser`].

use std::collections::VecDeque;
use std::sync::Arc;

use crate::Result;
use crate::msg::{CompressedImage, Image, NavSatFix, Odometry, PointCloud2, Time, Twist, TwistStamped, VelodyneScan};
use crate::recording::{RawMessage, Recording};
use crate::sync::{CameraImage, OdomSample, SensorEvent, Stamped, SyncConfig, SyncedFrame, Synchroniser};
use crate::topics::{ResolvedTopics, TopicMap};

/// The header stamp, or the log time when the stamp is zero (some drivers leave it unset).
fn stamp(t: &Time, m: &RawMessage<'_>) -> u64 {
    match t.as_nanos() {
        0 => m.log_time_ns(),
        ns => ns,
    }
}

/// Decodes one message of a mapped topic into a synchroniser event (`None` for other topics
/// and for GPS messages without a fix).
pub fn event_of(m: &RawMessage<'_>, topics: &ResolvedTopics) -> Result<Option<SensorEvent>> {
    let topic = m.topic();
    if topic == topics.lidar {
        // raw Velodyne packets are decoded here, into the same scans a driver would publish
        if m.is::<VelodyneScan>() {
            let msg: VelodyneScan = m.decode()?;
            let t = match msg.header.stamp.as_nanos() {
                0 => msg.packets.first().map_or(m.log_time_ns(), |p| p.stamp.as_nanos()),
                ns => ns,
            };
            return Ok(Some(SensorEvent::Scan(Stamped::new(t, Arc::new(msg.to_cloud()?)))));
        }
        let msg: PointCloud2 = m.decode()?;
        let t = stamp(&msg.header.stamp, m);
        return Ok(Some(SensorEvent::Scan(Stamped::new(t, Arc::new(msg.to_cloud()?)))));
    }
    if topics.camera.as_deref() == Some(topic) {
        let (t, img) = if m.is::<Image>() {
            let msg: Image = m.decode()?;
            (stamp(&msg.header.stamp, m), CameraImage::Raw(msg))
        } else {
            let msg: CompressedImage = m.decode()?;
            (stamp(&msg.header.stamp, m), CameraImage::Compressed(msg))
        };
        return Ok(Some(SensorEvent::Image(Stamped::new(t, Arc::new(img)))));
    }
    if topics.odometry.as_deref() == Some(topic) {
        let msg: Odometry = m.decode()?;
        let sample = OdomSample { odom_from_robot: msg.pose2()?, twist: msg.twist2()? };
        return Ok(Some(SensorEvent::Odometry(Stamped::new(stamp(&msg.header.stamp, m), sample))));
    }
    if topics.gps.as_deref() == Some(topic) {
        let msg: NavSatFix = m.decode()?;
        let t = stamp(&msg.header.stamp, m);
        return Ok(msg.to_geo_fix()?.map(|f| SensorEvent::Fix(Stamped::new(t, f))));
    }
    if topics.command.as_deref() == Some(topic) {
        let (t, twist) = if m.is::<TwistStamped>() {
            let msg: TwistStamped = m.decode()?;
            (stamp(&msg.header.stamp, m), msg.twist.to_twist2())
        } else {
            (m.log_time_ns(), m.decode::<Twist>()?.to_twist2())
        };
        return Ok(Some(SensorEvent::Command(Stamped::new(t, twist))));
    }
    Ok(None)
}

/// Frames of a recording in time order. A message that fails to decode is an `Err` item and
/// the iteration goes on; a broken container (a truncated file) gives one `Err` after the
/// frames that were complete.
pub struct Frames<'a> {
    messages: Box<dyn Iterator<Item = Result<RawMessage<'a>>> + 'a>,
    topics: ResolvedTopics,
    sync: Synchroniser,
    ready: VecDeque<SyncedFrame>,
    done: bool,
    /// A container error, reported after the frames that were complete.
    error: Option<crate::IoError>,
}

impl<'a> Frames<'a> {
    /// The topics in use.
    pub fn topics(&self) -> &ResolvedTopics {
        &self.topics
    }
}

impl Iterator for Frames<'_> {
    type Item = Result<SyncedFrame>;

    fn next(&mut self) -> Option<Result<SyncedFrame>> {
        loop {
            if let Some(f) = self.ready.pop_front() {
                return Some(Ok(f));
            }
            if self.done {
                return self.error.take().map(Err);
            }
            match self.messages.next() {
                None => {
                    self.done = true;
                    self.ready.extend(self.sync.finish());
                }
                Some(Err(e)) => {
                    // a container error (e.g. a truncated file) ends the stream: keep the
                    // frames already complete, report the error once
                    self.done = true;
                    self.ready.extend(self.sync.finish());
                    self.error = Some(e);
                }
                Some(Ok(m)) => match event_of(&m, &self.topics) {
                    Err(e) => return Some(Err(e)),
                    Ok(Some(ev)) => self.ready.extend(self.sync.push(ev)),
                    Ok(None) => {}
                },
            }
        }
    }
}

impl Recording {
    /// The recording as frames (see [`Synchroniser`]), with topics resolved by `map`.
    pub fn frames(&self, map: &TopicMap, config: SyncConfig) -> Result<Frames<'_>> {
        let topics = map.resolve(&self.channels()?)?;
        Ok(Frames {
            messages: self.messages()?,
            topics,
            sync: Synchroniser::new(config),
            ready: VecDeque::new(),
            done: false,
            error: None,
        })
    }
}
