//! Algorithm 1's candidate handling on a built-in case: two generations of a five-path fan are
//! pooled across 1 s of driving, near-duplicates dropped by Hausdorff distance, and the rest
//! ordered by the distance from their end to the goal and numbered from 0.
//!
//! Run: `cargo run -p vltgs-candidates --example shortlist`

use vltgs_candidates::{CandidateBuffer, DedupConfig, ShortlistConfig, dedup};
use vltgs_core::{Path2, Point2, Pose2};

/// A path of 16 waypoints, 10 m of arc with curvature `k` (1/m, positive bends left), in the
/// robot frame of its generation (x forward, y left), without the robot's origin.
fn arc(k: f64) -> Path2 {
    let points = (1..=16).map(|i| {
        let s = 0.625 * f64::from(i);
        if k.abs() < 1e-9 { Point2::new(s, 0.0) } else { Point2::new((k * s).sin() / k, (1.0 - (k * s).cos()) / k) }
    });
    Path2::new(points.collect()).expect("finite waypoints")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // What a CVAE might give: a fan whose sample 3 (0.01 1/m) runs within 1 m of both its
    // neighbours, the samples 1 (0.03 1/m) and 2 (straight).
    let fan = || [0.08, 0.03, 0.0, 0.01, -0.06].map(arc).to_vec();

    // Two generations 1 s apart; meanwhile the robot drove 0.8 m ahead and turned 2° left.
    let mut buffer = CandidateBuffer::default();
    buffer.push(0.0, Pose2::IDENTITY, fan())?;
    let world_from_current = Pose2::new(0.8, 0.01, 2f64.to_radians());
    buffer.push(1.0, world_from_current, fan())?;
    let pool = buffer.candidates(1.0, &world_from_current)?;
    println!("pooled {} paths in the current robot frame", pool.len());

    // Plain greedy dedup in pool order (newest first), at the default d_t = 1 m and at 0.3 m.
    let d_t = DedupConfig::default().threshold_m;
    println!(
        "dedup keeps {} at d_t = {d_t} m, {} at 0.3 m",
        dedup(&pool.paths, d_t)?.len(),
        dedup(&pool.paths, 0.3)?.len()
    );

    // The shortlist: goal order first, so of each group of near-duplicates the one ending
    // closest to the goal survives; then numbers 0, 1, ... as drawn on the overlay.
    let goal = Point2::new(25.0, 6.0); // current robot frame, metres
    let numbered = pool.shortlist(goal, &ShortlistConfig::default())?;
    println!("goal at ({}, {}) m: {} candidates", goal.x, goal.y, numbered.len());
    for c in &numbered {
        let source = pool.sources[c.input_index];
        let end = c.path.last().expect("pooled paths are not empty");
        println!(
            "  {}: ends at ({:5.2}, {:5.2}) m, {:5.2} m from the goal; generation {} (CVAE sample {}), {} waypoints",
            c.id,
            end.x,
            end.y,
            c.goal_distance,
            source.generation,
            source.index,
            c.path.len()
        );
    }
    Ok(())
}
