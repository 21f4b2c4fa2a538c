//! Conversions between ROS 2 messages and the vltgs-core vocabulary, at the boundary.
//!
//! Every conversion from a message checks what core requires (finite poses, valid fixes) and
//! says which message was bad.

mod cloud;
mod image;

pub use self::image::Compression;

use vltgs_core::{GeoFix, Path2, Point2, Pose2, Twist2};

use crate::msg::{
    ColorRGBA, Header, Marker, MarkerArray, NavSatFix, NavSatStatus, Odometry, Path, Point, Pose, PoseStamped,
    PoseWithCovariance, Quaternion, Twist, TwistStamped, TwistWithCovariance, Vector3,
};
use crate::{IoError, Result};

fn pose2_from_pose(p: &Pose, message: &'static str) -> Result<Pose2> {
    let pose = Pose2::new(p.position.x, p.position.y, p.orientation.yaw());
    if !pose.is_finite() {
        return Err(IoError::invalid(message, format!("pose is not finite: {pose:?}")));
    }
    Ok(pose)
}

fn pose_from_pose2(p: &Pose2) -> Pose {
    Pose { position: Point { x: p.x, y: p.y, z: 0.0 }, orientation: Quaternion::from_yaw(p.theta) }
}

impl Twist {
    /// The planar part: forward speed `linear.x` (m/s) and yaw rate `angular.z` (rad/s).
    pub fn to_twist2(&self) -> Twist2 {
        Twist2::new(self.linear.x, self.angular.z)
    }

    /// A twist with only `linear.x` and `angular.z` set.
    pub fn from_twist2(t: &Twist2) -> Self {
        Self { linear: Vector3 { x: t.v, y: 0.0, z: 0.0 }, angular: Vector3 { x: 0.0, y: 0.0, z: t.omega } }
    }
}

impl TwistStamped {
    /// A stamped planar twist.
    pub fn from_twist2(t: &Twist2, header: Header) -> Self {
        Self { header, twist: Twist::from_twist2(t) }
    }
}

impl Odometry {
    /// The planar pose `parent_from_child` (usually `odom_from_base_link`): x, y in metres and the
    /// yaw of the orientation. Errors on NaN or infinite values.
    pub fn pose2(&self) -> Result<Pose2> {
        pose2_from_pose(&self.pose.pose, "nav_msgs/Odometry")
    }

    /// The planar velocity in the child (body) frame.
    pub fn twist2(&self) -> Result<Twist2> {
        let t = self.twist.twist.to_twist2();
        if !t.is_finite() {
            return Err(IoError::invalid("nav_msgs/Odometry", format!("twist is not finite: {t:?}")));
        }
        Ok(t)
    }

    /// Odometry of a planar pose and twist, with zero covariance.
    pub fn from_planar(header: Header, child_frame_id: impl Into<String>, pose: &Pose2, twist: &Twist2) -> Self {
        Self {
            header,
            child_frame_id: child_frame_id.into(),
            pose: PoseWithCovariance { pose: pose_from_pose2(pose), covariance: [0.0; 36] },
            twist: TwistWithCovariance { twist: Twist::from_twist2(twist), covariance: [0.0; 36] },
        }
    }
}

impl NavSatFix {
    /// The fix, or `None` when the receiver reports no fix (status -1). An unknown (NaN)
    /// altitude becomes 0 m; out-of-range or non-finite latitude/longitude is an error.
    pub fn to_geo_fix(&self) -> Result<Option<GeoFix>> {
        if self.status.status < NavSatStatus::STATUS_FIX {
            return Ok(None);
        }
        let alt = if self.altitude.is_finite() { self.altitude } else { 0.0 };
        Ok(Some(GeoFix::new(self.latitude, self.longitude, alt)?))
    }

