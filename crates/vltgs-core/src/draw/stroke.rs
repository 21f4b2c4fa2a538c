//! Thick anti-aliased polylines with an outline.
//!
//! Strokes are drawn from the exact distance to the polyline (a union of capsules), one image row
//! at a time, so joins are round, overlapping segments of one path never double-blend, and the
//! edge coverage is a one-pixel linear ramp.

use image::{Rgb, RgbImage};
use nalgebra::Point2;

use super::blend;

#[derive(Clone, Copy)]
struct Seg {
    ax: f32,
    ay: f32,
    dx: f32,
    dy: f32,
    len2: f32,
    ymin: f32,
    ymax: f32,
}

impl Seg {
    fn new(a: Point2<f64>, b: Point2<f64>, reach: f32) -> Self {
        let (ax, ay, bx, by) = (a.x as f32, a.y as f32, b.x as f32, b.y as f32);
        let (dx, dy) = (bx - ax, by - ay);
        Seg { ax, ay, dx, dy, len2: dx * dx + dy * dy, ymin: ay.min(by) - reach, ymax: ay.max(by) + reach }
    }

    #[inline]
    fn dist2(&self, x: f32, y: f32) -> f32 {
        let (px, py) = (x - self.ax, y - self.ay);
        let t = if self.len2 > 0.0 { ((px * self.dx + py * self.dy) / self.len2).clamp(0.0, 1.0) } else { 0.0 };
        let (ex, ey) = (px - t * self.dx, py - t * self.dy);
        ex * ex + ey * ey
    }

