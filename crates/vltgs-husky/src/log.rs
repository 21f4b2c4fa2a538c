//! The decision log: a ROS 2 recording (MCAP) of what the loop saw, asked, heard and did, that
//! opens in Foxglove next to the input recording.
//!
//! | topic | type | when |
//! |---|---|---|
//! | `/tf_static` | `tf2_msgs/TFMessage`: `base_link → LiDAR frame`, `base_link → camera optical frame` (the mounts the loop used, [`DecisionLog::with_extrinsics`]) | once, at the start |
//! | `/tf` | `tf2_msgs/TFMessage`: `odom → base_link`, the frame's odometry | each decision |
//! | `/vltgs/overlay/compressed` | `sensor_msgs/CompressedImage` (JPEG, exactly what was sent; in the camera's frame) | each decision |
//! | `/vltgs/candidates` | `visualization_msgs/MarkerArray` (`base_link` of the frame, every pooled candidate; labels = the numbers drawn, empty for candidates out of view) | each decision |
//! | `/vltgs/selected_path` | `nav_msgs/Path` (`base_link` of the frame) | each decision with a path |
//! | `/vltgs/selected_id` | `std_msgs/Int32`: the number drawn and answered (-1: none) | each decision |
//! | `/vltgs/selected_candidate` | `std_msgs/Int32`: the same candidate's index in the goal-ordered pool (-1: none) | each decision |
//! | `/vltgs/prompt`, `/vltgs/raw_answer`, `/vltgs/outcome` | `std_msgs/String` | each decision |
//! | `/vltgs/latency/selector`, `/vltgs/latency/generator` | `std_msgs/Float64`, seconds | each decision |
//! | `/vltgs/planner` | `std_msgs/String`: the fast planner's switch ([`ReplanRecord::summary`]: who won, its score, the tracked path's and the pick's) | each switch, on a LiDAR frame |
//! | `/vltgs/planner_path` | `nav_msgs/Path` (`base_link` of the LiDAR frame): what is tracked from the switch on | each switch |
//! | `/cmd_vel` (the profile's topic) | `geometry_msgs/Twist` or `TwistStamped` | each control cycle |
//! | `/vltgs/fault` | `std_msgs/String`: `stop: CAUSE` when a watchdog brakes the robot, `clear: CAUSE` when it resumes | each fault |
//! | `/vltgs/recovery` | `std_msgs/String`: `start: PHASE` (back up, spin towards the goal) or `end: PHASE (planning afresh)` when progress stalled | each phase change |
//! | `/vltgs/dropped` | `std_msgs/String`: `TOPIC: N dropped (TOTAL in all): REASON` | at most once a second per topic |
//!
//! Stamps are `start_ns` plus the loop's time. Candidates and paths are stamped with their
//! frame's time, when `/tf` has that frame's `odom → base_link`: Foxglove's 3D panel places them
//! with the input recording's cloud and image in one scene.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use vltgs_io::RecordingWriter;
use vltgs_io::msg::{CompressedImage, Header, MarkerArray, Path as PathMsg, Twist, TwistStamped};
use vltgs_io::tf::{BASE_FRAME, CAMERA_FRAME, TF_STATIC_TOPIC, TF_TOPIC};

use crate::HuskyError;
use crate::control::Outcome;
use crate::extrinsics::Extrinsics;
use crate::runner::{DecisionRecord, LoopSink, ReplanRecord, TickRecord};
use crate::watchdog::{DroppedRecord, FaultRecord};
use vltgs_io::msg::{Float64Msg, Int32Msg, StringMsg};

/// A [`LoopSink`] writing the decision log.
pub struct DecisionLog {
    writer: Option<RecordingWriter<BufWriter<File>>>,
    start_ns: u64,
    command_topic: String,
    stamped: bool,
    decisions: usize,
    camera_frame: String,
    recovery: Option<crate::control::RecoveryPhase>,
}

impl std::fmt::Debug for DecisionLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DecisionLog").field("decisions", &self.decisions).finish()
    }
}