    /// A GPS fix message with unknown covariance.
    pub fn from_geo_fix(fix: &GeoFix, header: Header) -> Self {
        Self {
            header,
            status: NavSatStatus { status: NavSatStatus::STATUS_FIX, service: NavSatStatus::SERVICE_GPS },
            latitude: fix.latitude_deg,
            longitude: fix.longitude_deg,
            altitude: fix.altitude_m,
            position_covariance: [0.0; 9],
            position_covariance_type: 0,
        }
    }
}

impl Path {
    /// The x, y of every pose, in `header.frame_id`.
    pub fn to_path2(&self) -> Result<Path2> {
        let pts = self.poses.iter().map(|p| Point2::new(p.pose.position.x, p.pose.position.y)).collect();
        Path2::new(pts).map_err(|e| IoError::invalid("nav_msgs/Path", e.to_string()))
    }

    /// A path message whose poses face along the path (each toward the next waypoint, the last
    /// as the one before it); every pose carries the path's header.
    pub fn from_path2(path: &Path2, header: Header) -> Self {
        let pts = path.points();
        let mut yaw = 0.0;
        let poses = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if let Some(n) = pts.get(i + 1) {
                    let d = n - p;
                    if d.norm() > 0.0 {
                        yaw = d.y.atan2(d.x);
                    }
                }
                PoseStamped { header: header.clone(), pose: pose_from_pose2(&Pose2::new(p.x, p.y, yaw)) }
            })
            .collect();
        Self { header, poses }
    }
}

/// Distinct colours for numbered candidates (the overlay's order), RGBA in [0, 1].
const PALETTE: [[f32; 3]; 8] = [
    [0.90, 0.10, 0.10],
    [0.10, 0.45, 0.90],
    [0.10, 0.70, 0.20],
    [0.95, 0.60, 0.05],
    [0.60, 0.20, 0.80],
    [0.05, 0.75, 0.75],
    [0.90, 0.30, 0.60],
    [0.50, 0.50, 0.50],
];

impl MarkerArray {
    /// Candidate paths for Foxglove or RViz: a `DELETEALL` (so the previous set disappears),
    /// then per path a `LINE_STRIP` (`id` = index, line width `width_m` metres) and a text
    /// marker with its number (from 0, as the overlay and the paper number them: 0 = the one
    /// ending closest to the goal when the paths are in goal order) at its end.
    pub fn from_paths(paths: &[Path2], header: Header, ns: &str, width_m: f64) -> Self {
        let mut markers =
            vec![Marker { header: header.clone(), ns: ns.into(), action: Marker::DELETEALL, ..Default::default() }];
        for (i, path) in paths.iter().enumerate() {
            let [r, g, b] = PALETTE[i % PALETTE.len()];
            let color = ColorRGBA { r, g, b, a: 1.0 };
            let points: Vec<Point> = path.points().iter().map(|p| Point { x: p.x, y: p.y, z: 0.0 }).collect();
            let end = points.last().copied().unwrap_or_default();
            markers.push(Marker {
                header: header.clone(),
                ns: ns.into(),
                id: i as i32,
                marker_type: Marker::LINE_STRIP,
                action: Marker::ADD,
                scale: Vector3 { x: width_m, y: 0.0, z: 0.0 },
                color,
                points,
                ..Default::default()
            });
            markers.push(Marker {
                header: header.clone(),
                ns: format!("{ns}_labels"),
                id: i as i32,
                marker_type: Marker::TEXT_VIEW_FACING,
                action: Marker::ADD,
                pose: Pose { position: Point { z: 0.3, ..end }, orientation: Quaternion::default() },
                scale: Vector3 { x: 0.0, y: 0.0, z: 0.4 },
                color,
                text: i.to_string(),
                ..Default::default()
            });
        }
        Self { markers }
    }