    /// The x interval where the capsule of radius `r` around the segment meets the line `y`.
    fn row_span(&self, y: f32, r: f32) -> Option<(f32, f32)> {
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        for (cx, cy) in [(self.ax, self.ay), (self.ax + self.dx, self.ay + self.dy)] {
            let h = r * r - (y - cy) * (y - cy);
            if h >= 0.0 {
                let s = h.sqrt();
                lo = lo.min(cx - s);
                hi = hi.max(cx + s);
            }
        }
        if self.len2 > 0.0 {
            let len = self.len2.sqrt();
            let (ux, uy) = (self.dx / len, self.dy / len);
            // Along: 0 <= ux (x - ax) + uy (y - ay) <= len; across: |-uy (x - ax) + ux (y - ay)| <= r.
            let mut a = f32::NEG_INFINITY;
            let mut b = f32::INFINITY;
            let mut band = |coef: f32, offset: f32, min: f32, max: f32| {
                // min <= coef * (x - ax) + offset <= max
                if coef.abs() < 1e-9 {
                    if offset < min || offset > max {
                        a = f32::INFINITY;
                    }
                } else {
                    let (t0, t1) = ((min - offset) / coef, (max - offset) / coef);
                    a = a.max(t0.min(t1));
                    b = b.min(t0.max(t1));
                }
            };
            band(ux, uy * (y - self.ay), 0.0, len);
            band(-uy, ux * (y - self.ay), -r, r);
            if a <= b {
                lo = lo.min(self.ax + a);
                hi = hi.max(self.ax + b);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// How a line looks, in pixels: a core of `width` in `color`, and on each side an outline band
/// of `outline` pixels in `outline_color` (0: none) that keeps the line visible on any ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// The core's colour.
    pub color: Rgb<u8>,
    /// The core's width, pixels (> 0; otherwise nothing is drawn).
    pub width: f32,
    /// The outline band's colour.
    pub outline_color: Rgb<u8>,
    /// The outline band's width on each side, pixels (0: no outline).
    pub outline: f32,
}

impl Stroke {
    /// A line of `width` pixels in `color`, without an outline.
    pub fn solid(color: Rgb<u8>, width: f32) -> Self {
        Stroke { color, width, outline_color: color, outline: 0.0 }
    }

    /// The same line with an outline band of `outline` pixels in `color` on each side.
    pub fn outlined(self, color: Rgb<u8>, outline: f32) -> Self {
        Stroke { outline_color: color, outline, ..self }
    }
}

/// Draws an anti-aliased polyline through `points` (pixels) with round joins and caps; one
/// point is drawn as a dot of the stroke's width. Non-finite points are skipped (the line joins
/// their neighbours).
pub fn polyline(img: &mut RgbImage, points: &[Point2<f64>], s: &Stroke) {
    let finite: Vec<Point2<f64>> = points.iter().copied().filter(|p| p.x.is_finite() && p.y.is_finite()).collect();
    let points = finite.as_slice();
    let (w, h) = img.dimensions();
    if points.is_empty() || w == 0 || h == 0 || !(s.width > 0.0) {
        return;
    }
    let r_in = s.width * 0.5;
    let r_out = r_in + s.outline.max(0.0);
    let reach = r_out + 0.5;
    let segs: Vec<Seg> = if points.len() == 1 {
        vec![Seg::new(points[0], points[0], reach)]
    } else {
        points.windows(2).map(|p| Seg::new(p[0], p[1], reach)).collect()
    };
    let ymin = segs.iter().map(|s| s.ymin).fold(f32::INFINITY, f32::min).ceil().max(0.0);
    let ymax = segs.iter().map(|s| s.ymax).fold(f32::NEG_INFINITY, f32::max).floor().min(h as f32 - 1.0);
    if !(ymin <= ymax) {
        return;
    }
    let mut row_segs: Vec<Seg> = Vec::new();
    let mut spans: Vec<(f32, f32)> = Vec::new();
    let mut merged: Vec<(f32, f32)> = Vec::new();
    for y in ymin as u32..=ymax as u32 {
        let yf = y as f32;
        row_segs.clear();
        spans.clear();
        for sg in &segs {
            if yf >= sg.ymin
                && yf <= sg.ymax
                && let Some(span) = sg.row_span(yf, reach)
            {
                row_segs.push(*sg);
                spans.push(span);
            }
        }
        if spans.is_empty() {
            continue;
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        merged.clear();
        for &(a, b) in spans.iter() {
            match merged.last_mut() {
                Some(last) if a <= last.1 + 1.0 => last.1 = last.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        for &(a, b) in &merged {
            let x0 = a.ceil().max(0.0);
            let x1 = b.floor().min(w as f32 - 1.0);
            if !(x0 <= x1) {
                continue;
            }
            for x in x0 as u32..=x1 as u32 {
                let xf = x as f32;
                let d2 = row_segs.iter().map(|sg| sg.dist2(xf, yf)).fold(f32::INFINITY, f32::min);
                if d2 > reach * reach {
                    continue;
                }
                let d = d2.sqrt();
                if s.outline > 0.0 {
                    blend(img, x, y, s.outline_color, (r_out - d + 0.5).clamp(0.0, 1.0));
                }
                blend(img, x, y, s.color, (r_in - d + 0.5).clamp(0.0, 1.0));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn black(w: u32, h: u32) -> RgbImage {
        RgbImage::new(w, h)
    }

    #[test]
    fn horizontal_stroke_has_the_requested_width_and_soft_edges() {
        let mut img = black(40, 20);
        polyline(&mut img, &[Point2::new(5.0, 10.0), Point2::new(35.0, 10.0)], &Stroke::solid(Rgb([255, 0, 0]), 6.0));
        // Rows 8..=12 are full (distance <= 2), rows 7 and 13 are half covered (distance 3 = radius).
        for y in 8..=12 {
            assert_eq!(img.get_pixel(20, y).0, [255, 0, 0], "row {y}");
        }
        assert_eq!(img.get_pixel(20, 7).0[0], 128);
        assert_eq!(img.get_pixel(20, 13).0[0], 128);
        assert_eq!(img.get_pixel(20, 6).0[0], 0);
        // Round cap: the pixel 2 px beyond the end on the axis is inside.
        assert_eq!(img.get_pixel(37, 10).0[0], 255);
        assert_eq!(img.get_pixel(39, 10).0[0], 0);
    }

    #[test]
    fn a_diagonal_line_is_coloured_along_it_and_ramps_off_at_its_edge() {
        let mut img = black(60, 60);
        let c = Rgb([0, 200, 0]);
        polyline(&mut img, &[Point2::new(5.0, 5.0), Point2::new(55.0, 55.0)], &Stroke::solid(c, 4.0));
        for k in 6..=54 {
            assert_eq!(img.get_pixel(k, k).0, c.0, "on the line at {k}");
        }
        // Along a row, away from the line, coverage falls monotonically from full to none within
        // a pixel of the nominal edge (distance 2; the pixel d columns off is d / √2 away).
        let across: Vec<u8> = (0..6).map(|d| img.get_pixel(30 + d, 30).0[1]).collect();
        assert_eq!(&across[..3], &[200, 200, 200], "{across:?}");
        assert!(across.windows(2).all(|w| w[0] >= w[1]), "{across:?}");
        let partial = across.iter().filter(|&&v| v > 0 && v < 200).count();
        assert!(partial >= 1, "an anti-aliased edge: {across:?}");
        assert_eq!(*across.last().unwrap(), 0);
    }

    #[test]
    fn an_outline_surrounds_the_core() {
        let mut img = RgbImage::from_pixel(30, 30, Rgb([255, 255, 255]));
        let s = Stroke::solid(Rgb([255, 0, 0]), 4.0).outlined(Rgb([0, 0, 0]), 2.0);
        polyline(&mut img, &[Point2::new(5.0, 15.0), Point2::new(25.0, 15.0)], &s);
        assert_eq!(img.get_pixel(15, 15).0, [255, 0, 0]);
        assert_eq!(img.get_pixel(15, 18).0, [0, 0, 0], "the band, 3 px off the axis");
        assert_eq!(img.get_pixel(15, 22).0, [255, 255, 255]);
    }

    #[test]
    fn overlapping_segments_do_not_double_blend() {
        let mut img = black(60, 60);
        // A path that folds back over itself.
        let pts = [Point2::new(10.0, 30.0), Point2::new(50.0, 30.4), Point2::new(10.0, 30.8)];
        polyline(&mut img, &pts, &Stroke::solid(Rgb([200, 200, 200]), 6.0));
        let max = img.pixels().map(|p| p.0[0]).max().unwrap();
        assert_eq!(max, 200);
        let edge = img.get_pixel(30, 34).0[0];
        assert!(edge > 0 && edge < 200, "{edge}");
    }

    #[test]
    fn a_single_point_is_a_dot_and_non_finite_points_are_skipped() {
        let mut img = black(20, 20);
        let s = Stroke::solid(Rgb([255, 255, 255]), 6.0);
        polyline(&mut img, &[Point2::new(10.0, 10.0), Point2::new(f64::NAN, 3.0)], &s);
        assert_eq!(img.get_pixel(10, 10).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(12, 10).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(15, 10).0, [0, 0, 0]);
    }

    #[test]
    fn strokes_far_outside_do_nothing_and_do_not_panic() {
        let mut img = black(10, 10);
        let s = Stroke::solid(Rgb([255, 255, 255]), 4.0).outlined(Rgb([0, 0, 0]), 1.0);
        polyline(&mut img, &[Point2::new(-100.0, -100.0), Point2::new(-50.0, 500.0)], &s);
        polyline(&mut img, &[], &s);
        polyline(&mut RgbImage::new(0, 0), &[Point2::new(0.0, 0.0)], &s);
        assert!(img.pixels().all(|p| p.0 == [0, 0, 0]));
    }
}
