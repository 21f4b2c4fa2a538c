//! Filled shapes: anti-aliased discs and polygons, opaque rectangles, and the blend they share.

use image::{Rgb, RgbImage};
use nalgebra::Point2;

/// Blends `color` over pixel `(x, y)` with coverage `alpha` in [0, 1] (0: unchanged, 1:
/// replaced). Pixels outside the image are left alone.
#[inline]
pub fn blend(img: &mut RgbImage, x: u32, y: u32, color: Rgb<u8>, alpha: f32) {
    if !(alpha > 0.0) || x >= img.width() || y >= img.height() {
        return;
    }
    let p = img.get_pixel_mut(x, y);
    if alpha >= 1.0 {
        *p = color;
        return;
    }
    for c in 0..3 {
        let v = f32::from(p.0[c]) + (f32::from(color.0[c]) - f32::from(p.0[c])) * alpha;
        p.0[c] = v.round().clamp(0.0, 255.0) as u8;
    }
}

/// The pixel rows or columns `[lo, hi]` (pixel centres) that `[a - pad, b + pad]` touches,
/// clipped to `0..n`; `None` when it misses.
fn span(a: f32, b: f32, pad: f32, n: u32) -> Option<(u32, u32)> {
    let lo = (a - pad).floor().max(0.0);
    let hi = (b + pad).ceil().min(n as f32 - 1.0);
    (lo <= hi).then_some((lo as u32, hi as u32))
}

/// Draws an anti-aliased disc of `radius` pixels filled with `fill`, centred on `c`.
pub fn disc(img: &mut RgbImage, c: Point2<f64>, radius: f32, fill: Rgb<u8>) {
    ringed_disc(img, c, radius, fill, 0.0, fill);
}

/// Draws an anti-aliased disc of `radius` pixels centred on `c`: a ring `ring` pixels wide in
/// `ring_color` at its edge, `fill` inside (a label, a goal marker).
pub fn ringed_disc(img: &mut RgbImage, c: Point2<f64>, radius: f32, fill: Rgb<u8>, ring: f32, ring_color: Rgb<u8>) {
    let (cx, cy) = (c.x as f32, c.y as f32);
    if !(radius > 0.0) || !cx.is_finite() || !cy.is_finite() {
        return;
    }
    let (Some((x0, x1)), Some((y0, y1))) =
        (span(cx, cx, radius + 1.0, img.width()), span(cy, cy, radius + 1.0, img.height()))
    else {
        return;
    };
    for y in y0..=y1 {
        for x in x0..=x1 {
            let d = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt();
            let outer = (radius - d + 0.5).clamp(0.0, 1.0);
            if outer <= 0.0 {
                continue;
            }
            if ring > 0.0 {
                blend(img, x, y, ring_color, outer);
                blend(img, x, y, fill, (radius - ring - d + 0.5).clamp(0.0, 1.0));
            } else {
                blend(img, x, y, fill, outer);
            }
        }
    }
}

