//! Projection of ground paths into the image, with near-plane and image clipping.

use nalgebra::{Point2, Point3};
use vltgs_core::Path2;

use crate::error::{finite, positive};
use crate::{CameraModel, OverlayError};

/// How a ground path (robot frame, metres) becomes 3-D points before projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundProjection {
    /// Height of the ground plane in the robot frame, metres (0 for a frame on the ground).
    pub ground_z: f64,
    /// Start the drawn line at the robot's origin `(0, 0)`; waypoints exclude it by convention.
    pub include_origin: bool,
    /// Longest 3-D step between projected samples, metres: segments are subdivided so that the
    /// curved image of a straight segment under lens distortion is followed (only when the
    /// camera has distortion).
    pub max_step: f64,
    /// How far outside the image lines are kept, pixels, so that thick strokes end at the border
    /// without a visible cap.
    pub margin: f64,
    /// Where along its visible part a path's number goes.
    pub label_at: LabelAt,
}

/// Where a path's number is anchored ([`ProjectedPath::label_anchor`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LabelAt {
    /// The last point of the path on the image: its end when visible, else where it leaves the
    /// image (the paper's figures).
    #[default]
    End,
    /// Halfway along the visible part of the path, in pixels: numbers sit on the lines, away
    /// from where paths fan out and end side by side.
    Middle,
}

impl Default for GroundProjection {
    fn default() -> Self {
        Self { ground_z: 0.0, include_origin: true, max_step: 0.25, margin: 16.0, label_at: LabelAt::End }
    }
}

impl GroundProjection {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), OverlayError> {
        finite("ground_z", self.ground_z)?;
        positive("max_step", self.max_step)?;
        finite("margin", self.margin)?;
        if self.margin < 0.0 {
            return Err(OverlayError::BadParameter { what: "margin", expected: ">= 0", value: self.margin });
        }
        Ok(())
    }
}

/// A ground path as it appears in the image: pixel polylines (OpenCV pixel convention) clipped to
/// the image plus [`GroundProjection::margin`], and where its label belongs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProjectedPath {
    /// Visible pieces, in path order. A path that leaves and re-enters the view has several.
    pub runs: Vec<Vec<Point2<f64>>>,
    /// The last point of the path that lies on the image itself, pixels: the path's end when it is
    /// visible, else where the path leaves the image. `None` when nothing is visible.
    pub label_anchor: Option<Point2<f64>>,
}

impl ProjectedPath {
    /// True when no part of the path is visible.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }
}

/// An axis-aligned box `[x0, x1] x [y0, y1]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

