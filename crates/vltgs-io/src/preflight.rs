//! What to check of a recording before it is replayed through the loop (`vltgs plan` does): which topic
//! carries each sensor, that there is odometry (or a stand-in for a robot standing still), where
//! the goal is when none is given, and that the LiDAR fits the generator's range image. Each
//! check fails with the recording named and what it holds, before the loop would fail on its
//! first frame.

use vltgs_core::{GeoFix, PointCloud, RangeImage, RangeImageConfig};

use crate::msg::NavSatFix;
use crate::topics::GOAL_FIX_TOPIC;
use crate::{IoError, Recording, ResolvedTopics, STILL_ODOMETRY_TOPIC, TopicMap};

/// Rate of the synthetic odometry of a recording without one, Hz.
pub const STILL_ODOMETRY_HZ: f64 = 50.0;

/// A recording with each sensor's topic found, odometry included.
#[derive(Debug)]
pub struct PlanInput {
    /// The recording (with the synthetic still odometry when it was asked for).
    pub recording: Recording,
    /// The topics to replay: the profile's, with the odometry topic replaced by
    /// [`STILL_ODOMETRY_TOPIC`] for a still robot.
    pub topics: TopicMap,
    /// The channels found for each role.
    pub resolved: ResolvedTopics,
    /// The odometry channel (always found: [`PlanInput::open`] refuses a recording without).
    pub odometry: String,
}

impl PlanInput {
    /// Finds the profile's `topics` in `recording` (named `name` in errors). The LiDAR is
    /// required. So is odometry, since the trajectory generator needs each LiDAR frame's last
    /// 10 body velocities; `assume_still` stands in for it on a recording that has none (the
    /// robot at the origin, zero velocity, [`STILL_ODOMETRY_HZ`]) and is refused on one that has.
    pub fn open(
        mut recording: Recording,
        mut topics: TopicMap,
        assume_still: bool,
        name: &str,
    ) -> Result<PlanInput, IoError> {
        let no_lidar = |e: IoError| IoError::Recording { path: name.into(), reason: format!("no LiDAR: {e}") };
        let mut resolved = topics.resolve(&recording.channels()?).map_err(no_lidar)?;
        if assume_still {
            if let Some(odometry) = &resolved.odometry {
                return Err(IoError::Recording {
                    path: name.into(),
                    reason: format!("has odometry ({odometry}): a robot standing still is assumed only without one"),
                });
            }
            recording = recording.with_still_odometry(STILL_ODOMETRY_HZ)?;
            topics.odometry = STILL_ODOMETRY_TOPIC.into();
            resolved = topics.resolve(&recording.channels()?).map_err(no_lidar)?;
        }
        let Some(odometry) = resolved.odometry.clone() else {
            return Err(IoError::Recording {
                path: name.into(),
                reason: format!(
                    "no odometry channel (nav_msgs/msg/Odometry, the profile names {}): the trajectory generator \
                     needs the last 10 body velocities of each LiDAR frame; the recording has {}. \
                     A robot standing still can be assumed instead (`vltgs plan --assume-still`)",
                    topics.odometry,
                    channel_list(&recording)?
                ),
            });
        };
        Ok(PlanInput { recording, topics, resolved, odometry })
    }
}

/// The goal a recording carries: its first fix on [`GOAL_FIX_TOPIC`] (the fixtures and
/// `vltgs sim` write one); `None` when there is none.
pub fn recorded_goal(rec: &Recording) -> Result<Option<GeoFix>, IoError> {
    // a recording without the topic (or whose topic does not decode) simply has no goal
    let fixes = rec.read_topic::<NavSatFix>(GOAL_FIX_TOPIC).unwrap_or_default();
    Ok(fixes.first().map(|(_, m)| m.to_geo_fix()).transpose()?.flatten())
}

/// `topic (type), ...` of every channel, or `no channel`.
fn channel_list(rec: &Recording) -> Result<String, IoError> {
    let list: Vec<String> = rec.channels()?.iter().map(|c| format!("{} ({})", c.topic, c.schema_name)).collect();
    Ok(if list.is_empty() { "no channel".into() } else { list.join(", ") })
}

