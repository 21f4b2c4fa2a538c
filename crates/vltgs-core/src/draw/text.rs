//! Text in the embedded font, and caption bars.

use ab_glyph::{Font, FontRef, Glyph, PxScale, ScaleFont};
use image::{Rgb, RgbImage};
use nalgebra::Point2;

use super::{blend, fill_rect};

/// DejaVu Sans Bold (Bitstream Vera licence, `assets/DejaVu-LICENSE.txt`), embedded so that
/// nothing is loaded at run time.
pub const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans-Bold.ttf");

/// The embedded font, parsed (cheap: parsing reads the table directory only).
pub fn font() -> FontRef<'static> {
    // The font is embedded at build time and checked by a unit test, so this cannot fail at run time.
    FontRef::try_from_slice(FONT_BYTES).expect("embedded DejaVu Sans Bold parses")
}

/// Where [`text`]'s position is on the text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The top-left pixel of the line box ([`text_size`]: from the caret's start, the font's
    /// ascent above the baseline to its descent below), so that lines of text share baselines
    /// and rows of labels line up whatever their letters.
    TopLeft,
    /// The centre of the ink ([`ink_size`]): a number centred in a disc looks centred.
    Centre,
}

/// The glyphs of `text` at `size` pixels, the caret starting at x = 0 and the baseline at the
/// ascent (ab_glyph's coordinates: pixel `k` spans `[k, k + 1]`).
fn layout(font: &FontRef<'static>, text: &str, size: f32) -> (Vec<Glyph>, f32) {
    let scaled = font.as_scaled(PxScale::from(size));
    let mut x = 0.0;
    let mut prev = None;
    let mut glyphs = Vec::new();
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = prev {
            x += scaled.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(size, ab_glyph::point(x, scaled.ascent())));
        x += scaled.h_advance(id);
        prev = Some(id);
    }
    (glyphs, x)
}

fn ink_box(font: &FontRef<'static>, text: &str, size: f32) -> Option<(f32, f32, f32, f32)> {
    let mut b: Option<(f32, f32, f32, f32)> = None;
    for g in layout(font, text, size).0 {
        if let Some(o) = font.outline_glyph(g) {
            let r = o.px_bounds();
            b = Some(match b {
                None => (r.min.x, r.min.y, r.max.x, r.max.y),
                Some((a, c, d, e)) => (a.min(r.min.x), c.min(r.min.y), d.max(r.max.x), e.max(r.max.y)),
            });
        }
    }
    b
}

fn valid(size: f32) -> bool {
    size > 0.0 && size.is_finite()
}

/// Width and height of `text`'s line box at `size` pixels: the caret's advance, and the font's
/// ascent plus descent (the same for any text of one size). What [`Anchor::TopLeft`] places.
pub fn text_size(text: &str, size: f32) -> (f32, f32) {
    if !valid(size) {
        return (0.0, 0.0);
    }
    let font = font();
    let scaled = font.as_scaled(PxScale::from(size));
    (layout(&font, text, size).1, scaled.ascent() - scaled.descent())
}

/// Width and height of `text`'s ink at `size` pixels (the box of its glyphs' pixels; 0 x 0 for
/// blanks). What [`Anchor::Centre`] centres.
pub fn ink_size(text: &str, size: f32) -> (f32, f32) {
    if !valid(size) {
        return (0.0, 0.0);
    }
    match ink_box(&font(), text, size) {
        Some((x0, y0, x1, y1)) => (x1 - x0, y1 - y0),
        None => (0.0, 0.0),
    }
}

/// Draws `text` in the embedded font at `size` pixels (the line height: ascent plus descent, as
/// ab_glyph's `PxScale` counts it) in `color`, placed by
/// `anchor` at `at`. The offset is rounded to whole pixels so that glyphs stay as sharp as the
/// font renders them; ink off the image is clipped.
pub fn text(img: &mut RgbImage, text: &str, size: f32, at: Point2<f64>, anchor: Anchor, color: Rgb<u8>) {
    if !valid(size) || !at.x.is_finite() || !at.y.is_finite() {
        return;
    }
    let font = font();
    let (at_x, at_y) = (at.x as f32, at.y as f32);
    // ab_glyph's pixel k spans [k, k + 1], whose centre is our pixel k: a box [x0, x1) of its
    // pixels has its centre at (x0 + x1 - 1) / 2 in ours.
    let (dx, dy) = match anchor {
        Anchor::TopLeft => (at_x.round(), at_y.round()),
        Anchor::Centre => {
            let Some((x0, y0, x1, y1)) = ink_box(&font, text, size) else { return };
            ((at_x - (x0 + x1 - 1.0) * 0.5).round(), (at_y - (y0 + y1 - 1.0) * 0.5).round())
        }
    };
    let (w, h) = img.dimensions();
    for mut g in layout(&font, text, size).0 {
        g.position.x += dx;
        g.position.y += dy;
        if let Some(o) = font.outline_glyph(g) {
            let r = o.px_bounds();
            o.draw(|gx, gy, cov| {
                let x = r.min.x as i64 + i64::from(gx);
                let y = r.min.y as i64 + i64::from(gy);
                if x >= 0 && y >= 0 && x < i64::from(w) && y < i64::from(h) {
                    blend(img, x as u32, y as u32, color, cov);
                }
            });
        }
    }
}

