//! Keeping generated paths off the obstacles the LiDAR shows: each waypoint closer than
//! [`ClearanceConfig::target_m`] to an obstacle is pushed away along the distance field's
//! gradient (the push spread smoothly to its neighbours, the robot's origin fixed); a path that
//! still passes within [`ClearanceConfig::contact_m`] of one is replanned round it by grid A*
//! (see [`ClearanceConfig::max_detour`]) or, when no short way round exists, cut where it first
//! touches.
//!
//! Why: the CVAE bends its paths away from obstacles, but a small network trained on 2 cores
//! still grazes them (issue 16: 17 % of its path points lie within the Husky's half width of an
//! obstacle, against 30 % for a straight fan). The scan that fed the network says where the
//! obstacles are; using it again after the network costs ~1 ms and leaves paths in free space
//! untouched. The distance comes from the caller (e.g. `vltgs_dwa::ObstacleField::distance_at`
//! on the newest scan), so this crate stays free of LiDAR code.
//!
//! ```
//! use vltgs_candidates::{ClearanceConfig, keep_clear};
//! use vltgs_core::{Path2, Point2};
//!
//! // Straight ahead 10 m; a post 5 m ahead, 0.2 m to the left of the path.
//! let path = Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64, 0.0)).collect())?;
//! let post = Point2::new(5.0, 0.2);
//! let distance = |p: Point2| (p - post).norm();
//! let out = keep_clear(&[path], distance, &ClearanceConfig::default())?;
//! assert_eq!(out.paths.len(), 1);
//! // Every point along the refined path keeps the Husky's half width from the post.
//! assert!(out.paths[0].points().iter().all(|p| distance(*p) > 0.34));
//! assert_eq!(out.moved, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use vltgs_core::{Path2, Point2, Vector2};

use crate::CandidateError;
use crate::reroute::{reroute, resampled};

/// How far paths are kept from obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceConfig {
    /// Waypoints nearer than this to an obstacle are pushed away, metres. Default 0.7: about
    /// twice the Husky's half width (tuned on training scenes: 0.5 m cut more paths short).
    pub target_m: f64,
    /// A path point nearer than this after the pushes ends the path there, metres. Default
    /// 0.34, the Husky's half width.
    pub contact_m: f64,
    /// Push iterations. Default 80.
    pub iterations: usize,
    /// Share of the missing clearance made up per iteration, (0, 1]. Default 0.5.
    pub step: f64,
    /// How much of its neighbours' mean push a waypoint takes per iteration, [0, 1]: spreads a
    /// push along the path so that it bends instead of kinking. Default 0.5.
    pub smoothing: f64,
    /// No waypoint moves farther than this from where the network put it, metres: a path
    /// that would need more is cut instead. Default 3.0.
    pub max_shift_m: f64,
    /// Spacing of the contact probes along a path, and the step of the gradient's central
    /// differences, metres. Default 0.1.
    pub probe_m: f64,
    /// A cut path shorter than this is dropped, metres, unless every path of the set would be
    /// (then the cut paths are kept: a short path is the honest answer when the robot is boxed
    /// in). Default 1.0.
    pub min_length_m: f64,
    /// A path that still touches an obstacle after the pushes is replanned round it (grid A*
    /// from a point before the contact to its last clear waypoint) when the route is at most
    /// this many times as long as the stretch it replaces; otherwise, or with 0, it is cut.
    /// Default 1.5.
    pub max_detour: f64,
    /// Cell size of the replanning grid, metres. Default 0.1.
    pub reroute_cell_m: f64,
    /// A replanned route stays within this distance of the stretch it replaces, metres.
    /// Default 2.0.
    pub reroute_margin_m: f64,
    /// The replanned stretch starts this far along the path before its first contact, metres:
    /// room to turn. Default 1.0.
    pub reroute_backoff_m: f64,
}

impl Default for ClearanceConfig {
    fn default() -> Self {
        ClearanceConfig {
            target_m: 0.7,
            contact_m: 0.34,
            iterations: 80,
            step: 0.5,
            smoothing: 0.5,
            max_shift_m: 3.0,
            probe_m: 0.1,
            min_length_m: 1.0,
            max_detour: 1.5,
            reroute_cell_m: 0.1,
            reroute_margin_m: 2.0,
            reroute_backoff_m: 1.0,
        }
    }
}