/// A candidate number as `std_msgs/Int32` carries it (-1 is taken for "none"; no candidate
/// list comes near the saturation).
fn int32(id: vltgs_core::CandidateId) -> i32 {
    i32::try_from(id.index()).unwrap_or(i32::MAX)
}

fn secs_ns(start_ns: u64, t: f64) -> u64 {
    start_ns.saturating_add((t.max(0.0) * 1e9).round() as u64)
}

impl DecisionLog {
    /// Creates the log file. `start_ns` is the loop's time 0 (ns since the epoch); commands go
    /// to `command_topic`, as `TwistStamped` when `stamped`.
    pub fn create(
        path: impl AsRef<Path>,
        start_ns: u64,
        command_topic: &str,
        stamped: bool,
    ) -> Result<Self, HuskyError> {
        Ok(DecisionLog {
            writer: Some(RecordingWriter::create(path)?),
            start_ns,
            command_topic: command_topic.to_string(),
            stamped,
            decisions: 0,
            camera_frame: CAMERA_FRAME.into(),
            recovery: None,
        })
    }

    /// Writes `/tf_static` with the mounts the loop uses (at `start_ns`), and stamps overlays
    /// with the camera's frame.
    pub fn with_extrinsics(mut self, extrinsics: &Extrinsics) -> Result<Self, HuskyError> {
        let t = self.start_ns;
        self.w()?.write(TF_STATIC_TOPIC, t, &extrinsics.static_tf(t))?;
        self.camera_frame = extrinsics.camera.frame.clone();
        Ok(self)
    }

    /// Decisions written so far.
    pub fn decisions(&self) -> usize {
        self.decisions
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), HuskyError> {
        if let Some(w) = self.writer.take() {
            w.finish()?;
        }
        Ok(())
    }

    fn w(&mut self) -> Result<&mut RecordingWriter<BufWriter<File>>, HuskyError> {
        self.writer
            .as_mut()
            .ok_or_else(|| HuskyError::Recording { what: "decision log".into(), reason: "written after finish".into() })
    }
}

impl LoopSink for DecisionLog {
    fn decision(&mut self, r: &DecisionRecord) -> Result<(), HuskyError> {
        let p = &r.prepared;
        let t = secs_ns(self.start_ns, r.applied_at_s);
        let frame_t = secs_ns(self.start_ns, p.stamp_s);
        let base = Header::new(frame_t, BASE_FRAME);
        let image = CompressedImage {
            header: Header::new(frame_t, self.camera_frame.clone()),
            format: "jpeg".into(),
            data: p.jpeg.bytes.clone(),
        };
        let paths: Vec<_> = p.candidates.iter().map(|c| c.path.clone()).collect();
        let mut markers = MarkerArray::from_paths(&paths, base.clone(), "candidates", 0.08);
        // Labels carry the number drawn on the image (what the selector answers); candidates out
        // of the camera's view were not offered and get no number.
        for m in markers.markers.iter_mut().filter(|m| m.ns == "candidates_labels") {
            // A marker's id is its candidate's index in the pool.
            let drawn = usize::try_from(m.id).ok().and_then(|k| p.drawn_number(k));
            m.text = drawn.map(|n| n.to_string()).unwrap_or_default();
        }
        let both = |c: &crate::control::Choice| format!("{} (pool candidate {})", c.id, c.candidate);
        let (id, candidate, outcome) = match &r.outcome {
            Outcome::Applied(c) => (int32(c.id), int32(c.candidate), format!("applied {}", both(c))),
            Outcome::Fallback { choice, reason } => {
                (int32(choice.id), int32(choice.candidate), format!("fallback {} ({reason})", both(choice)))
            }
            Outcome::Kept { reason } => (-1, -1, format!("kept the current path ({reason})")),
        };
        let raw = match &r.result {
            Ok(s) => s.raw_answer.clone(),
            Err(e) => format!("error: {e}"),
        };
        let latency = r.result.as_ref().map_or(r.applied_at_s - p.stamp_s, |s| s.latency.as_secs_f64());
        let selected = r.outcome.choice().map(|c| PathMsg::from_path2(&c.path, base.clone()));
        let generator = p.generate_time.as_secs_f64();
        let prompt = p.query.instruction().to_string();
        let w = self.w()?;
        w.write(TF_TOPIC, frame_t, &vltgs_io::tf::odometry_message(frame_t, &p.odom_from_robot))?;
        w.write("/vltgs/overlay/compressed", frame_t, &image)?;
        w.write("/vltgs/candidates", frame_t, &markers)?;
        if let Some(path) = &selected {
            w.write("/vltgs/selected_path", t, path)?;
        }
        w.write("/vltgs/selected_id", t, &Int32Msg { data: id })?;
        w.write("/vltgs/selected_candidate", t, &Int32Msg { data: candidate })?;
        w.write("/vltgs/prompt", frame_t, &StringMsg { data: prompt })?;
        w.write("/vltgs/raw_answer", t, &StringMsg { data: raw })?;
        w.write("/vltgs/outcome", t, &StringMsg { data: outcome })?;
        w.write("/vltgs/latency/selector", t, &Float64Msg { data: latency })?;
        w.write("/vltgs/latency/generator", frame_t, &Float64Msg { data: generator })?;
        self.decisions += 1;
        Ok(())
    }

