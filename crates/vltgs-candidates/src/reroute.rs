//! Replanning the part of a path that runs into an obstacle: the clear prefix is kept, and from
//! a point [`ClearanceConfig::reroute_backoff_m`] before the first contact a grid A* (the
//! workspace's one planner, [`vltgs_core::grid_astar`]) finds a way round to the path's last
//! clear waypoint, on a grid rasterised from the same obstacle distance the pushes use.
//!
//! Why: cutting a path at its contact (the step's fallback) keeps the robot off the obstacle but
//! loses where the path was going, and with it the ground-truth path it matched (issue 16:
//! cutting cost 6.8 coverage points on held-out frames, docs/TRAINING.md). A route that still
//! reaches the network's end point keeps the network's intent; one that would detour more than
//! [`ClearanceConfig::max_detour`] times the original is not what the network meant, and the
//! path is cut as before.

use vltgs_core::{Path2, Point2, grid_astar};

use crate::ClearanceConfig;

/// Cost of entering a cell right at the contact distance, relative to a cell at least the push
/// target away (linear in between): keeps routes in the middle of passages, as the labels'
/// clearance cost does, instead of grazing the blocked cells.
const CLEARANCE_COST: f64 = 4.0;

/// At most this many cells per side: a larger box means a path far longer than the network's.
const MAX_CELLS_PER_SIDE: usize = 600;

/// The rerouted path from the robot's origin (included), as a polyline, or `None` when no
/// route exists within the detour allowed. `points` are the pushed waypoints (origin excluded),
/// `clear` the arc length from the origin to their first contact.
pub(crate) fn reroute(
    points: &[Point2],
    clear: f64,
    distance: &impl Fn(Point2) -> f64,
    c: &ClearanceConfig,
) -> Option<Vec<Point2>> {
    let full_path = Path2::new(points.to_vec()).ok()?.with_start(Point2::origin());
    let full = full_path.points();
    let arc = vltgs_metrics::path::cumulative_lengths(&full_path);

    // The goal: the last waypoint past the contact that keeps the contact distance with a cell
    // to spare (its cell must not be blocked).
    let goal_index =
        (1..full.len()).rev().find(|&i| arc[i] > clear && distance(full[i]) >= c.contact_m + c.reroute_cell_m)?;
    let goal = full[goal_index];

    // The start: `reroute_backoff_m` before the contact, on the path; `seg` is the first
    // waypoint after it.
    let start_s = (clear - c.reroute_backoff_m).max(0.0);
    let seg = arc.partition_point(|&s| s <= start_s).clamp(1, full.len() - 1);
    let mut prefix = vltgs_metrics::truncate(&full_path, start_s).ok()?.points().to_vec();
    let start = *prefix.last()?;

    // The grid: the rest of the path, start and goal, with a margin to go round in.
    let rest = full[seg..=goal_index].iter().chain(std::iter::once(&start));
    let (mut lo, mut hi) = (start, start);
    for p in rest {
        lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    let h = c.reroute_cell_m;
    let origin = Point2::new(lo.x - c.reroute_margin_m, lo.y - c.reroute_margin_m);
    let width = ((hi.x - lo.x + 2.0 * c.reroute_margin_m) / h).ceil() as usize + 1;
    let height = ((hi.y - lo.y + 2.0 * c.reroute_margin_m) / h).ceil() as usize + 1;
    if width > MAX_CELLS_PER_SIDE || height > MAX_CELLS_PER_SIDE {
        return None;
    }
    let centre = |(ix, iy): (usize, usize)| Point2::new(origin.x + ix as f64 * h, origin.y + iy as f64 * h);
    let cell_of = |p: Point2| (((p.x - origin.x) / h).round() as usize, ((p.y - origin.y) / h).round() as usize);
    // A cell is blocked when any of it may lie within the contact distance, or when it lies
    // farther than the margin from the stretch replaced: the route goes round what blocks the
    // path, it does not look for another way (one through a gap in what the scan shows of a
    // low border, say, is often not a way a person would take).
    let block_below = c.contact_m + 0.5 * h;
    let span = (c.target_m - block_below).max(1e-9);
    let mut stretch = vec![start];
    stretch.extend_from_slice(&full[seg..=goal_index]);
    let multiplier: Vec<Option<f64>> = (0..width * height)
        .map(|i| {
            let p = centre((i % width, i / width));
            if vltgs_metrics::point_polyline_distance(&p, &stretch) > c.reroute_margin_m {
                return None;
            }
            let d = distance(p);
            if d.is_nan() || d < block_below {
                return None;
            }
            Some(1.0 + CLEARANCE_COST * ((c.target_m - d) / span).clamp(0.0, 1.0))
        })
        .collect();
    let (cells, _) = grid_astar(width, height, cell_of(start), cell_of(goal), |(x, y)| multiplier[y * width + x])?;

    let mut route: Vec<Point2> = cells.iter().map(|&cell| centre(cell)).collect();
    route[0] = start;
    *route.last_mut()? = goal;
    let route_length: f64 = route.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let planned = (arc[goal_index] - start_s).max(h);
    if route_length > c.max_detour * planned {
        return None;
    }
    // The route starts where the prefix ends.
    prefix.extend(route.into_iter().skip(1));
    Some(prefix)
}

/// `polyline` (origin included) as `n` evenly spaced waypoints, origin excluded.
pub(crate) fn resampled(polyline: Vec<Point2>, n: usize) -> Option<Path2> {
    let path = Path2::new(polyline).ok()?;
    let even = vltgs_metrics::resample(&path, n + 1).ok()?;
    Path2::new(even.points()[1..].to_vec()).ok()
}