impl ClearanceConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), CandidateError> {
        let bad = |what, expected, value: f64| Err(CandidateError::InvalidConfig { what, expected, value });
        if !(self.contact_m.is_finite() && self.contact_m >= 0.0) {
            return bad("clearance contact distance (m)", "finite and >= 0", self.contact_m);
        }
        if !(self.target_m.is_finite() && self.target_m >= self.contact_m) {
            return bad("clearance target (m)", "finite and >= the contact distance", self.target_m);
        }
        if !(self.step > 0.0 && self.step <= 1.0) {
            return bad("clearance step", "in (0, 1]", self.step);
        }
        if !(0.0..=1.0).contains(&self.smoothing) {
            return bad("clearance smoothing", "in [0, 1]", self.smoothing);
        }
        if !(self.max_shift_m.is_finite() && self.max_shift_m >= 0.0) {
            return bad("clearance max shift (m)", "finite and >= 0", self.max_shift_m);
        }
        if !(self.probe_m.is_finite() && self.probe_m > 0.0) {
            return bad("clearance probe spacing (m)", "finite and > 0", self.probe_m);
        }
        if !(self.min_length_m.is_finite() && self.min_length_m >= 0.0) {
            return bad("clearance min length (m)", "finite and >= 0", self.min_length_m);
        }
        if !(self.max_detour.is_finite() && self.max_detour >= 0.0) {
            return bad("clearance max detour", "finite and >= 0 (0: never replan)", self.max_detour);
        }
        if !(self.reroute_cell_m.is_finite() && self.reroute_cell_m >= 0.02) {
            return bad("clearance replanning cell (m)", "finite and >= 0.02", self.reroute_cell_m);
        }
        if !(self.reroute_margin_m.is_finite() && (0.0..=20.0).contains(&self.reroute_margin_m)) {
            return bad("clearance replanning corridor (m)", "in [0, 20]", self.reroute_margin_m);
        }
        if !(self.reroute_backoff_m.is_finite() && self.reroute_backoff_m >= 0.0) {
            return bad("clearance replanning backoff (m)", "finite and >= 0", self.reroute_backoff_m);
        }
        if self.iterations > 1000 {
            return bad("clearance iterations", "at most 1000", self.iterations as f64);
        }
        Ok(())
    }
}

/// What [`keep_clear`] did to a set of paths.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cleared {
    /// The paths kept, in input order, each with as many waypoints as it came with.
    pub paths: Vec<Path2>,
    /// For each kept path, its index in the input.
    pub kept: Vec<usize>,
    /// Paths whose waypoints were pushed (cut ones included).
    pub moved: usize,
    /// Paths replanned round an obstacle (see [`ClearanceConfig::max_detour`]).
    pub rerouted: usize,
    /// Paths cut short at a contact (dropped ones included).
    pub cut: usize,
    /// Paths dropped: cut shorter than [`ClearanceConfig::min_length_m`].
    pub dropped: usize,
}

