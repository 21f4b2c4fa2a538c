//! TF: a small transform buffer (sans-io) over ROS 2's `/tf_static` and `/tf`, and the
//! conversions between `geometry_msgs/Transform` and nalgebra isometries.
//!
//! Frames form a tree: every child has one parent (`parent_from_child` on the edge). Static
//! edges hold one transform; dynamic edges a time series, looked up by linear interpolation of
//! the translation and slerp of the rotation between the two nearest stamps. A lookup chains
//! the edges through the nearest common ancestor, so `base_link → velodyne` works when the
//! recording gives `base_link → lidar_mount → velodyne`.
//!
//! ```
//! use nalgebra::{Isometry3, Vector3};
//! use vltgs_io::msg::TransformStamped;
//! use vltgs_io::tf::{At, TfBuffer};
//!
//! let mut tf = TfBuffer::new();
//! let up = Isometry3::translation(0.0, 0.0, 0.5);
//! tf.add_static(&TransformStamped::new(0, "base_link", "lidar_mount", &up))?;
//! tf.add_static(&TransformStamped::new(0, "lidar_mount", "velodyne", &Isometry3::translation(0.1, 0.0, 0.2)))?;
//! let robot_from_velodyne = tf.lookup("base_link", "velodyne", At::Latest)?;
//! assert!((robot_from_velodyne.translation.vector - Vector3::new(0.1, 0.0, 0.7)).norm() < 1e-12);
//! assert!(tf.lookup("base_link", "camera", At::Latest).is_err()); // unknown frame
//! # Ok::<(), vltgs_io::IoError>(())
//! ```

mod convert;

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::Isometry3;

pub use self::convert::{isometry_from_matrix, mounts_message, odometry_message};
use crate::msg::{TFMessage, TransformStamped};
use crate::{IoError, Result};

/// The topic of transforms that change (`odom → base_link`).
pub const TF_TOPIC: &str = "/tf";
/// The topic of transforms that never change (sensor mounts), latched (transient local).
pub const TF_STATIC_TOPIC: &str = "/tf_static";

/// The robot's frame (REP-105 `base_link`: on the ground under the robot's centre here).
pub const BASE_FRAME: &str = "base_link";
/// The odometry frame (REP-105).
pub const ODOM_FRAME: &str = "odom";
/// The LiDAR's frame in the recordings vltgs writes.
pub const LIDAR_FRAME: &str = "velodyne";
/// The camera's optical frame (x right, y down, z forward) in the recordings vltgs writes.
pub const CAMERA_FRAME: &str = "camera_color_optical_frame";

/// Why a transform lookup failed.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum TfFailure {
    /// A frame appears in no transform.
    UnknownFrame {
        /// The frame.
        frame: String,
        /// The frames the buffer knows.
        known: Vec<String>,
    },
    /// A dynamic edge has no sample around the time asked.
    OutOfRange {
        /// The child frame of the edge.
        child: String,
        /// The time asked, ns since the epoch.
        at_ns: u64,
        /// The edge's first and last stamps, ns since the epoch.
        span_ns: (u64, u64),
    },
    /// Following parents from a frame came back to it.
    Cycle {
        /// The frames of the cycle, in the order walked.
        frames: Vec<String>,
    },
    /// The two frames are in different trees.
    NotConnected {
        /// The root above the source frame.
        source_root: String,
        /// The root above the target frame.
        target_root: String,
    },
    /// A transform is not a rigid motion (non-finite numbers, a zero quaternion).
    BadTransform {
        /// The child frame of the transform.
        child: String,
        /// What was wrong.
        reason: String,
    },
}

impl std::fmt::Display for TfFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TfFailure::UnknownFrame { frame, known } => {
                write!(f, "frame {frame:?} is in no transform (known: {})", known.join(", "))
            }
            TfFailure::OutOfRange { child, at_ns, span_ns } => write!(
                f,
                "{child}: no transform at {:.3} s, the samples span {:.3}..{:.3} s",
                *at_ns as f64 * 1e-9,
                span_ns.0 as f64 * 1e-9,
                span_ns.1 as f64 * 1e-9
            ),
            TfFailure::Cycle { frames } => write!(f, "the parents form a cycle: {}", frames.join(" → ")),
            TfFailure::NotConnected { source_root, target_root } => {
                write!(f, "not connected (the source's tree has root {source_root}, the target's {target_root})")
            }
            TfFailure::BadTransform { child, reason } => write!(f, "transform of {child}: {reason}"),
        }
    }
}

