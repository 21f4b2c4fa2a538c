//! `geometry_msgs/Transform` ↔ nalgebra, the TF messages vltgs writes, and reading a
//! recording's TF.

use nalgebra::{Isometry3, Quaternion as NaQuaternion, Translation3, UnitQuaternion, Vector3 as NaVector3};
use vltgs_core::Pose2;

use super::{BASE_FRAME, ODOM_FRAME, TF_STATIC_TOPIC, TF_TOPIC, TfBuffer};
use crate::message::same_type;
use crate::msg::{Header, Quaternion, TFMessage, Transform, TransformStamped, Vector3};
use crate::{IoError, Recording, Result, RosMessage};

impl Transform {
    /// `parent_from_child` as an isometry. A quaternion that is not of unit length is
    /// normalised (ROS tools write 6 to 9 digits); a zero or non-finite one is an error.
    pub fn to_isometry(&self) -> std::result::Result<Isometry3<f64>, String> {
        let t = &self.translation;
        let q = &self.rotation;
        let all = [t.x, t.y, t.z, q.x, q.y, q.z, q.w];
        if !all.iter().all(|v| v.is_finite()) {
            return Err(format!("not finite: translation {t:?}, rotation {q:?}"));
        }
        let q = NaQuaternion::new(q.w, q.x, q.y, q.z);
        if q.norm() < 1e-6 {
            return Err("zero quaternion".into());
        }
        Ok(Isometry3::from_parts(Translation3::new(t.x, t.y, t.z), UnitQuaternion::from_quaternion(q)))
    }

    /// The message of an isometry (`parent_from_child`).
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let t = iso.translation.vector;
        let q = iso.rotation.quaternion();
        Self {
            translation: Vector3 { x: t.x, y: t.y, z: t.z },
            rotation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
        }
    }
}

impl TransformStamped {
    /// `parent_from_child` at `stamp_ns`.
    pub fn new(
        stamp_ns: u64,
        parent: impl Into<String>,
        child: impl Into<String>,
        parent_from_child: &Isometry3<f64>,
    ) -> Self {
        Self {
            header: Header::new(stamp_ns, parent),
            child_frame_id: child.into(),
            transform: Transform::from_isometry(parent_from_child),
        }
    }

    /// A planar pose (x, y in metres, yaw) as `parent_from_child`, e.g. `odom → base_link`.
    pub fn from_pose2(stamp_ns: u64, parent: impl Into<String>, child: impl Into<String>, pose: &Pose2) -> Self {
        let iso = Isometry3::from_parts(
            Translation3::new(pose.x, pose.y, 0.0),
            UnitQuaternion::from_axis_angle(&NaVector3::z_axis(), pose.theta),
        );
        Self::new(stamp_ns, parent, child, &iso)
    }
}

/// A 4x4 rigid transform (e.g. a KITTI calibration's `[R | T]`) as an isometry; the rotation is
/// orthonormalised (calibration files print 7 digits), and one that is far from a rotation
/// (‖RᵀR − I‖ > 10⁻³ or a reflection) is an error naming `what`.
pub fn isometry_from_matrix(m: &nalgebra::Matrix4<f64>, what: &str) -> Result<Isometry3<f64>> {
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let bad = |reason: String| IoError::invalid("rigid transform", format!("{what}: {reason}"));
    if !m.iter().all(|v| v.is_finite()) {
        return Err(bad("not finite".into()));
    }
    let err = (r.transpose() * r - nalgebra::Matrix3::identity()).norm();
    if err > 1e-3 || r.determinant() < 0.0 {
        return Err(bad(format!("not a rotation (‖RᵀR − I‖ = {err:.2e}, det {:.3})", r.determinant())));
    }
    // the nearest rotation: U Vᵀ of the SVD
    let svd = r.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { return Err(bad("no SVD".into())) };
    let rot = nalgebra::Rotation3::from_matrix_unchecked(u * v_t);
    let t = m.fixed_view::<3, 1>(0, 3);
    Ok(Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), UnitQuaternion::from_rotation_matrix(&rot)))
}

/// The `/tf_static` message of a robot's sensor mounts: `base_link → lidar_frame` and
/// `base_link → camera_frame` (`robot_from_lidar`, `robot_from_camera`), stamped `stamp_ns`.
pub fn mounts_message(
    stamp_ns: u64,
    lidar: (&str, &Isometry3<f64>),
    camera: Option<(&str, &Isometry3<f64>)>,
) -> TFMessage {
    let mut transforms = vec![TransformStamped::new(stamp_ns, BASE_FRAME, lidar.0, lidar.1)];
    if let Some((frame, robot_from_camera)) = camera {
        transforms.push(TransformStamped::new(stamp_ns, BASE_FRAME, frame, robot_from_camera));
    }
    TFMessage { transforms }
}

/// The `/tf` message of one odometry pose: `odom → base_link` (`odom_from_robot`).
pub fn odometry_message(stamp_ns: u64, odom_from_robot: &Pose2) -> TFMessage {
    TFMessage { transforms: vec![TransformStamped::from_pose2(stamp_ns, ODOM_FRAME, BASE_FRAME, odom_from_robot)] }
}

impl Recording {
    /// The transforms of every `tf2_msgs/msg/TFMessage` channel whose topic is (or ends with)
    /// `/tf_static` (static) or `/tf` (dynamic); an empty buffer when there is none.
    pub fn tf_buffer(&self) -> Result<TfBuffer> {
        let mut tf = TfBuffer::new();
        let is_tf = |schema: &str| same_type(schema, TFMessage::TYPE_NAME);
        let kind = |topic: &str| {
            if topic == TF_STATIC_TOPIC || topic.ends_with(TF_STATIC_TOPIC) {
                Some(true)
            } else if topic == TF_TOPIC || topic.ends_with(TF_TOPIC) {
                Some(false)
            } else {
                None
            }
        };
        if !self.channels()?.iter().any(|c| is_tf(&c.schema_name) && kind(&c.topic).is_some()) {
            return Ok(tf);
        }
        for m in self.messages()? {
            let m = m?;
            let Some(is_static) = kind(m.topic()) else { continue };
            if !is_tf(m.schema_name()) {
                continue;
            }
            tf.add_message(&m.decode::<TFMessage>()?, is_static)?;
        }
        Ok(tf)
    }

    /// The `header.frame_id` of the first message on `topic` whose type starts with a
    /// `std_msgs/Header` (clouds, images, packets, odometry: only the header is decoded), or
    /// `None` when the topic has no message.
    pub fn frame_id_of(&self, topic: &str) -> Result<Option<String>> {
        for m in self.messages()? {
            let m = m?;
            if m.topic() == topic {
                // the header is the first field of these types, and CDR decoding ignores the
                // bytes after it
                let header: Header = crate::cdr::decode(m.data()).map_err(|e| IoError::WrongType {
                    topic: topic.to_string(),
                    expected: "a message starting with std_msgs/Header".into(),
                    found: format!("{} ({e})", m.schema_name()),
                })?;
                return Ok(Some(header.frame_id));
            }
        }
        Ok(None)
    }
}