/// Keeps `paths` (robot frame, origin excluded) off obstacles. `distance(p)` is the distance
/// from `p` to the nearest obstacle, metres (infinite where nothing is known: such points are
/// left alone). Paths that come nowhere near `target_m` are returned unchanged, bit for bit.
pub fn keep_clear(
    paths: &[Path2],
    distance: impl Fn(Point2) -> f64,
    config: &ClearanceConfig,
) -> Result<Cleared, CandidateError> {
    config.validate()?;
    for (index, p) in paths.iter().enumerate() {
        if p.is_empty() {
            return Err(CandidateError::EmptyPath { index });
        }
    }
    let mut out = Cleared::default();
    let mut short = Vec::new();
    for (index, path) in paths.iter().enumerate() {
        let (pushed, moved) = push_off(path.points(), &distance, config);
        out.moved += usize::from(moved);
        let mut pushed =
            Path2::new(pushed).map_err(|_| CandidateError::NonFinite { what: "cleared waypoint", value: f64::NAN })?;
        let mut clear = clear_length(pushed.points(), &distance, config);
        let mut total = pushed.with_start(Point2::origin()).length();
        if clear < total && config.max_detour > 0.0 {
            let replanned =
                reroute(pushed.points(), clear, &distance, config).and_then(|polyline| resampled(polyline, path.len()));
            if let Some(r) = replanned {
                out.rerouted += 1;
                clear = clear_length(r.points(), &distance, config);
                total = r.with_start(Point2::origin()).length();
                pushed = r;
            }
        }
        let path = if clear >= total {
            pushed
        } else {
            out.cut += 1;
            cut(&pushed, clear, path.len())
        };
        if clear < total && clear < config.min_length_m {
            short.push((index, path));
        } else {
            out.kept.push(index);
            out.paths.push(path);
        }
    }
    if out.paths.is_empty() {
        // Boxed in: keep the short paths rather than offer nothing.
        for (index, path) in short {
            out.kept.push(index);
            out.paths.push(path);
        }
    } else {
        out.dropped = short.len();
    }
    Ok(out)
}

/// The waypoints pushed away from obstacles; whether any moved.
fn push_off(points: &[Point2], distance: &impl Fn(Point2) -> f64, c: &ClearanceConfig) -> (Vec<Point2>, bool) {
    let n = points.len();
    let near = |p: Point2| distance(p) < c.target_m;
    if !points.iter().any(|&p| near(p)) {
        return (points.to_vec(), false);
    }
    // Displacements from the network's waypoints; the origin (index -1) never moves.
    let mut shift = vec![Vector2::zeros(); n];
    let mut moved = false;
    for _ in 0..c.iterations {
        let mut any = false;
        for i in 0..n {
            let p = points[i] + shift[i];
            let d = distance(p);
            if d.is_nan() || d >= c.target_m {
                continue;
            }
            let g = gradient(p, distance, c.probe_m);
            let norm = g.norm();
            if norm < 1e-9 {
                continue;
            }
            shift[i] += g * (c.step * (c.target_m - d) / norm);
            any = true;
        }
        if !any {
            break;
        }
        moved = true;
        // Spread the pushes: each waypoint moves towards its neighbours' mean shift.
        let previous = shift.clone();
        for i in 0..n {
            let before = if i == 0 { Vector2::zeros() } else { previous[i - 1] };
            let after = if i + 1 < n { previous[i + 1] } else { previous[i] };
            let mean = (before + after) * 0.5;
            if mean.norm() > previous[i].norm() {
                shift[i] = previous[i] + (mean - previous[i]) * c.smoothing;
            }
        }
        for s in &mut shift {
            let l = s.norm();
            if l > c.max_shift_m {
                *s *= c.max_shift_m / l;
            }
        }
    }
    (points.iter().zip(&shift).map(|(p, s)| p + s).collect(), moved)
}

/// Central-difference gradient of the distance; infinite or missing values count as far away.
fn gradient(p: Point2, distance: &impl Fn(Point2) -> f64, h: f64) -> Vector2 {
    let cap = |v: f64| if v.is_finite() { v } else { 1e3 };
    let dx = cap(distance(Point2::new(p.x + h, p.y))) - cap(distance(Point2::new(p.x - h, p.y)));
    let dy = cap(distance(Point2::new(p.x, p.y + h))) - cap(distance(Point2::new(p.x, p.y - h)));
    Vector2::new(dx, dy) / (2.0 * h)
}

/// Arc length from the origin to the first probe nearer than `contact_m` (the probe before
/// it), or the whole length when there is none.
fn clear_length(points: &[Point2], distance: &impl Fn(Point2) -> f64, c: &ClearanceConfig) -> f64 {
    let mut travelled = 0.0;
    let mut from = Point2::origin();
    for &to in points {
        let seg = (to - from).norm();
        let probes = (seg / c.probe_m).ceil().max(1.0) as usize;
        for k in 1..=probes {
            let s = seg * k as f64 / probes as f64;
            let q = from + (to - from) * (s / seg.max(1e-12));
            if distance(q) < c.contact_m {
                return (travelled + s - seg / probes as f64).max(0.0);
            }
        }
        travelled += seg;
        from = to;
    }
    f64::INFINITY
}