/// Writes `text` in white on a dark bar across the top of `img`, `height` pixels tall: captions
/// of contact sheets and figures.
pub fn caption(img: &mut RgbImage, text_: &str, height: u32) {
    let height = height.min(img.height());
    if height == 0 || img.width() == 0 {
        return;
    }
    fill_rect(img, 0, 0, img.width(), height, Rgb([20, 20, 20]));
    let size = (height as f32 * 0.7).max(1.0);
    let (w, _) = ink_size(text_, size);
    let centre = Point2::new(f64::from(w * 0.5 + height as f32 * 0.3), f64::from(height) * 0.5);
    text(img, text_, size, centre, Anchor::Centre, Rgb([255, 255, 255]));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coverage-weighted centre of the lit pixels, and the box of lit pixels.
    fn ink(img: &RgbImage) -> ((f64, f64), (u32, u32, u32, u32)) {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        let mut b = (u32::MAX, u32::MAX, 0, 0);
        for (x, y, p) in img.enumerate_pixels() {
            let v = f64::from(p.0[0]);
            if v > 0.0 {
                b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
            }
            sx += x as f64 * v;
            sy += y as f64 * v;
            n += v;
        }
        assert!(n > 0.0, "something was drawn");
        ((sx / n, sy / n), b)
    }

    #[test]
    fn font_is_embedded_and_parses() {
        assert!(FontRef::try_from_slice(FONT_BYTES).is_ok());
    }

    #[test]
    fn centred_text_has_its_ink_box_centred_on_the_point() {
        let mut img = RgbImage::new(40, 40);
        text(&mut img, "0", 24.0, Point2::new(20.0, 20.0), Anchor::Centre, Rgb([255, 255, 255]));
        let ((cx, cy), (x0, y0, x1, y1)) = ink(&img);
        // "0" is symmetric: its centre of mass and its box centre are the point, to the pixel.
        assert!((cx - 20.0).abs() <= 0.75 && (cy - 20.0).abs() <= 0.75, "{cx} {cy}");
        assert!((f64::from(x0 + x1) / 2.0 - 20.0).abs() <= 0.5, "{x0}..{x1}");
        assert!((f64::from(y0 + y1) / 2.0 - 20.0).abs() <= 0.5, "{y0}..{y1}");
        let (tw, th) = ink_size("0", 24.0);
        assert_eq!((tw as u32, th as u32), (x1 - x0 + 1, y1 - y0 + 1));
        assert!(tw > 8.0 && th > 14.0, "{tw}x{th}");
    }

    #[test]
    fn top_left_text_draws_inside_its_line_box() {
        let mut img = RgbImage::new(200, 40);
        let s = "Legend 42 (m)";
        text(&mut img, s, 14.0, Point2::new(10.0, 8.0), Anchor::TopLeft, Rgb([255, 255, 255]));
        let (_, (x0, y0, x1, y1)) = ink(&img);
        let (w, h) = text_size(s, 14.0);
        assert!(w > 80.0 && (h - 14.0).abs() < 0.5, "{w}x{h}: the size is the line height");
        assert!(x0 >= 10 && y0 >= 8, "ink starts at ({x0}, {y0})");
        assert!(f64::from(x1) < 10.0 + f64::from(w) && f64::from(y1) < 8.0 + f64::from(h), "ink ends at ({x1}, {y1})");
        // Wider text is wider; one size has one line height.
        assert!(text_size("Legend 42 (m) and more", 14.0).0 > w);
        assert_eq!(text_size("x", 14.0).1, h);
    }

    #[test]
    fn a_caption_is_a_dark_bar_with_light_text_and_nothing_breaks_on_odd_input() {
        let mut img = RgbImage::from_pixel(120, 40, Rgb([200, 0, 0]));
        caption(&mut img, "frame 7", 16);
        assert_eq!(img.get_pixel(119, 0).0, [20, 20, 20]);
        assert_eq!(img.get_pixel(0, 16).0, [200, 0, 0], "below the bar is untouched");
        assert!((0..16).any(|y| (0..120).any(|x| img.get_pixel(x, y).0[0] > 200)), "white ink");
        text(&mut img, "x", f32::NAN, Point2::new(5.0, 5.0), Anchor::Centre, Rgb([1, 1, 1]));
        text(&mut img, "x", 12.0, Point2::new(-500.0, 5.0), Anchor::TopLeft, Rgb([1, 1, 1]));
        text(&mut img, "   ", 12.0, Point2::new(5.0, 5.0), Anchor::Centre, Rgb([1, 1, 1]));
        caption(&mut RgbImage::new(0, 0), "x", 10);
        assert!(img.pixels().all(|p| p.0 != [1, 1, 1]));
        assert_eq!(ink_size("", 12.0), (0.0, 0.0));
    }
}
