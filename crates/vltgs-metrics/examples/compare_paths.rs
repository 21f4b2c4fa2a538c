//! Fréchet and Hausdorff distances between two candidates and a human path, on a built-in case,
//! then the scoring of vltgs (traversability and Fréchet over the same arc length) on a small
//! sidewalk map, and the ground-truth oracle's pick.
//!
//! Run: `cargo run -p vltgs-metrics --example compare_paths`

use vltgs_core::{ClassTable, GridMap, Path2, Point2, Pose2, SemanticClass};
use vltgs_metrics::{
    HausdorffKind, directed_hausdorff_segment, discrete_frechet, frechet, hausdorff, oracle_pick, score_path, truncate,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Robot frame (x forward, y left, metres), waypoints without the robot's origin. The person
    // walked straight along the sidewalk; candidate 0 follows it with a wobble, candidate 1 cuts
    // the corner across the lawn to the left.
    let human = Path2::from_xy(&(1..=20).map(|i| (i as f64, 0.0)).collect::<Vec<_>>())?;
    let along = Path2::from_xy(&[(2.0, 0.2), (4.0, -0.2), (6.0, 0.3), (8.0, 0.0)])?;
    let across = Path2::from_xy(&[(2.0, 0.8), (4.0, 2.0), (6.0, 3.5), (8.0, 5.0)])?;

    // Distances are between whole paths, so compare what the robot would drive: each path
    // from the robot's origin, the human one cut to the candidate's length (`score_path` below
    // does the same).
    let origin = Point2::origin();
    for (id, c) in [(0, &along), (1, &across)] {
        let driven = c.with_start(origin);
        let reference = truncate(&human.with_start(origin), driven.length())?;
        println!(
            "candidate {id}: Fréchet {:.3} m (discrete {:.3}), Hausdorff {:.3} m segment / {:.3} m vertex, \
             farthest from the human path {:.3} m",
            frechet(&driven, &reference)?,
            discrete_frechet(&driven, &reference)?,
            hausdorff(&driven, &reference, HausdorffKind::Segment)?,
            hausdorff(&driven, &reference, HausdorffKind::Vertex)?,
            directed_hausdorff_segment(&driven, &reference)?,
        );
    }

    // A 30 m x 12 m semantic map at 0.1 m: a 2 m sidewalk along the x axis, grass elsewhere.
    // The grid's lower-left corner sits 6 m to the robot's right.
    let mut map =
        GridMap::filled(0.1, Pose2::new(0.0, -6.0, 0.0), 300, 120, SemanticClass::Grass.id(), ClassTable::semantic())?;
    for ix in 0..300 {
        for iy in 50..70 {
            map.set(ix, iy, SemanticClass::Sidewalk.id());
        }
    }
    let candidates = [along, across];
    for (id, c) in candidates.iter().enumerate() {
        let s = score_path(c, &human, &map)?;
        println!(
            "candidate {id} against the human path over {:.2} m: traversability {:.2}, Fréchet {:.3} m",
            s.compared_length_m, s.traversability, s.frechet_m
        );
    }
    match oracle_pick(&candidates, &human, &map)? {
        Some(best) => println!("the ground-truth oracle picks candidate {best}"),
        None => println!("no candidate to pick"),
    }
    Ok(())
}
