//! A tour of the shared vocabulary on a built-in case: a candidate path is moved into the
//! robot's frame after 2 s of driving, projected into the preset D435i camera and read back
//! off the image, and a GPS goal is put in the robot frame.
//!
//! Run: `cargo run -p vltgs-core --example core_tour`

use std::f64::consts::FRAC_PI_2;

use nalgebra::Point3;
use vltgs_core::{CameraModel, CandidateId, CoreError, EnuPoint, GeoFix, LocalTangentPlane, Path2, Pose2, Twist2};

fn main() -> Result<(), CoreError> {
    // A candidate as the generator gives it: robot frame of its moment (x forward, y left,
    // metres), waypoints without the robot's origin.
    let path = Path2::from_xy(&[(2.0, 0.0), (4.0, 0.5), (6.0, 1.5), (8.0, 3.0)])?;
    println!("candidate {}: {} waypoints, {:.2} m", CandidateId::new(0), path.len(), path.length());

    // The robot then drives 2 s at 0.5 m/s turning left at 0.2 rad/s. The exact arc gives
    // `past_from_current`; its inverse re-expresses the old path where the robot is now.
    let past_from_current = Twist2::new(0.5, 0.2).integrate(2.0);
    let current_from_past = past_from_current.inverse();
    let moved = current_from_past.transform_path(&path);
    println!(
        "after 2 s the robot is at ({:.3}, {:.3}) heading {:.1}° in the old frame",
        past_from_current.x,
        past_from_current.y,
        past_from_current.theta.to_degrees()
    );

    // Project the moved waypoints (on the ground, z = 0) into the camera, then intersect each
    // pixel's ray with the ground again: the round trip must land on the waypoint.
    let camera = CameraModel::d435i_on_husky();
    let size = camera.intrinsics();
    println!("camera: {}x{} px, {:.1}° horizontal field of view", size.width, size.height, size.hfov().to_degrees());
    for (i, p) in moved.points().iter().enumerate() {
        let ground = Point3::new(p.x, p.y, 0.0);
        match camera.project(&ground) {
            Some(uv) if camera.contains(&uv) => {
                // The pixel came from a ground point in front of the lens: its ray meets the ground.
                let back = camera.unproject_to_ground(&uv, 0.0).expect("a ground pixel has a ground ray");
                println!(
                    "  waypoint {i} ({:6.3}, {:6.3}) m -> pixel ({:7.1}, {:6.1}), back by {:.1e} m",
                    p.x,
                    p.y,
                    uv.x,
                    uv.y,
                    (back - ground).norm()
                );
            }
            Some(uv) => println!(
                "  waypoint {i} ({:6.3}, {:6.3}) m -> pixel ({:.1}, {:.1}), off the image",
                p.x, p.y, uv.x, uv.y
            ),
            None => println!("  waypoint {i} ({:6.3}, {:6.3}) m is behind the camera", p.x, p.y),
        }
    }

    // A goal given as a GPS fix. The plane's x is east and y north; the robot stands at its
    // origin facing north, so the goal 50 m north and 20 m east is ahead and to the right.
    let plane = LocalTangentPlane::new(GeoFix::new(40.4432, -79.9428, 280.0)?);
    let goal = plane.to_fix(&EnuPoint { east: 20.0, north: 50.0 });
    println!("GPS goal: latitude {:.6}°, longitude {:.6}°", goal.latitude_deg, goal.longitude_deg);
    let enu_from_robot = Pose2::new(0.0, 0.0, FRAC_PI_2);
    let in_robot = plane.to_robot(&goal, &enu_from_robot);
    println!("  in the robot frame: ({:.3}, {:.3}) m (x forward, y left)", in_robot.x, in_robot.y);
    Ok(())
}
