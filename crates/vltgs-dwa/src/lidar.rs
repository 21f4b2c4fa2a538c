//! LiDAR scans into the obstacle field: the sensor frame moved into the robot frame, ground
//! returns and overhangs dropped by height, the robot's own body dropped by its footprint.
//! Kept apart from `field.rs` so that the field does not depend on the footprint queries
//! (which depend on the field).

use vltgs_core::{Point2, PointCloud, Pose2};

use crate::footprint::Shape;
use crate::{FieldStats, Footprint, LidarFilter, ObstacleField};

impl ObstacleField {
    /// Rebuilds from a LiDAR scan in the sensor frame: points are levelled with
    /// `filter.mount_roll_pitch` and moved into the robot frame with `filter.robot_from_lidar`
    /// (the sensor `filter.lidar_height` metres above the ground), those outside `[min_height, max_height]` above the ground are dropped (ground
    /// returns, overhangs), and so are self-returns inside `footprint` at the current pose when
    /// `filter.drop_self_returns` is set.
    pub fn rebuild_from_cloud(&mut self, cloud: &PointCloud, filter: &LidarFilter, footprint: &Footprint) {
        let shape = Shape::new(footprint, 0.0);
        let m: Pose2 = filter.robot_from_lidar;
        let (s, c) = m.theta.sin_cos();
        let [roll, pitch] = filter.mount_roll_pitch;
        let level = roll != 0.0 || pitch != 0.0;
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        self.rebuild_staged(|staged| {
            let mut stats = FieldStats { input: cloud.len(), ..FieldStats::default() };
            for p in cloud.points() {
                let (mut x, mut y, mut z) = (p.x as f64, p.y as f64, p.z as f64);
                if level {
                    // Rx(roll), then Ry(pitch): the sensor frame into the level frame.
                    let (y1, z1) = (cr * y - sr * z, sr * y + cr * z);
                    (x, y, z) = (cp * x + sp * z1, y1, -sp * x + cp * z1);
                }
                let z = z + filter.lidar_height;
                if !(z >= filter.min_height && z <= filter.max_height) {
                    stats.outside_height_band += 1;
                    continue;
                }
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
            mount_roll_pitch: [0.0, 0.0],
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

    #[test]
    fn a_pitched_mount_is_levelled_before_the_height_band() {
        // Sensor 0.7 m up, pitched 5° down (positive pitch about y tilts the front down).
        let pitch = 5f64.to_radians();
        let filter = LidarFilter {
            robot_from_lidar: Pose2::IDENTITY,
            lidar_height: 0.7,
            min_height: 0.15,
            max_height: 1.2,
            drop_self_returns: false,
            mount_roll_pitch: [0.0, pitch],
        };
        // A ground return 8 m ahead and a post's return 6 m ahead 0.5 m up, both expressed in
        // the tilted sensor frame (the inverse rotation Ry(-pitch) of the level vectors).
        let to_sensor = |x: f64, z: f64| {
            let (s, c) = pitch.sin_cos();
            LidarPoint::xyz((c * x - s * z) as f32, 0.0, (s * x + c * z) as f32)
        };
        let cloud = PointCloud::new(vec![to_sensor(8.0, -0.7), to_sensor(6.0, -0.2)]);
        let mut f = ObstacleField::new(10.0, 0.05).unwrap();
        f.rebuild_from_cloud(&cloud, &filter, &Footprint::rectangle(0.99, 0.67));
        assert_eq!((f.stats().kept, f.stats().outside_height_band), (1, 1));
        assert!((f.points()[0] - Point2::new(6.0, 0.0)).norm() < 1e-5, "{:?}", f.points()[0]);
        // Left unlevelled, the ground return 8 m ahead reads as 0.70 m up: a false obstacle.
        f.rebuild_from_cloud(
            &cloud,
            &LidarFilter { mount_roll_pitch: [0.0, 0.0], ..filter },
            &Footprint::rectangle(0.99, 0.67),
        );
        assert_eq!(f.stats().kept, 2);
    }
}