    fn replan(&mut self, r: &ReplanRecord) -> Result<(), HuskyError> {
        let t = secs_ns(self.start_ns, r.now_s);
        let frame_t = secs_ns(self.start_ns, r.choice.stamp_s);
        let path = PathMsg::from_path2(&r.choice.path, Header::new(frame_t, BASE_FRAME));
        let w = self.w()?;
        // The LiDAR frame's odometry, so that the path has its place in Foxglove's 3D panel.
        w.write(TF_TOPIC, frame_t, &vltgs_io::tf::odometry_message(frame_t, &r.choice.odom_from_robot))?;
        w.write("/vltgs/planner_path", t, &path)?;
        w.write("/vltgs/planner", t, &StringMsg { data: r.summary() })?;
        Ok(())
    }

    fn tick(&mut self, r: &TickRecord) -> Result<(), HuskyError> {
        let t = secs_ns(self.start_ns, r.now_s);
        if r.recovery != self.recovery {
            let text = match r.recovery {
                Some(now) => format!("start: {}", now.name()),
                None => format!("end: {} (planning afresh)", self.recovery.map_or("recovery", |was| was.name())),
            };
            tracing::info!("recovery {text}");
            self.recovery = r.recovery;
            self.w()?.write("/vltgs/recovery", t, &StringMsg { data: text })?;
        }
        let topic = self.command_topic.clone();
        if self.stamped {
            let msg = TwistStamped::from_twist2(&r.command, Header::new(t, BASE_FRAME));
            self.w()?.write(&topic, t, &msg)?;
        } else {
            self.w()?.write(&topic, t, &Twist::from_twist2(&r.command))?;
        }
        Ok(())
    }

    fn perception_error(&mut self, stamp_s: f64, error: &HuskyError) {
        tracing::warn!("perception failed on the frame at {stamp_s:.3} s: {error}");
    }

    fn fault(&mut self, r: &FaultRecord) -> Result<(), HuskyError> {
        let text = format!("{}: {}", if r.active { "stop" } else { "clear" }, r.cause);
        if r.active {
            tracing::warn!("{text}");
        } else {
            tracing::info!("{text}");
        }
        let t = secs_ns(self.start_ns, r.at_s);
        self.w()?.write("/vltgs/fault", t, &StringMsg { data: text })?;
        Ok(())
    }