/// Liang-Barsky: the part of segment `a -> b` inside `r` as parameters `(t0, t1)`.
fn clip_segment_rect(a: Point2<f64>, b: Point2<f64>, r: &Rect) -> Option<(f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [(-dx, a.x - r.x0), (dx, r.x1 - a.x), (-dy, a.y - r.y0), (dy, r.y1 - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((t0, t1))
}

/// Splits a polyline into runs using a per-segment clipper returning the kept parameter range.
/// Consecutive kept pieces join into one run when the clip left their shared vertex in place.
fn clip_polyline<P: Copy>(
    points: &[P],
    lerp: impl Fn(P, P, f64) -> P,
    mut clip: impl FnMut(P, P) -> Option<(f64, f64)>,
) -> Vec<Vec<P>> {
    let mut runs: Vec<Vec<P>> = Vec::new();
    let mut open = false;
    if points.len() == 1 {
        if clip(points[0], points[0]).is_some() {
            runs.push(vec![points[0]]);
        }
        return runs;
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        match clip(a, b) {
            Some((t0, t1)) => {
                if !(open && t0 == 0.0) {
                    runs.push(vec![if t0 == 0.0 { a } else { lerp(a, b, t0) }]);
                }
                let run = runs.last_mut().expect("a run was just pushed or is open");
                run.push(if t1 == 1.0 { b } else { lerp(a, b, t1) });
                open = t1 == 1.0;
            }
            None => open = false,
        }
    }
    runs
}

fn lerp2(a: Point2<f64>, b: Point2<f64>, t: f64) -> Point2<f64> {
    a + (b - a) * t
}

fn lerp3(a: Point3<f64>, b: Point3<f64>, t: f64) -> Point3<f64> {
    a + (b - a) * t
}

/// Clips a pixel polyline to a rectangle.
pub(crate) fn clip_to_rect(points: &[Point2<f64>], r: &Rect) -> Vec<Vec<Point2<f64>>> {
    clip_polyline(points, lerp2, |a, b| clip_segment_rect(a, b, r))
}

/// The image rectangle in pixel coordinates grown by `margin` pixels on every side.
pub(crate) fn image_rect(cam: &CameraModel, margin: f64) -> Rect {
    let i = cam.intrinsics();
    Rect {
        x0: -0.5 - margin,
        y0: -0.5 - margin,
        x1: f64::from(i.width) - 0.5 + margin,
        y1: f64::from(i.height) - 0.5 + margin,
    }
}

/// The box of normalised undistorted coordinates that covers the image grown by `margin`
/// pixels, kept inside the distortion's valid radius.
fn normalized_rect(cam: &CameraModel, margin: f64) -> Rect {
    let r = image_rect(cam, margin);
    let mut n = Rect { x0: f64::INFINITY, y0: f64::INFINITY, x1: f64::NEG_INFINITY, y1: f64::NEG_INFINITY };
    let steps = if cam.distortion().is_none() { 1 } else { 16 };
    for k in 0..=steps {
        let s = k as f64 / steps as f64;
        let (u, v) = (r.x0 + (r.x1 - r.x0) * s, r.y0 + (r.y1 - r.y0) * s);
        for uv in [(u, r.y0), (u, r.y1), (r.x0, v), (r.x1, v)] {
            let Some((x, y)) = cam.pixel_to_normalized(&Point2::new(uv.0, uv.1)) else { continue };
            n.x0 = n.x0.min(x);
            n.x1 = n.x1.max(x);
            n.y0 = n.y0.min(y);
            n.y1 = n.y1.max(y);
        }
    }
    // Stay where the distortion polynomial is monotonic (the box's corners inside the radius).
    let limit = cam.valid_radius() * std::f64::consts::FRAC_1_SQRT_2 * 0.999;
    if !(n.x0 <= n.x1 && n.y0 <= n.y1) {
        // No border pixel could be undistorted: fall back on the model's valid square.
        return Rect { x0: -limit, y0: -limit, x1: limit, y1: limit };
    }
    Rect { x0: n.x0.max(-limit), y0: n.y0.max(-limit), x1: n.x1.min(limit), y1: n.y1.min(limit) }
}

/// Projects a polyline given in the robot frame (metres) into pixel runs clipped to the
/// image grown by `margin` pixels. Segments crossing the near plane are cut at it, not
/// dropped; points behind the camera never reach the image.
pub(crate) fn project_polyline(
    camera: &CameraModel,
    robot_points: &[Point3<f64>],
    max_step: f64,
    margin: f64,
) -> Vec<Vec<Point2<f64>>> {
    if !(max_step > 0.0) || !margin.is_finite() {
        return Vec::new();
    }
    // Densify in 3-D, in the camera frame; without distortion straight lines stay straight.
    let dense = !camera.distortion().is_none();
    let mut pts: Vec<Point3<f64>> = Vec::with_capacity(robot_points.len() * 4);
    for (i, p) in robot_points.iter().enumerate() {
        let c = camera.camera_from_robot() * p;
        if dense && i > 0 {
            let prev = *pts.last().expect("pushed on the previous iteration");
            let n = ((c - prev).norm() / max_step).ceil().min(10_000.0) as usize;
            for k in 1..n {
                pts.push(lerp3(prev, c, k as f64 / n as f64));
            }
        }
        pts.push(c);
    }
    let near = camera.near();
    let near_runs = clip_polyline(&pts, lerp3, |a, b| clip_near(a, b, near));
    let nrect = normalized_rect(camera, margin);
    let prect = image_rect(camera, margin);
    let mut out = Vec::new();
    for run in near_runs {
        let normalized: Vec<Point2<f64>> = run.iter().map(|p| Point2::new(p.x / p.z, p.y / p.z)).collect();
        for nrun in clip_to_rect(&normalized, &nrect) {
            let pixels: Vec<Point2<f64>> = nrun.iter().filter_map(|n| camera.normalized_to_pixel(n.x, n.y)).collect();
            out.extend(clip_to_rect(&pixels, &prect).into_iter().filter(|r| !r.is_empty()));
        }
    }
    out
}

/// Projects a ground path (robot frame, metres) into the image; see [`GroundProjection`].
pub(crate) fn project_ground_path(
    cam: &CameraModel,
    path: &Path2,
    opts: &GroundProjection,
) -> Result<ProjectedPath, OverlayError> {
    opts.validate()?;
    let mut pts: Vec<Point3<f64>> = Vec::with_capacity(path.len() + 1);
    if opts.include_origin {
        pts.push(Point3::new(0.0, 0.0, opts.ground_z));
    }
    pts.extend(path.points().iter().map(|p| Point3::new(p.x, p.y, opts.ground_z)));
    let runs = project_polyline(cam, &pts, opts.max_step, opts.margin);
    let exact = image_rect(cam, 0.0);
    let label_anchor = match opts.label_at {
        LabelAt::End => {
            runs.iter().rev().find_map(|run| clip_to_rect(run, &exact).last().and_then(|r| r.last().copied()))
        }
        LabelAt::Middle => {
            let inside: Vec<Vec<Point2<f64>>> = runs.iter().flat_map(|run| clip_to_rect(run, &exact)).collect();
            halfway(&inside)
        }
    };
    Ok(ProjectedPath { runs, label_anchor })
}

/// The point halfway along `runs` (their pixel lengths added up), or the first point of a
/// run when they have no length; `None` when there is no point.
fn halfway(runs: &[Vec<Point2<f64>>]) -> Option<Point2<f64>> {
    let total: f64 = runs.iter().flat_map(|r| r.windows(2)).map(|w| (w[1] - w[0]).norm()).sum();
    let mut left = total * 0.5;
    for w in runs.iter().flat_map(|r| r.windows(2)) {
        let d = (w[1] - w[0]).norm();
        if d > 0.0 && left <= d {
            return Some(w[0] + (w[1] - w[0]) * (left / d));
        }
        left -= d;
    }
    runs.iter().find_map(|r| r.first().copied())
}

/// Keeps the part of a camera-frame segment with depth `z >= near`.
fn clip_near(a: Point3<f64>, b: Point3<f64>, near: f64) -> Option<(f64, f64)> {
    let (da, db) = (a.z - near, b.z - near);
    match (da >= 0.0, db >= 0.0) {
        (true, true) => Some((0.0, 1.0)),
        (false, false) => None,
        (true, false) => Some((0.0, da / (da - db))),
        (false, true) => Some((da / (da - db), 1.0)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::OverlayCamera;

    fn cam() -> CameraModel {
        CameraModel::d435i_on_husky()
    }

    #[test]
    fn straight_path_ahead_enters_from_the_bottom_and_ends_at_its_projection() {
        let path = Path2::from_xy(&[(2.0, 0.0), (5.0, 0.0), (10.0, 0.0)]).unwrap();
        let p = cam().project_ground_path(&path, &GroundProjection::default()).unwrap();
        assert_eq!(p.runs.len(), 1);
        let run = &p.runs[0];
        let end = cam().project(&Point3::new(10.0, 0.0, 0.0)).unwrap();
        assert!((run.last().unwrap() - end).norm() < 1e-9);
        // The origin is out of view below the image: the run starts on the margin's bottom edge.
        assert!((run[0].y - (719.5 + 16.0)).abs() < 1e-6, "{}", run[0]);
        assert!((p.label_anchor.unwrap() - end).norm() < 1e-9);
        // Every point is on the image plus margin.
        assert!(run.iter().all(|q| q.x >= -16.5 && q.x <= 1295.5 && q.y >= -16.5 && q.y <= 735.5));
        // Numbers halfway along: on the line, half its visible pixel length from either end.
        let mid = GroundProjection { label_at: LabelAt::Middle, ..GroundProjection::default() };
        let m = cam().project_ground_path(&path, &mid).unwrap().label_anchor.unwrap();
        let inside = clip_to_rect(run, &image_rect(&cam(), 0.0));
        let (first, last) = (inside[0][0], *inside[0].last().unwrap());
        assert!(((m - first).norm() - (last - m).norm()).abs() < 1.0, "{m} between {first} and {last}");
        assert!((m.x - end.x).abs() < 1.0, "a straight path ahead stays on the image's centre column");
    }

    #[test]
    fn path_behind_the_camera_is_empty() {
        let path = Path2::from_xy(&[(-1.0, 0.0), (-5.0, 2.0), (-10.0, -3.0)]).unwrap();
        let opts = GroundProjection { include_origin: false, ..Default::default() };
        let p = cam().project_ground_path(&path, &opts).unwrap();
        assert!(p.is_empty() && p.label_anchor.is_none());
    }

    #[test]
    fn segment_crossing_the_near_plane_is_cut_not_dropped() {
        // From behind the camera to far ahead, above the ground so it stays in the view.
        let c = cam();
        let runs = c.project_polyline(&[Point3::new(-3.0, 0.0, 0.7), Point3::new(20.0, 0.0, 0.7)], 1e9, 0.0);
        assert_eq!(runs.len(), 1, "{runs:?}");
        let far = c.project(&Point3::new(20.0, 0.0, 0.7)).unwrap();
        assert!((runs[0].last().unwrap() - far).norm() < 1e-9);
    }

    #[test]
    fn path_leaving_the_side_gets_its_label_on_the_border() {
        // A hard left turn: the end lies far outside the left edge.
        let path = Path2::from_xy(&[(3.0, 0.0), (4.0, 3.0), (4.0, 12.0)]).unwrap();
        let p = cam().project_ground_path(&path, &GroundProjection::default()).unwrap();
        let a = p.label_anchor.unwrap();
        assert!(a.x.abs() < 0.5 + 1e-6 || (a.x - (-0.5)).abs() < 1e-6, "{a}");
        assert!(a.y > 360.0 && a.y < 720.0);
    }

    #[test]
    fn rejects_bad_options() {
        let path = Path2::from_xy(&[(2.0, 0.0)]).unwrap();
        let opts = GroundProjection { max_step: 0.0, ..Default::default() };
        assert!(cam().project_ground_path(&path, &opts).is_err());
        let opts = GroundProjection { ground_z: f64::NAN, ..Default::default() };
        assert!(cam().project_ground_path(&path, &opts).is_err());
    }

    #[test]
    fn re_entering_path_gives_two_runs() {
        let c = cam();
        let runs = c.project_polyline(
            &[Point3::new(6.0, 0.0, 0.0), Point3::new(6.0, 30.0, 0.0), Point3::new(8.0, 0.0, 0.0)],
            0.25,
            0.0,
        );
        assert_eq!(runs.len(), 2, "{runs:?}");
    }
}