/// Fills the polygon through `vertices` (pixels, closed implicitly, even-odd rule) with
/// anti-aliased edges: coverage is a one-pixel ramp across each edge, as for strokes.
pub fn fill_polygon(img: &mut RgbImage, vertices: &[Point2<f64>], color: Rgb<u8>) {
    let v: Vec<(f32, f32)> =
        vertices.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).map(|p| (p.x as f32, p.y as f32)).collect();
    if v.len() < 3 {
        return;
    }
    let fold = |f: fn(f32, f32) -> f32, init: f32, k: fn(&(f32, f32)) -> f32| v.iter().map(k).fold(init, f);
    let (xmin, xmax) = (fold(f32::min, f32::INFINITY, |p| p.0), fold(f32::max, f32::NEG_INFINITY, |p| p.0));
    let (ymin, ymax) = (fold(f32::min, f32::INFINITY, |p| p.1), fold(f32::max, f32::NEG_INFINITY, |p| p.1));
    let (Some((x0, x1)), Some((y0, y1))) = (span(xmin, xmax, 1.0, img.width()), span(ymin, ymax, 1.0, img.height()))
    else {
        return;
    };
    let edges: Vec<((f32, f32), (f32, f32))> = (0..v.len()).map(|i| (v[i], v[(i + 1) % v.len()])).collect();
    for y in y0..=y1 {
        let py = y as f32;
        for x in x0..=x1 {
            let px = x as f32;
            let mut inside = false;
            let mut d2 = f32::INFINITY;
            for &((ax, ay), (bx, by)) in &edges {
                if (ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay) {
                    inside = !inside;
                }
                let (dx, dy) = (bx - ax, by - ay);
                let len2 = dx * dx + dy * dy;
                let t = if len2 > 0.0 { (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                d2 = d2.min((px - ax - t * dx).powi(2) + (py - ay - t * dy).powi(2));
            }
            let d = d2.sqrt();
            let coverage = if inside { 0.5 + d } else { 0.5 - d };
            blend(img, x, y, color, coverage.clamp(0.0, 1.0));
        }
    }
}

/// Fills the `width` x `height` pixels whose top-left pixel is `(x, y)` with `color`, clipped to
/// the image (no anti-aliasing: it is for swatches, bars and point markers on the pixel grid).
pub fn fill_rect(img: &mut RgbImage, x: i64, y: i64, width: u32, height: u32, color: Rgb<u8>) {
    let (w, h) = (i64::from(img.width()), i64::from(img.height()));
    let (x0, y0) = (x.clamp(0, w), y.clamp(0, h));
    let (x1, y1) = ((x + i64::from(width)).clamp(0, w), (y + i64::from(height)).clamp(0, h));
    for py in y0..y1 {
        for px in x0..x1 {
            img.put_pixel(px as u32, py as u32, color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_is_full_inside_soft_at_its_edge_and_empty_outside() {
        let mut img = RgbImage::new(30, 30);
        disc(&mut img, Point2::new(15.0, 15.0), 6.0, Rgb([255, 255, 255]));
        assert_eq!(img.get_pixel(15, 15).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(20, 15).0, [255, 255, 255], "distance 5");
        assert_eq!(img.get_pixel(21, 15).0[0], 128, "distance 6 = radius: half covered");
        assert_eq!(img.get_pixel(22, 15).0, [0, 0, 0]);
        // Symmetric about its centre.
        for y in 1..30 {
            for x in 1..30 {
                assert_eq!(img.get_pixel(x, y), img.get_pixel(30 - x, y), "({x}, {y})");
                assert_eq!(img.get_pixel(x, y), img.get_pixel(y, x), "({x}, {y})");
            }
        }
        let lit = img.pixels().filter(|p| p.0[0] > 0).count() as f64;
        assert!((lit - std::f64::consts::PI * 36.0).abs() < 25.0, "{lit}");
    }

    #[test]
    fn a_ringed_disc_has_its_ring_at_the_edge() {
        let mut img = RgbImage::new(30, 30);
        ringed_disc(&mut img, Point2::new(15.0, 15.0), 8.0, Rgb([255, 255, 255]), 3.0, Rgb([255, 0, 0]));
        assert_eq!(img.get_pixel(15, 15).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(22, 15).0, [255, 0, 0], "distance 7: in the ring");
        assert_eq!(img.get_pixel(25, 15).0, [0, 0, 0]);
    }

    #[test]
    fn a_polygon_is_filled_inside_with_soft_edges() {
        let mut img = RgbImage::new(30, 30);
        let tri = [Point2::new(5.0, 25.0), Point2::new(15.0, 5.0), Point2::new(25.0, 25.0)];
        fill_polygon(&mut img, &tri, Rgb([0, 0, 255]));
        assert_eq!(img.get_pixel(15, 18).0, [0, 0, 255]);
        assert_eq!(img.get_pixel(15, 25).0[2], 128, "on the base edge: half covered");
        assert_eq!(img.get_pixel(3, 10).0, [0, 0, 0]);
        let lit: f64 = img.pixels().map(|p| f64::from(p.0[2]) / 255.0).sum();
        assert!((lit - 200.0).abs() < 4.0, "area {lit} of 200 px²");
    }

    #[test]
    fn rectangles_and_shapes_are_clipped_to_the_image() {
        let mut img = RgbImage::new(10, 10);
        fill_rect(&mut img, -5, 8, 8, 8, Rgb([9, 9, 9]));
        assert_eq!(img.pixels().filter(|p| p.0 == [9, 9, 9]).count(), 3 * 2);
        disc(&mut img, Point2::new(-100.0, 5.0), 3.0, Rgb([1, 1, 1]));
        disc(&mut img, Point2::new(f64::NAN, 5.0), 3.0, Rgb([1, 1, 1]));
        fill_polygon(
            &mut img,
            &[Point2::new(50.0, 50.0), Point2::new(60.0, 50.0), Point2::new(55.0, 60.0)],
            Rgb([1, 1, 1]),
        );
        blend(&mut img, 10, 10, Rgb([1, 1, 1]), 1.0);
        assert!(img.pixels().all(|p| p.0 != [1, 1, 1]));
    }
}