    fn input_dropped(&mut self, r: &DroppedRecord) -> Result<(), HuskyError> {
        let text = format!("{}: {} dropped ({} in all): {}", r.topic, r.count, r.total, r.reason);
        tracing::warn!("{text}");
        let t = secs_ns(self.start_ns, r.at_s);
        self.w()?.write("/vltgs/dropped", t, &StringMsg { data: text })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_io::Recording;

    #[test]
    fn faults_and_drops_are_in_the_log() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.mcap");
        let mut log = DecisionLog::create(&path, 1_000_000_000, "/cmd_vel", false).unwrap();
        log.fault(&FaultRecord { at_s: 2.0, cause: "odometry 0.20 s old (limit 0.15 s)".into(), active: true })
            .unwrap();
        log.fault(&FaultRecord { at_s: 3.5, cause: "odometry 0.20 s old (limit 0.15 s)".into(), active: false })
            .unwrap();
        let drop = DroppedRecord { at_s: 2.5, topic: "/points".into(), count: 3, total: 7, reason: "no x".into() };
        log.input_dropped(&drop).unwrap();
        log.finish().unwrap();
        let rec = Recording::open(&path).unwrap();
        let faults = rec.read_topic::<StringMsg>("/vltgs/fault").unwrap();
        assert_eq!(faults.len(), 2);
        assert_eq!(faults[0].0, 3_000_000_000);
        assert_eq!(faults[0].1.data, "stop: odometry 0.20 s old (limit 0.15 s)");
        assert!(faults[1].1.data.starts_with("clear: odometry"));
        let drops = rec.read_topic::<StringMsg>("/vltgs/dropped").unwrap();
        assert_eq!(drops[0].1.data, "/points: 3 dropped (7 in all): no x");
    }

    #[test]
    fn the_planners_switches_are_in_the_log() {
        use vltgs_candidates::planner::ScoredPath;
        use vltgs_core::{CandidateId, Path2, Pose2};

        use crate::{Choice, ChoiceSource, Replan};

        let scored = |index: usize, total: f64, advice_m: f64| ScoredPath {
            index,
            total,
            progress_m: 5.0,
            clearance_m: 1.5,
            consistency_m: 0.0,
            advice_m,
            rejected: false,
        };
        // Paths 0-2 of the generation, the tracked path (3) and the selector's pick (4): path 2 won.
        let scores = vec![
            scored(0, 1.0, 2.0),
            scored(1, 2.0, 1.0),
            scored(2, 4.25, 0.5),
            scored(3, 3.0, 1.0),
            scored(4, 4.0, 0.0),
        ];
        let replan =
            Replan::Switched { source: ChoiceSource::Planner, scores, tracked_at: Some(3), advice_at: Some(4) };
        let choice = Choice {
            stamp_s: 1.5,
            odom_from_robot: Pose2::new(2.0, 1.0, 0.3),
            id: CandidateId::new(2),
            candidate: CandidateId::new(2),
            path: Path2::from_xy(&[(1.0, 0.0), (2.0, 0.5)]).unwrap(),
            source: ChoiceSource::Planner,
        };
        let record = ReplanRecord { now_s: 1.6, choice, replan };
        let text = "planner: path 2 of 3 (score 4.25, progress 5.0 m, clearance 1.5 m); tracked 3.00; pick 4.00 (0.5 m from the winner)";
        assert_eq!(record.summary(), text);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.mcap");
        let mut log = DecisionLog::create(&path, 0, "/cmd_vel", false).unwrap();
        log.replan(&record).unwrap();
        log.finish().unwrap();
        let rec = Recording::open(&path).unwrap();
        let lines = rec.read_topic::<StringMsg>("/vltgs/planner").unwrap();
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].0, 1_600_000_000);
        assert_eq!(lines[0].1.data, text);
        let paths = rec.read_topic::<PathMsg>("/vltgs/planner_path").unwrap();
        assert_eq!(paths[0].1.poses.len(), 2);
        assert_eq!(
            (paths[0].1.header.stamp.sec, paths[0].1.header.stamp.nanosec),
            (1, 500_000_000),
            "its LiDAR frame's stamp"
        );
    }
}
