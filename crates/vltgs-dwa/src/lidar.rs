//! LiDAR scans into the obstacle field: the sensor frame moved into the robot frame, ground
//! returns and overhangs dropped by height, the robot's own body dropped by its footprint.
//! Kept apart from `field.rs` so that the field does not depend on the footprint queries
//! (which depend on the field).

use vltgs_core::{Point2, PointCloud, Pose2};

use crate::footprint::Shape;
use crate::step::{Sample, SampleKind, mark_steps};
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
        let (mut samples, mut is_obstacle) = self.take_lidar_scratch();
        samples.clear();
        // Step detection needs every return's ring; a cloud without them gets the band only.
        let steps = filter.steps.is_on() && cloud.points().iter().all(|p| p.ring.is_some());
        self.rebuild_staged(|staged| {
            let mut stats = FieldStats { input: cloud.len(), ..FieldStats::default() };
            for p in cloud.points() {
                let (sx, sy, sz) = (p.x as f64, p.y as f64, p.z as f64);
                let (mut x, mut y, mut z) = (sx, sy, sz);
                if level {
                    // Rx(roll), then Ry(pitch): the sensor frame into the level frame.
                    let (y1, z1) = (cr * y - sr * z, sr * y + cr * z);
                    (x, y, z) = (cp * x + sp * z1, y1, -sp * x + cp * z1);
                }
                let z = z + filter.lidar_height;
                let q = Point2::new(c * x - s * y + m.x, s * x + c * y + m.y);
                let in_band = z >= filter.min_height && z <= filter.max_height;
                // With steps on, a return in the band low enough to be raised ground (a
                // sidewalk seen from the road) waits for the step test.
                let low = steps && in_band && z <= filter.steps.max_rise;
                if steps && (low || z < filter.min_height) && q.x.is_finite() && q.y.is_finite() && z.is_finite() {
                    let range_xy = sx.hypot(sy);
                    samples.push(Sample {
                        x: q.x,
                        y: q.y,
                        z,
                        range_xy,
                        azimuth: sy.atan2(sx),
                        elevation: sz.atan2(range_xy),
                        ring: p.ring.unwrap_or(0),
                        kind: if low { SampleKind::Low } else { SampleKind::Ground },
                    });
                }
                if !in_band || low {
                    continue;
                }
                if filter.drop_self_returns && shape.contains_local(q.x, q.y) {
                    stats.self_returns += 1;
                    continue;
                }
                staged.push(q);
            }
            if steps {
                let marked = mark_steps(&samples, &filter.steps, &mut is_obstacle);
                for (sample, _) in samples.iter().zip(&is_obstacle).filter(|(_, o)| **o) {
                    if filter.drop_self_returns && shape.contains_local(sample.x, sample.y) {
                        // A low return under the body is the body; a ground one is ground.
                        stats.self_returns += usize::from(sample.kind == SampleKind::Low);
                        continue;
                    }
                    staged.push(Point2::new(sample.x, sample.y));
                }
                stats.step_edges = marked.steps;
                stats.raised_ground = marked.raised;
            }
            stats.outside_height_band = cloud.len() - staged.len() - stats.self_returns;
            stats
        });
        self.put_lidar_scratch(samples, is_obstacle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StepFilter;
    use vltgs_core::LidarPoint;

    /// A VLP-16 0.7 m up over the ground `height(x, y)` (relative to the ground under the
    /// robot), 0.2° firings, rays marched in 1 cm steps; returns within 15 m, with rings.
    fn ring_scan(height: impl Fn(f64, f64) -> f64) -> PointCloud {
        let mut points = Vec::new();
        for ring in 0..16u16 {
            let elevation = (-15.0 + 2.0 * ring as f64).to_radians();
            if elevation >= 0.0 {
                continue;
            }
            for col in 0..1800 {
                let azimuth = (col as f64 * 0.2).to_radians();
                let (dir_xy, dir_z) = (elevation.cos(), elevation.sin());
                let mut t = 0.5;
                while t < 15.0 / dir_xy {
                    let (x, y) = (t * dir_xy * azimuth.cos(), t * dir_xy * azimuth.sin());
                    let z = 0.7 + t * dir_z;
                    if z <= height(x, y) {
                        let mut p = LidarPoint::xyz(x as f32, y as f32, (z - 0.7) as f32);
                        p.ring = Some(ring);
                        points.push(p);
                        break;
                    }
                    t += 0.01;
                }
            }
        }
        PointCloud::new(points)
    }

    fn step_filter() -> LidarFilter {
        LidarFilter {
            robot_from_lidar: Pose2::IDENTITY,
            lidar_height: 0.7,
            min_height: 0.15,
            max_height: 1.2,
            drop_self_returns: true,
            mount_roll_pitch: [0.0, 0.0],
            steps: StepFilter::default(),
        }
    }

    fn rebuilt(cloud: &PointCloud, filter: &LidarFilter) -> ObstacleField {
        let mut f = ObstacleField::new(12.0, 0.1).unwrap();
        f.rebuild_from_cloud(cloud, filter, &Footprint::rectangle(0.99, 0.67));
        f
    }

    #[test]
    fn flat_ground_and_a_ramp_hold_no_step() {
        let flat = rebuilt(&ring_scan(|_, _| 0.0), &step_filter());
        assert_eq!((flat.stats().kept, flat.stats().step_edges), (0, 0));
        // 1:8 up from 3 m ahead, the steepest wheelchair ramp
        let ramp = rebuilt(&ring_scan(|x, _| ((x - 3.0) / 8.0).clamp(0.0, 0.14)), &step_filter());
        assert_eq!(ramp.stats().step_edges, 0, "{:?}", ramp.stats());
    }

    #[test]
    fn a_drop_ahead_is_kept_at_its_upper_edge() {
        // The sidewalk ends 3.55 m ahead; the road lies 0.15 m below it. One scan sees the edge
        // where a ring crosses it: the -11° ring (3.6 m out) 0.6 m to either side of straight
        // ahead, the rings beyond farther out.
        let cloud = ring_scan(|x, _| if x > 3.55 { -0.15 } else { 0.0 });
        let band_only = rebuilt(&cloud, &LidarFilter { steps: StepFilter::OFF, ..step_filter() });
        assert_eq!(band_only.stats().kept, 0, "the band alone sees nothing");
        let f = rebuilt(&cloud, &step_filter());
        let s = f.stats();
        assert!(s.step_edges >= 4, "{s:?}");
        assert_eq!(s.kept, s.step_edges);
        // Every edge is on the sidewalk side, at or before the drop, and the drop straight
        // ahead is found within a metre of it.
        for p in f.points() {
            assert!((3.3..=3.56).contains(&p.x), "{p:?} not at the edge");
        }
        assert!(f.points().iter().any(|p| p.y.abs() < 0.7), "{:?}", f.points());
    }

    #[test]
    fn a_curb_lower_than_the_band_is_kept_and_a_shuffled_cloud_gives_the_same() {
        // A 0.12 m curb 1.5 m to the left (under the band's 0.15 m floor), as from the road.
        let cloud = ring_scan(|_, y| if y > 1.5 { 0.12 } else { 0.0 });
        let f = rebuilt(&cloud, &step_filter());
        assert!(f.stats().step_edges > 50, "{:?}", f.stats());
        for p in f.points() {
            assert!(p.y >= 1.49, "{p:?} on the road");
        }
        // Neither the order of the returns nor the driver's ring numbers matter.
        let mut shuffled: Vec<LidarPoint> = cloud.points().to_vec();
        shuffled.reverse();
        for p in &mut shuffled {
            p.ring = p.ring.map(|r| (r * 7) % 16);
        }
        let g = rebuilt(&PointCloud::new(shuffled), &step_filter());
        assert_eq!(g.stats().step_edges, f.stats().step_edges);
        // Without ring numbers the detector does not run.
        let no_rings: Vec<LidarPoint> = cloud.points().iter().map(|p| LidarPoint { ring: None, ..*p }).collect();
        assert_eq!(rebuilt(&PointCloud::new(no_rings), &step_filter()).stats().step_edges, 0);
    }

    #[test]
    fn a_sidewalk_above_the_band_floor_is_ground_but_its_edge_and_a_post_are_not() {
        // From the road: a 0.18 m sidewalk 1.5 m to the left (inside the 0.15-1.2 m band), and
        // a 0.2 m post 4 m ahead standing 1 m tall.
        let post = |x: f64, y: f64| (x - 4.0).hypot(y) < 0.1;
        let cloud = ring_scan(|x, y| {
            if post(x, y) {
                1.0
            } else if y > 1.5 {
                0.18
            } else {
                0.0
            }
        });
        let band_only = rebuilt(
            &cloud,
            &LidarFilter { steps: StepFilter { max_rise: 0.0, ..StepFilter::default() }, ..step_filter() },
        );
        let f = rebuilt(&cloud, &step_filter());
        let (b, s) = (band_only.stats(), f.stats());
        assert!(b.kept > 2000, "the band walls the sidewalk off: {b:?}");
        assert!(s.raised_ground > 1500, "{s:?}");
        // Within the detector's 10 m only the post and the curb's edge are left.
        let near = |p: &&Point2| p.coords.norm() < 9.0;
        // What is left: the post, and the curb's top edge (a ring's first return past it).
        let on_post = |p: &Point2| (p.x - 4.0).hypot(p.y) < 0.15;
        assert_eq!(
            f.points().iter().filter(|p| on_post(p)).count(),
            band_only.points().iter().filter(|p| on_post(p)).count(),
            "the post stays whole"
        );
        assert!(f.points().iter().filter(|p| on_post(p)).count() > 10);
        for p in f.points().iter().filter(near).filter(|p| !on_post(p)) {
            assert!((1.49..=3.2).contains(&p.y), "{p:?} is neither the post nor the curb's edge");
        }
        assert!(f.points().iter().filter(|p| p.y < 2.0).count() > 50, "the edge is kept");
        // Stood on the sidewalk (the road 0.18 m below), the same edge is kept from its top.
        let from_top = rebuilt(&ring_scan(|_, y| if y > 1.5 { 0.0 } else { -0.18 }), &step_filter());
        assert!(from_top.stats().step_edges > 50 && from_top.points().iter().all(|p| p.y >= 1.49));
    }

    #[test]
    fn the_upper_half_of_a_ramp_is_ground_and_a_low_wall_is_not() {
        // A 1:12 ramp rising 0.18 m from 3 m ahead, then level; and a 0.25 m wall across
        // the way 2 m to the right.
        let wall = |x: f64, y: f64| (y + 2.0).abs() < 0.1 && x > 2.0 && x < 8.0;
        let cloud = ring_scan(|x, y| if wall(x, y) { 0.25 } else { ((x - 3.0) / 12.0).clamp(0.0, 0.18) });
        let f = rebuilt(&cloud, &step_filter());
        let s = f.stats();
        assert!(s.raised_ground > 100, "{s:?}");
        // (Behind the wall the rings below are in its shadow: no way to tell, kept.)
        let off_wall: Vec<&Point2> = f.points().iter().filter(|p| p.coords.norm() < 9.0 && p.y > -1.8).collect();
        assert!(off_wall.is_empty(), "the ramp is walkable: {:?}", &off_wall[..off_wall.len().min(5)]);
        assert!(f.points().iter().filter(|p| (p.y + 2.0).abs() <= 0.2).count() > 20, "the wall is kept");
    }

    #[test]
    fn the_step_filter_is_range_checked() {
        for bad in [
            StepFilter { min_step: -0.1, ..StepFilter::default() },
            StepFilter { max_slope: 0.0, ..StepFilter::default() },
            StepFilter { max_gap: f64::NAN, ..StepFilter::default() },
            StepFilter { max_range: 1e3, ..StepFilter::default() },
            StepFilter { max_rise: 1.5, ..StepFilter::default() },
        ] {
            let mut config = crate::DwaConfig::husky();
            config.lidar.steps = bad;
            let e = config.validate().unwrap_err().to_string();
            assert!(e.contains("lidar.steps."), "{e}");
        }
    }

    #[test]
    fn cloud_filter_drops_ground_overhangs_self_returns_and_far_points() {
        let filter = LidarFilter {
            robot_from_lidar: Pose2::new(0.2, 0.0, std::f64::consts::FRAC_PI_2),
            lidar_height: 0.5,
            min_height: 0.15,
            max_height: 1.2,
            drop_self_returns: true,
            mount_roll_pitch: [0.0, 0.0],
            steps: StepFilter::OFF,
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
            steps: StepFilter::OFF,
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
