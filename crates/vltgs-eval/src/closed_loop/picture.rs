//! A top-down picture of one route with every method's trace.

use image::RgbImage;
use vltgs_core::Point2;
use vltgs_sim::{MapLayer, render_map_layers};
use vltgs_sim::{MapSpec, World};

use super::DriveRun;
use crate::EvalError;

/// Trace colours, in the order the runs are given (then repeated).
const COLOURS: [[u8; 3]; 6] =
    [[240, 140, 20], [30, 120, 255], [0, 200, 90], [230, 40, 200], [250, 230, 40], [20, 220, 230]];

/// The most cells along the picture's longer side.
const MAX_CELLS: f64 = 700.0;

/// The route of `world` from above, in its start frame (the robot's start at the white
/// triangle, its heading up the image): the semantic ground-truth map, the human-like reference
/// route (grey, ground truth, for the reader), the goal (red), and each run's trace in its own
/// colour, labelled with its method.
///
/// # Errors
/// The world's route or map cannot be made.
pub fn route_picture(world: &World, runs: &[&DriveRun]) -> Result<RgbImage, EvalError> {
    let world_from_start = world.start_pose();
    let start_from_world = world_from_start.inverse();
    let to_start = |p: &Point2| start_from_world.transform_point(p);
    let reference: Vec<Point2> =
        world.reference_path_world(&world_from_start.translation())?.iter().map(to_start).collect();
    let traces: Vec<Vec<Point2>> = runs.iter().map(|r| r.trace.iter().map(to_start).collect()).collect();
    let goal = to_start(&world.goal());
    let (mut lo, mut hi) = (Point2::new(-3.0, -3.0), Point2::new(3.0, 3.0));
    for p in reference.iter().chain(traces.iter().flatten()).chain(std::iter::once(&goal)) {
        lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    let margin = 4.0;
    let extent = (hi.x - lo.x).max(hi.y - lo.y) + 2.0 * margin;
    let resolution = (extent / MAX_CELLS).max(0.1);
    let spec =
        MapSpec { resolution, x_min: lo.x - margin, x_max: hi.x + margin, y_min: lo.y - margin, y_max: hi.y + margin };
    let map = world.semantic_map(&world_from_start, &spec)?;
    let mut layers = vec![MapLayer::new(reference, [200, 200, 200], 3.0, "reference route (ground truth)")];
    for (k, (run, trace)) in runs.iter().zip(traces).enumerate() {
        layers.push(MapLayer::new(trace, COLOURS[k % COLOURS.len()], 2.0, run.method.clone()));
    }
    let scale = if extent / resolution < 400.0 { 2 } else { 1 };
    Ok(render_map_layers(&map, &layers, Some(goal), scale))
}
