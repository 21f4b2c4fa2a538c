//! LiDAR scans into the obstacle field: the sensor frame moved into the robot frame, ground
//! returns and overhangs dropped by height, the robot's own body dropped by its footprint.
//! Kept apart from `field.rs` so that the field does not depend on the footprint queries
//! (which depend on the field).

use vltgs_core::{Point2, PointCloud, Pose2};

use crate::footprint::Shape;
use crate::{FieldStats, Footprint, LidarFilter, ObstacleField};

impl ObstacleField {
    /// Rebuilds from a LiDAR scan in the sensor frame: points are moved into the robot frame
    /// with `filter.robot_from_lidar` (a level mount `filter.lidar_height` metres above the
    /// ground), those outside `[min_height, max_height]` above the ground are dropped (ground
    /// returns, overhangs), and so are self-returns inside `footprint` at the current pose when
    /// `filter.drop_self_returns` is set.
    pub fn rebuild_from_cloud(&mut self, cloud: &PointCloud, filter: &LidarFilter, footprint: &Footprint) {
        let shape = Shape::new(footprint, 0.0);
        let m: Pose2 = filter.robot_from_lidar;
        let (s, c) = m.theta.sin_cos();
        self.rebuild_staged(|staged| {
            let mut stats = FieldStats { input: cloud.len(), ..FieldStats::default() };
            for p in cloud.points() {
                let z = p.z as f64 + filter.lidar_height;
                if !(z >= filter.min_height && z <= filter.max_height) {
                    stats.outside_height_band += 1;
                    continue;
                }
                let (x, y) = (p.x as f64, p.y as f64);
                let q = Point2::new(c * x - s * y + m.x, s * x + c * y + m.y);
                if filter.drop_self_returns && shape.contains_local(q.x, q.y) {
                    stats.self_returns += 1;
                    continue;
                }
                staged.push(q);
            }
            stats
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::LidarPoint;

    #[test]
    fn cloud_filter_drops_ground_overhangs_self_returns_and_far_points() {
        let filter = LidarFilter {
            robot_from_lidar: Pose2::new(0.2, 0.0, std::f64::consts::FRAC_PI_2),
            lidar_height: 0.5,
            min_height: 0.15,
            max_height: 1.2,
            drop_self_returns: true,
        };
        let cloud = PointCloud::new(vec![
            LidarPoint::xyz(0.0, -2.0, 0.0),  // 2 m ahead of the robot after the 90° mount: kept
            LidarPoint::xyz(0.0, -2.0, -0.5), // on the ground
            LidarPoint::xyz(0.0, -2.0, 1.0),  // 1.5 m up: overhang
            LidarPoint::xyz(0.0, 0.1, 0.0),   // (0.1, 0) in the robot frame: inside the body
            LidarPoint::xyz(0.0, -50.0, 0.0), // far away
        ]);
        let mut f = ObstacleField::new(3.0, 0.05).unwrap();
        f.rebuild_from_cloud(&cloud, &filter, &Footprint::rectangle(0.99, 0.67));
        let s = f.stats();
        assert_eq!((s.input, s.kept, s.outside_height_band, s.self_returns, s.out_of_grid), (5, 1, 2, 1, 1));
        let p = f.points()[0];
        assert!((p - Point2::new(2.2, 0.0)).norm() < 1e-6, "{p:?}");
    }
}