/// Checks that a replay's first LiDAR frame (`scans`, stamped `stamp_s` seconds) fits the
/// generator's range image. The loop logs a frame it cannot use and goes on, so a LiDAR the
/// image cannot take (e.g. 32 rings for its 16 rows) would end in no decision at all; `lidar`
/// names the profile's LiDAR model in the error and `name` the recording.
pub fn check_lidar_fits(
    scans: &[PointCloud],
    stamp_s: f64,
    config: &RangeImageConfig,
    lidar: &str,
    name: &str,
) -> Result<(), IoError> {
    RangeImage::from_scans(scans, config).map(|_| ()).map_err(|e| IoError::Recording {
        path: name.into(),
        reason: format!(
            "the LiDAR frame at {stamp_s:.3} s does not fit the generator's range image ({e}; profile LiDAR {lidar}; \
             another sensor than a VLP-16 must be named in the profile's [lidar] model)"
        ),
    })
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use vltgs_core::{LidarPoint, PointCloud};

    use crate::RecordingWriter;
    use crate::msg::{Header, PointCloud2};

    use super::*;

    /// Two LiDAR clouds 0.1 s apart, optionally a goal fix.
    fn lidar_only(goal: Option<&GeoFix>) -> Recording {
        let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        for (k, t) in [1_000_000_000u64, 1_100_000_000].into_iter().enumerate() {
            let cloud = PointCloud::new(vec![LidarPoint::xyz(5.0 + k as f32, 0.0, 0.2)]);
            w.write("/velodyne_points", t, &PointCloud2::from_cloud(&cloud, Header::new(t, "velodyne"))).unwrap();
        }
        if let Some(fix) = goal {
            w.write(GOAL_FIX_TOPIC, 1_000_000_000, &NavSatFix::from_geo_fix(fix, Header::new(1_000_000_000, "gps")))
                .unwrap();
        }
        Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap()
    }

    #[test]
    fn without_odometry_it_names_what_the_recording_has() {
        let e = PlanInput::open(lidar_only(None), TopicMap::husky(), false, "rec.mcap").unwrap_err().to_string();
        assert!(e.contains("rec.mcap") && e.contains("no odometry channel"), "{e}");
        assert!(
            e.contains("/odometry/filtered") && e.contains("/velodyne_points (sensor_msgs/msg/PointCloud2)"),
            "{e}"
        );
    }

    #[test]
    fn a_still_robot_stands_in_for_missing_odometry_and_only_then() {
        let input = PlanInput::open(lidar_only(None), TopicMap::husky(), true, "rec").unwrap();
        assert_eq!(input.odometry, STILL_ODOMETRY_TOPIC);
        assert_eq!(input.topics.odometry, STILL_ODOMETRY_TOPIC);
        assert_eq!(input.resolved.lidar, "/velodyne_points");
        // asked again on the recording that now has odometry: refused, naming the channel
        let e = PlanInput::open(input.recording, TopicMap::husky(), true, "rec").unwrap_err().to_string();
        assert!(e.contains("has odometry") && e.contains(STILL_ODOMETRY_TOPIC), "{e}");
    }

    #[test]
    fn no_lidar_is_an_error_naming_the_recording() {
        let w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        let rec = Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap();
        let e = PlanInput::open(rec, TopicMap::husky(), true, "empty.mcap").unwrap_err().to_string();
        assert!(e.contains("empty.mcap") && e.contains("no LiDAR"), "{e}");
    }

    #[test]
    fn the_goal_is_the_recordings_first_goal_fix() {
        let fix = GeoFix::new(38.9869, -76.9426, 12.0).unwrap();
        let got = recorded_goal(&lidar_only(Some(&fix))).unwrap().expect("a goal");
        assert!((got.latitude_deg - fix.latitude_deg).abs() < 1e-12);
        assert!((got.longitude_deg - fix.longitude_deg).abs() < 1e-12);
        assert_eq!(recorded_goal(&lidar_only(None)).unwrap(), None);
    }

    #[test]
    fn a_lidar_with_more_rings_than_rows_is_refused() {
        // rings 0..=31, as a 32-ring sensor reports them
        let points = (0..32u16)
            .map(|r| LidarPoint { ring: Some(r), ..LidarPoint::xyz(5.0, 0.0, -1.0 + 0.06 * r as f32) })
            .collect();
        let scans = vec![PointCloud::new(points); 3];
        let e =
            check_lidar_fits(&scans, 1.0, &RangeImageConfig::vlp16(), "VLP-16", "vlp32.mcap").unwrap_err().to_string();
        assert!(e.contains("vlp32.mcap") && e.contains("does not fit") && e.contains("VLP-16"), "{e}");
        // the same scans resampled by elevation (as the profile does for another model) fit
        let ok = RangeImageConfig { rows_from: vltgs_core::RowSource::Elevation, ..RangeImageConfig::vlp16() };
        check_lidar_fits(&scans, 1.0, &ok, "VLP-32C", "vlp32.mcap").unwrap();
    }
}
