//! An explicit "the robot stood still" odometry for recordings without any (a LiDAR-only bag):
//! the trajectory generator needs a velocity history, and a planner must not invent one
//! silently. The synthetic channel has its own topic, so frames and logs show what was assumed.

use std::sync::Arc;

use vltgs_core::{Pose2, Twist2};

use crate::message::Topic;
use crate::msg::{Header, Odometry};
use crate::recording::Source;
use crate::schema::MESSAGE_ENCODING;
use crate::{IoError, Recording, Result, RosMessage, cdr};

/// The topic of the odometry [`Recording::with_still_odometry`] adds.
pub const STILL_ODOMETRY_TOPIC: &str = "/vltgs/assumed_still_odometry";

impl Recording {
    /// The first and last message times, nanoseconds since the epoch (`None` without messages).
    pub fn time_span(&self) -> Result<Option<(u64, u64)>> {
        match &self.source {
            #[cfg(feature = "sqlite")]
            Source::Sqlite(files) => {
                let spans = files.iter().map(crate::db3::Db3::time_span).collect::<Result<Vec<_>>>()?;
                Ok(spans.into_iter().flatten().reduce(|a, b| (a.0.min(b.0), a.1.max(b.1))))
            }
            Source::Overlay { base, .. } => base.time_span(),
            Source::Mcap(_) => {
                let mut span: Option<(u64, u64)> = None;
                for m in self.messages()? {
                    let t = m?.log_time_ns();
                    span = Some(span.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
                }
                Ok(span)
            }
        }
    }

    /// The same recording with odometry on [`STILL_ODOMETRY_TOPIC`] at `rate_hz` from its first
    /// to its last message: the robot at the origin of `odom`, at rest. For recordings that
    /// have no odometry at all; say so wherever the result is shown.
    pub fn with_still_odometry(self, rate_hz: f64) -> Result<Self> {
        if !(rate_hz.is_finite() && (1.0..=1000.0).contains(&rate_hz)) {
            return Err(IoError::invalid("assumed odometry", format!("rate {rate_hz} Hz is outside 1..=1000")));
        }
        let Some((first, last)) = self.time_span()? else {
            return Err(IoError::invalid("assumed odometry", "the recording has no message"));
        };
        let step = (1e9 / rate_hz).round() as u64;
        let mut messages = Vec::new();
        let mut t = first;
        while t <= last {
            let odom = Odometry::from_planar(Header::new(t, "odom"), "base_link", &Pose2::IDENTITY, &Twist2::ZERO);
            messages.push((t, cdr::encode(&odom)?));
            t += step;
        }
        let topic = Arc::new(Topic {
            topic: STILL_ODOMETRY_TOPIC.into(),
            schema_name: Odometry::TYPE_NAME.into(),
            message_encoding: MESSAGE_ENCODING.into(),
        });
        Ok(Self { source: Source::Overlay { base: Box::new(self), topic, messages } })
    }
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use vltgs_core::{LidarPoint, PointCloud};

    use super::*;
    use crate::msg::PointCloud2;
    use crate::{RecordingWriter, SyncConfig, TopicMap};

    #[test]
    fn lidar_only_recordings_get_frames_with_a_still_robot() {
        let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        for i in 0..4u64 {
            let t = 1_000_000_000 + i * 100_000_000;
            let cloud = PointCloud::new(vec![LidarPoint::xyz(5.0, 0.0, 0.2)]);
            w.write("/velodyne_points", t, &PointCloud2::from_cloud(&cloud, Header::new(t, "velodyne"))).unwrap();
        }
        let rec = Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap();
        assert_eq!(rec.time_span().unwrap(), Some((1_000_000_000, 1_300_000_000)));
        let rec = rec.with_still_odometry(50.0).unwrap();
        let ch = rec.channels().unwrap();
        assert_eq!(ch.iter().find(|c| c.topic == STILL_ODOMETRY_TOPIC).unwrap().message_count, 16);
        let times: Vec<u64> = rec.messages().unwrap().map(|m| m.unwrap().log_time_ns()).collect();
        assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
        let map = TopicMap { odometry: STILL_ODOMETRY_TOPIC.into(), ..TopicMap::husky() };
        let frames: Vec<_> = rec.frames(&map, SyncConfig::default()).unwrap().collect::<Result<_>>().unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].velocities.len(), 10);
        assert!(frames[0].velocities.iter().all(|v| v.value == Twist2::ZERO));
        assert_eq!(frames[1].odom_from_robot.as_ref().unwrap().value, Pose2::IDENTITY);
        assert!(
            Recording::from_bytes(
                RecordingWriter::new(Cursor::new(Vec::new())).unwrap().finish().unwrap().into_inner()
            )
            .unwrap()
            .with_still_odometry(50.0)
            .is_err()
        );
    }
}
