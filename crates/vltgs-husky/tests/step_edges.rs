//! The loop's step detector (`vltgs_dwa::StepFilter`, on in the Husky profile) on simulated
//! scans, checked against the world's truth: the edges it adds to the height band's obstacles
//! lie at ground steps (curbs, borders), and a curb the band cannot see is found. Ground truth
//! is read only to check.

use std::collections::HashSet;

use vltgs_core::{Point2, Pose2, Twist2};
use vltgs_dwa::{LidarFilter, ObstacleField, StepFilter};
use vltgs_husky::Profile;
use vltgs_sim::{ScenarioKind, Vlp16, World, WorldConfig, generate};

/// The step edges of one scan at `pose` (points the band alone does not keep), world frame.
fn step_edges(world: &World, pose: Pose2) -> Vec<Point2> {
    let dwa = Profile::husky().dwa_config();
    assert!(dwa.lidar.steps.is_on(), "the Husky profile detects steps");
    let scan = Vlp16::default().scan(world, &pose, &Twist2::ZERO, 1.0);
    let mut field = ObstacleField::new(12.0, 0.1).unwrap();
    let key = |p: &Point2| ((p.x * 1e4).round() as i64, (p.y * 1e4).round() as i64);
    field.rebuild_from_cloud(&scan.cloud, &LidarFilter { steps: StepFilter::OFF, ..dwa.lidar }, &dwa.footprint);
    let band: HashSet<(i64, i64)> = field.points().iter().map(key).collect();
    field.rebuild_from_cloud(&scan.cloud, &dwa.lidar, &dwa.footprint);
    field.points().iter().filter(|p| !band.contains(&key(p))).map(|p| pose * *p).collect()
}

/// Whether a ground step (a cell that is not geometrically traversable) lies within `r` of `p`.
fn near_step(world: &World, p: Point2, r: f64) -> bool {
    let n = (r / 0.05).ceil() as i32;
    (-n..=n).any(|i| {
        (-n..=n)
            .any(|j| !world.is_geometrically_traversable(&Point2::new(p.x + 0.05 * i as f64, p.y + 0.05 * j as f64)))
    })
}

#[test]
fn step_edges_lie_at_the_worlds_steps() {
    let mut total = 0;
    let mut at_steps = 0;
    for (kind, seed) in
        [(ScenarioKind::Curb, 5), (ScenarioKind::Crosswalk, 6), (ScenarioKind::FlowerBed, 5), (ScenarioKind::Corner, 7)]
    {
        let world = generate(kind, seed, &WorldConfig::default()).unwrap();
        let start = world.start_pose();
        let goal = world.goal();
        // the start, and 40 % of the way to the goal facing it
        let mid = start.translation() + (goal - start.translation()) * 0.4;
        let heading = (goal.y - mid.y).atan2(goal.x - mid.x);
        for pose in [start, Pose2::new(mid.x, mid.y, heading)] {
            let edges = step_edges(&world, pose);
            let hits = edges.iter().filter(|p| near_step(&world, **p, 0.3)).count();
            println!("{kind:?} seed {seed} at {pose:?}: {} edges, {hits} within 0.3 m of a step", edges.len());
            if kind == ScenarioKind::Curb && pose != start {
                // beside the curb the band cannot see from the sidewalk's top
                assert!(edges.len() >= 50, "{}", edges.len());
            }
            total += edges.len();
            at_steps += hits;
        }
    }
    let precision = at_steps as f64 / total.max(1) as f64;
    println!("{at_steps} of {total} edges at a step ({:.1} %)", 100.0 * precision);
    assert!(total >= 100, "{total}");
    assert!(precision >= 0.9, "{precision}");
}