/// The first `length` metres of the path from the robot's origin, as `n` evenly spaced
/// waypoints (origin excluded).
fn cut(path: &Path2, length: f64, n: usize) -> Path2 {
    // Cannot fail: the path starts at the origin (non-empty), `length` is a finite arc length
    // below the path's and `n + 1 >= 2`.
    let prefix = vltgs_metrics::truncate(&path.with_start(Point2::origin()), length).expect("finite length");
    resampled(prefix.points().to_vec(), n).expect("a finite prefix from the origin, n + 1 >= 2 points")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(len: f64) -> Path2 {
        Path2::new((1..=16).map(|i| Point2::new(len * i as f64 / 16.0, 0.0)).collect()).unwrap()
    }

    fn points_distance(obstacles: Vec<Point2>) -> impl Fn(Point2) -> f64 {
        move |p| obstacles.iter().map(|o| (o - p).norm()).fold(f64::INFINITY, f64::min)
    }

    fn min_clearance(path: &Path2, d: &impl Fn(Point2) -> f64) -> f64 {
        let mut all = vec![Point2::origin()];
        all.extend_from_slice(path.points());
        all.windows(2)
            .flat_map(|w| (0..=20).map(move |k| w[0] + (w[1] - w[0]) * (k as f64 / 20.0)))
            .map(d)
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn paths_in_free_space_are_untouched() {
        let d = points_distance(vec![Point2::new(5.0, 3.0)]);
        let p = straight(10.0);
        let out = keep_clear(std::slice::from_ref(&p), &d, &ClearanceConfig::default()).unwrap();
        assert_eq!(out.paths, vec![p]);
        assert_eq!((out.moved, out.cut, out.dropped), (0, 0, 0));
        // No obstacle known at all: infinite distance everywhere.
        let out = keep_clear(&[straight(8.0)], |_| f64::INFINITY, &ClearanceConfig::default()).unwrap();
        assert_eq!(out.paths[0], straight(8.0));
    }

    #[test]
    fn a_post_beside_the_path_bends_it_and_keeps_its_length() {
        let d = points_distance(vec![Point2::new(5.0, 0.15)]);
        let out = keep_clear(&[straight(10.0)], &d, &ClearanceConfig::default()).unwrap();
        let p = &out.paths[0];
        assert_eq!(p.len(), 16);
        assert!(min_clearance(p, &d) > 0.34, "{}", min_clearance(p, &d));
        // It went round on the right (away from the post), and ends near where it did.
        assert!(p.points().iter().any(|q| q.y < -0.2));
        assert!((p.last().unwrap() - Point2::new(10.0, 0.0)).norm() < 0.3);
        assert_eq!((out.moved, out.cut), (1, 0));
    }

    #[test]
    fn a_wall_across_the_path_cuts_it_before_the_wall() {
        let wall: Vec<Point2> = (-60..=60).map(|k| Point2::new(6.0, k as f64 * 0.05)).collect();
        let d = points_distance(wall);
        let out = keep_clear(&[straight(10.0)], &d, &ClearanceConfig::default()).unwrap();
        assert_eq!((out.cut, out.dropped), (1, 0));
        let p = &out.paths[0];
        assert_eq!(p.len(), 16);
        let end = p.last().unwrap();
        assert!(end.x < 6.0 - 0.34 && end.x > 4.5, "{end:?}");
        assert!(min_clearance(p, &d) >= 0.34 - 1e-9);
    }

    /// A 1 m block straight ahead: pushing cannot get a centred path round it (the gradient
    /// points back along the path), replanning does, and the path still ends where it did.
    #[test]
    fn a_block_on_the_path_is_replanned_round() {
        let block: Vec<Point2> = (0..=10)
            .flat_map(|i| (0..=10).map(move |j| Point2::new(5.0 + 0.1 * i as f64, -0.5 + 0.1 * j as f64)))
            .collect();
        let d = points_distance(block);
        let out = keep_clear(&[straight(10.0)], &d, &ClearanceConfig::default()).unwrap();
        assert_eq!((out.rerouted, out.cut, out.dropped), (1, 0, 0));
        let p = &out.paths[0];
        assert_eq!(p.len(), 16);
        assert!(min_clearance(p, &d) >= 0.34, "{}", min_clearance(p, &d));
        assert!((p.last().unwrap() - Point2::new(10.0, 0.0)).norm() < 0.3, "{:?}", p.last());
        // The first metres, well before the block, are where the network put them.
        assert!((p.points()[0] - Point2::new(0.625, 0.0)).norm() < 0.1);
        // With replanning off the same path is cut before the block.
        let c = ClearanceConfig { max_detour: 0.0, ..ClearanceConfig::default() };
        let out = keep_clear(&[straight(10.0)], &d, &c).unwrap();
        assert_eq!((out.rerouted, out.cut), (0, 1));
        assert!(out.paths[0].last().unwrap().x < 5.0 - 0.34);
    }

    /// A wall across the path with a gap 2 m to the side: the route goes through the gap when
    /// the detour allowed covers it, and the path is cut when it does not.
    #[test]
    fn a_wall_with_a_gap_is_passed_through_the_gap_within_the_detour() {
        let wall: Vec<Point2> =
            (-80..=80).map(|k| Point2::new(6.0, k as f64 * 0.05)).filter(|p| !(1.6..=2.8).contains(&p.y)).collect();
        let d = points_distance(wall);
        let out = keep_clear(&[straight(10.0)], &d, &ClearanceConfig::default()).unwrap();
        assert_eq!((out.rerouted, out.cut), (1, 0));
        let p = &out.paths[0];
        assert!(min_clearance(p, &d) >= 0.34, "{}", min_clearance(p, &d));
        assert!(p.points().iter().any(|q| (q.x - 6.0).abs() < 0.4 && (1.6..=2.8).contains(&q.y)));
        let tight = ClearanceConfig { max_detour: 1.05, ..ClearanceConfig::default() };
        let out = keep_clear(&[straight(10.0)], &d, &tight).unwrap();
        assert_eq!((out.rerouted, out.cut), (0, 1));
    }

    #[test]
    fn short_cuts_are_dropped_unless_nothing_else_is_left() {
        let wall: Vec<Point2> = (-60..=60).map(|k| Point2::new(0.8, k as f64 * 0.05)).collect();
        let d = points_distance(wall);
        let left = Path2::new((1..=16).map(|i| Point2::new(0.0, 0.5 * i as f64)).collect()).unwrap();
        let out = keep_clear(&[straight(10.0), left.clone()], &d, &ClearanceConfig::default()).unwrap();
        assert_eq!((out.kept.clone(), out.dropped), (vec![1], 1));
        // Only blocked paths: they are kept, short.
        let out = keep_clear(&[straight(10.0)], &d, &ClearanceConfig::default()).unwrap();
        assert_eq!((out.paths.len(), out.dropped), (1, 0));
        assert!(out.paths[0].last().unwrap().x < 0.5);
    }

    #[test]
    fn bad_settings_and_empty_paths_are_named() {
        let c = ClearanceConfig { target_m: 0.2, ..ClearanceConfig::default() };
        let e = keep_clear(&[straight(1.0)], |_| 1.0, &c).unwrap_err().to_string();
        assert!(e.contains("clearance target"), "{e}");
        let c = ClearanceConfig { max_detour: f64::NAN, ..ClearanceConfig::default() };
        assert!(keep_clear(&[], |_| 1.0, &c).unwrap_err().to_string().contains("max detour"));
        let c = ClearanceConfig { step: 0.0, ..ClearanceConfig::default() };
        assert!(keep_clear(&[], |_| 1.0, &c).unwrap_err().to_string().contains("clearance step"));
        let e = keep_clear(&[straight(1.0), Path2::empty()], |_| 1.0, &ClearanceConfig::default()).unwrap_err();
        assert_eq!(e, CandidateError::EmptyPath { index: 1 });
    }
}