/// When to look a transform up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum At {
    /// Each dynamic edge's newest sample (tf2's `Time(0)`, simplified: not the latest time
    /// common to all edges).
    Latest,
    /// This time, ns since the epoch: dynamic edges are interpolated between the two samples
    /// around it; a time outside an edge's samples is an error.
    Time(u64),
}

#[derive(Debug, Clone)]
enum Edge {
    Static(Isometry3<f64>),
    /// Samples sorted by stamp, one per stamp.
    Dynamic(Vec<(u64, Isometry3<f64>)>),
}

/// A transform tree built from `/tf_static` and `/tf` messages (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct TfBuffer {
    /// child → (parent, parent_from_child)
    edges: BTreeMap<String, (String, Edge)>,
}

impl TfBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// True when no transform was added.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Every frame named by a transform, sorted.
    pub fn frames(&self) -> Vec<String> {
        let mut set: BTreeSet<&str> = BTreeSet::new();
        for (child, (parent, _)) in &self.edges {
            set.insert(child);
            set.insert(parent);
        }
        set.into_iter().map(String::from).collect()
    }

    /// Whether the buffer names `frame`.
    pub fn has_frame(&self, frame: &str) -> bool {
        self.edges.contains_key(frame) || self.edges.values().any(|(p, _)| p == frame)
    }

    /// The parent of `frame` and whether their transform is static, if `frame` has a parent.
    pub fn parent_of(&self, frame: &str) -> Option<(&str, bool)> {
        self.edges.get(frame).map(|(p, e)| (p.as_str(), matches!(e, Edge::Static(_))))
    }

    fn checked(t: &TransformStamped) -> Result<Isometry3<f64>> {
        let bad = |reason: String| IoError::Tf {
            target_frame: t.header.frame_id.clone(),
            source_frame: t.child_frame_id.clone(),
            failure: TfFailure::BadTransform { child: t.child_frame_id.clone(), reason },
        };
        if t.child_frame_id.is_empty() || t.header.frame_id.is_empty() {
            return Err(bad("empty frame id".into()));
        }
        if t.child_frame_id == t.header.frame_id {
            return Err(bad("a frame cannot be its own parent".into()));
        }
        t.transform.to_isometry().map_err(bad)
    }

    /// Adds a static transform (`/tf_static`); a child given a new parent is re-parented, as
    /// tf2 does.
    pub fn add_static(&mut self, t: &TransformStamped) -> Result<()> {
        let iso = Self::checked(t)?;
        self.edges.insert(t.child_frame_id.clone(), (t.header.frame_id.clone(), Edge::Static(iso)));
        Ok(())
    }

    /// Adds one sample of a dynamic transform (`/tf`) at its header stamp. A sample at a stamp
    /// already held replaces it; a new parent replaces the child's edge.
    pub fn add_dynamic(&mut self, t: &TransformStamped) -> Result<()> {
        let iso = Self::checked(t)?;
        let stamp = t.header.stamp.as_nanos();
        let parent = &t.header.frame_id;
        match self.edges.get_mut(&t.child_frame_id) {
            Some((p, Edge::Dynamic(samples))) if p == parent => match samples.binary_search_by_key(&stamp, |s| s.0) {
                Ok(i) => samples[i].1 = iso,
                Err(i) => samples.insert(i, (stamp, iso)),
            },
            _ => {
                self.edges.insert(t.child_frame_id.clone(), (parent.clone(), Edge::Dynamic(vec![(stamp, iso)])));
            }
        }
        Ok(())
    }

    /// Adds every transform of a message, static (`/tf_static`) or not (`/tf`).
    pub fn add_message(&mut self, msg: &TFMessage, is_static: bool) -> Result<()> {
        for t in &msg.transforms {
            if is_static { self.add_static(t)? } else { self.add_dynamic(t)? }
        }
        Ok(())
    }

    fn edge_at(&self, child: &str, edge: &Edge, at: At) -> std::result::Result<Isometry3<f64>, TfFailure> {
        let samples = match edge {
            Edge::Static(iso) => return Ok(*iso),
            Edge::Dynamic(s) => s,
        };
        let (first, last) = (samples[0], samples[samples.len() - 1]);
        let t = match at {
            At::Latest => return Ok(last.1),
            At::Time(t) => t,
        };
        let out = || TfFailure::OutOfRange { child: child.to_string(), at_ns: t, span_ns: (first.0, last.0) };
        let i = samples.partition_point(|s| s.0 <= t);
        if i == 0 {
            return Err(out());
        }
        let (t0, a) = samples[i - 1];
        if t0 == t {
            return Ok(a);
        }
        let Some(&(t1, b)) = samples.get(i) else { return Err(out()) };
        let s = (t - t0) as f64 / (t1 - t0) as f64;
        let translation = a.translation.vector.lerp(&b.translation.vector, s);
        // slerp takes the short way; two opposite rotations (180° apart) have no unique path,
        // the nearer sample is taken then
        let rotation =
            a.rotation.try_slerp(&b.rotation, s, 1e-9).unwrap_or(if s < 0.5 { a.rotation } else { b.rotation });
        Ok(Isometry3::from_parts(translation.into(), rotation))
    }

    /// `root_from_frame` of the chain above `frame`: the frames walked (from `frame` to the
    /// root) and the transform of each step.
    fn chain(&self, frame: &str, at: At) -> std::result::Result<Vec<(String, Isometry3<f64>)>, TfFailure> {
        let mut out: Vec<(String, Isometry3<f64>)> = vec![(frame.to_string(), Isometry3::identity())];
        let mut seen: BTreeSet<String> = BTreeSet::from([frame.to_string()]);
        let mut cur = frame.to_string();
        while let Some((parent, edge)) = self.edges.get(&cur) {
            let step = self.edge_at(&cur, edge, at)?;
            let acc = step * out[out.len() - 1].1; // parent_from_frame
            if !seen.insert(parent.clone()) {
                let mut frames: Vec<String> = out.iter().map(|(f, _)| f.clone()).collect();
                frames.push(parent.clone());
                return Err(TfFailure::Cycle { frames });
            }
            out.push((parent.clone(), acc));
            cur = parent.clone();
        }
        Ok(out)
    }

    /// `target_from_source` at `at`: a point in `source` coordinates, multiplied on the left,
    /// comes out in `target` coordinates.
    pub fn lookup(&self, target: &str, source: &str, at: At) -> Result<Isometry3<f64>> {
        let err = |failure: TfFailure| IoError::Tf {
            target_frame: target.to_string(),
            source_frame: source.to_string(),
            failure,
        };
        for f in [source, target] {
            if !self.has_frame(f) {
                return Err(err(TfFailure::UnknownFrame { frame: f.to_string(), known: self.frames() }));
            }
        }
        if target == source {
            return Ok(Isometry3::identity());
        }
        let up_source = self.chain(source, at).map_err(err)?;
        let up_target = self.chain(target, at).map_err(err)?;
        for (frame, ancestor_from_source) in &up_source {
            if let Some((_, ancestor_from_target)) = up_target.iter().find(|(f, _)| f == frame) {
                return Ok(ancestor_from_target.inverse() * ancestor_from_source);
            }
        }
        let root = |c: &[(String, Isometry3<f64>)]| c.last().map_or(String::new(), |(f, _)| f.clone());
        Err(err(TfFailure::NotConnected { source_root: root(&up_source), target_root: root(&up_target) }))
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use nalgebra::{Translation3, UnitQuaternion, Vector3 as NaVector3};
    use vltgs_core::Pose2;

    use super::*;
    use crate::msg::{Quaternion, Transform};

    fn yaw(theta: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&NaVector3::z_axis(), theta)
    }

    fn failure(e: IoError) -> TfFailure {
        match e {
            IoError::Tf { failure, .. } => failure,
            other => panic!("{other}"),
        }
    }

    #[test]
    fn chains_through_the_common_ancestor() {
        let mut tf = TfBuffer::new();
        let mount = Isometry3::from_parts(Translation3::new(0.2, 0.0, 0.5), yaw(FRAC_PI_2));
        tf.add_static(&TransformStamped::new(0, "base_link", "lidar_mount", &mount)).unwrap();
        tf.add_static(&TransformStamped::new(0, "lidar_mount", "velodyne", &Isometry3::translation(1.0, 0.0, 0.1)))
            .unwrap();
        tf.add_static(&TransformStamped::new(0, "base_link", "camera", &Isometry3::translation(0.3, 0.0, 0.4)))
            .unwrap();
        // the mount turns 90° left: the velodyne's 1 m along the mount's x is 1 m to the left
        let b = tf.lookup("base_link", "velodyne", At::Latest).unwrap();
        assert!((b.translation.vector - NaVector3::new(0.2, 1.0, 0.6)).norm() < 1e-12, "{b}");
        // sibling to sibling through base_link
        let c = tf.lookup("camera", "velodyne", At::Latest).unwrap();
        let p = c * nalgebra::Point3::origin();
        assert!((p.coords - NaVector3::new(-0.1, 1.0, 0.2)).norm() < 1e-12, "{p}");
        // and back
        let v = tf.lookup("velodyne", "camera", At::Latest).unwrap();
        assert!((v * c).translation.vector.norm() < 1e-12);
        assert_eq!(tf.lookup("camera", "camera", At::Time(5)).unwrap(), Isometry3::identity());
    }

    #[test]
    fn interpolates_translation_and_rotation() {
        let mut tf = TfBuffer::new();
        let a = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), yaw(0.0));
        let b = Isometry3::from_parts(Translation3::new(2.0, -4.0, 0.0), yaw(1.0));
        tf.add_dynamic(&TransformStamped::new(1_000, "odom", "base_link", &a)).unwrap();
        tf.add_dynamic(&TransformStamped::new(3_000, "odom", "base_link", &b)).unwrap();
        tf.add_static(&TransformStamped::new(0, "base_link", "velodyne", &Isometry3::translation(0.0, 0.0, 0.7)))
            .unwrap();
        let m = tf.lookup("odom", "base_link", At::Time(1_500)).unwrap();
        assert!((m.translation.vector - NaVector3::new(0.5, -1.0, 0.0)).norm() < 1e-12);
        assert!((m.rotation.angle() - 0.25).abs() < 1e-12);
        let v = tf.lookup("odom", "velodyne", At::Time(3_000)).unwrap();
        assert!((v.translation.vector - NaVector3::new(2.0, -4.0, 0.7)).norm() < 1e-12);
        assert_eq!(tf.lookup("odom", "base_link", At::Latest).unwrap(), b);
        for t in [999, 3_001] {
            let f = failure(tf.lookup("odom", "velodyne", At::Time(t)).unwrap_err());
            assert_eq!(f, TfFailure::OutOfRange { child: "base_link".into(), at_ns: t, span_ns: (1_000, 3_000) });
        }
        // a sample out of order lands in its place
        tf.add_dynamic(&TransformStamped::new(2_000, "odom", "base_link", &Isometry3::translation(9.0, 0.0, 0.0)))
            .unwrap();
        let m = tf.lookup("odom", "base_link", At::Time(2_000)).unwrap();
        assert_eq!(m.translation.vector.x, 9.0);
    }

    #[test]
    fn clear_errors() {
        let mut tf = TfBuffer::new();
        let id = Isometry3::identity();
        tf.add_static(&TransformStamped::new(0, "a", "b", &id)).unwrap();
        tf.add_static(&TransformStamped::new(0, "b", "c", &id)).unwrap();
        tf.add_static(&TransformStamped::new(0, "x", "y", &id)).unwrap();
        let e = tf.lookup("a", "nowhere", At::Latest).unwrap_err();
        assert!(e.to_string().contains("\"nowhere\" is in no transform (known: a, b, c, x, y)"), "{e}");
        assert_eq!(
            failure(tf.lookup("y", "c", At::Latest).unwrap_err()),
            TfFailure::NotConnected { source_root: "a".into(), target_root: "x".into() }
        );
        tf.add_static(&TransformStamped::new(0, "c", "a", &id)).unwrap();
        let TfFailure::Cycle { frames } = failure(tf.lookup("x", "b", At::Latest).unwrap_err()) else { panic!() };
        assert_eq!(frames, ["b", "a", "c", "b"]);
        let mut bad = TransformStamped::new(0, "a", "q", &id);
        bad.transform.rotation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(tf.add_static(&bad).unwrap_err().to_string().contains("zero quaternion"));
        assert!(tf.add_static(&TransformStamped::new(0, "a", "a", &id)).is_err());
    }

    #[test]
    fn transform_messages_round_trip() {
        let iso =
            Isometry3::from_parts(Translation3::new(1.0, -2.0, 3.0), UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3));
        let back = Transform::from_isometry(&iso).to_isometry().unwrap();
        assert!((back.to_homogeneous() - iso.to_homogeneous()).norm() < 1e-12);
        let msg = TFMessage {
            transforms: vec![TransformStamped::from_pose2(7, "odom", "base_link", &Pose2::new(1.0, 2.0, 0.5))],
        };
        let decoded: TFMessage = crate::decode(&crate::encode(&msg).unwrap()).unwrap();
        assert_eq!(decoded, msg);
        assert!((decoded.transforms[0].transform.rotation.yaw() - 0.5).abs() < 1e-12);
    }
}