    /// The `LINE_STRIP` markers' points (x, y, in the marker frame) in id order.
    pub fn line_strips(&self) -> Result<Vec<Path2>> {
        let mut strips: Vec<&Marker> =
            self.markers.iter().filter(|m| m.marker_type == Marker::LINE_STRIP && m.action == Marker::ADD).collect();
        strips.sort_by_key(|m| m.id);
        strips
            .iter()
            .map(|m| {
                let pose = pose2_from_pose(&m.pose, "visualization_msgs/Marker")?;
                let pts = m.points.iter().map(|p| pose.transform_point(&Point2::new(p.x, p.y))).collect();
                Path2::new(pts).map_err(|e| IoError::invalid("visualization_msgs/Marker", e.to_string()))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odometry_planar_round_trip() {
        let pose = Pose2::new(1.5, -2.0, 2.5);
        let twist = Twist2::new(0.8, -0.3);
        let o = Odometry::from_planar(Header::new(7, "odom"), "base_link", &pose, &twist);
        let back = o.pose2().unwrap();
        assert!((back.x - 1.5).abs() < 1e-12 && (back.y + 2.0).abs() < 1e-12);
        assert!((back.theta - 2.5).abs() < 1e-12);
        assert_eq!(o.twist2().unwrap(), twist);
        let mut bad = o.clone();
        bad.pose.pose.position.x = f64::NAN;
        assert!(bad.pose2().is_err());
    }

    #[test]
    fn yaw_of_unnormalised_quaternion() {
        let q = Quaternion::from_yaw(-1.0);
        let scaled = Quaternion { x: q.x * 3.0, y: q.y * 3.0, z: q.z * 3.0, w: q.w * 3.0 };
        assert!((scaled.yaw() + 1.0).abs() < 1e-12);
        // 90° about z then a roll: yaw stays 90°
        let (s, c) = (std::f64::consts::FRAC_PI_4.sin(), std::f64::consts::FRAC_PI_4.cos());
        let qz = Quaternion { x: 0.0, y: 0.0, z: s, w: c };
        let roll = 0.3f64;
        let (sr, cr) = (roll / 2.0).sin_cos();
        // qz * qx(roll)
        let q = Quaternion { w: qz.w * cr, x: qz.w * sr, y: qz.z * sr, z: qz.z * cr };
        assert!((q.yaw() - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{}", q.yaw());
    }

    #[test]
    fn navsat_no_fix_and_nan_altitude() {
        let fix = GeoFix::new(38.99, -76.94, 12.0).unwrap();
        let mut m = NavSatFix::from_geo_fix(&fix, Header::default());
        assert_eq!(m.to_geo_fix().unwrap(), Some(fix));
        m.altitude = f64::NAN;
        assert_eq!(m.to_geo_fix().unwrap().unwrap().altitude_m, 0.0);
        m.status.status = NavSatStatus::STATUS_NO_FIX;
        assert_eq!(m.to_geo_fix().unwrap(), None);
        m.status.status = 0;
        m.latitude = 123.0;
        assert!(m.to_geo_fix().is_err());
    }

    #[test]
    fn path_and_markers_round_trip() {
        let p = Path2::from_xy(&[(1.0, 0.0), (2.0, 1.0), (3.0, 1.0)]).unwrap();
        let msg = Path::from_path2(&p, Header::new(1, "base_link"));
        assert_eq!(msg.to_path2().unwrap(), p);
        assert!((msg.poses[0].pose.orientation.yaw() - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert_eq!(msg.poses[2].pose.orientation.yaw(), 0.0);
        let q = Path2::from_xy(&[(1.0, -1.0)]).unwrap();
        let arr = MarkerArray::from_paths(&[p.clone(), q.clone()], Header::default(), "candidates", 0.1);
        assert_eq!(arr.markers.len(), 5);
        assert_eq!(arr.markers[0].action, Marker::DELETEALL);
        assert_eq!(arr.markers[2].text, "0");
        assert_eq!(arr.markers[4].text, "1");
        assert_eq!(arr.line_strips().unwrap(), vec![p, q]);
    }
}
