//! Legend boxes: a colour swatch and a label per entry, one entry a row.

use image::{Rgb, RgbImage};
use nalgebra::Point2;

use super::{Anchor, fill_rect, text, text_size};

/// How a legend looks. Sizes are pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendStyle {
    /// The labels' font size (em square).
    pub font_size: f32,
    /// Space around the entries inside the box, and between a swatch and its label.
    pub padding: u32,
    /// Width of each colour swatch (its height follows the font size).
    pub swatch_width: u32,
    /// Colour of the labels.
    pub text_color: Rgb<u8>,
    /// Fill of the box; `None` draws the entries on the image as it is.
    pub background: Option<Rgb<u8>>,
    /// One-pixel frame around the box; `None`: no frame.
    pub border: Option<Rgb<u8>>,
}

impl Default for LegendStyle {
    /// Black 12 px labels on a white box with a grey frame.
    fn default() -> Self {
        LegendStyle {
            font_size: 12.0,
            padding: 4,
            swatch_width: 16,
            text_color: Rgb([0, 0, 0]),
            background: Some(Rgb([255, 255, 255])),
            border: Some(Rgb([120, 120, 120])),
        }
    }
}

/// Gap between rows, pixels.
const ROW_GAP: u32 = 2;

/// The height of one row: the labels' line box, in whole pixels.
fn row_height(style: &LegendStyle) -> u32 {
    text_size("", style.font_size).1.ceil().max(1.0) as u32
}

/// The size, pixels, of the legend [`legend`] draws for `entries` in `style` (0 x 0 for none).
pub fn legend_size<S: AsRef<str>>(entries: &[(S, Rgb<u8>)], style: &LegendStyle) -> (u32, u32) {
    if entries.is_empty() {
        return (0, 0);
    }
    let longest =
        entries.iter().map(|(s, _)| text_size(s.as_ref(), style.font_size).0.ceil() as u32).max().unwrap_or(0);
    let n = entries.len() as u32;
    let width = 3 * style.padding + style.swatch_width + longest;
    let height = 2 * style.padding + n * row_height(style) + (n - 1) * ROW_GAP;
    (width, height)
}

/// Draws a legend with its top-left pixel at `top_left`: for each entry in order, a swatch of its
/// colour and its label. Returns the size drawn ([`legend_size`]); off-image parts are clipped.
pub fn legend<S: AsRef<str>>(
    img: &mut RgbImage,
    entries: &[(S, Rgb<u8>)],
    top_left: (i64, i64),
    style: &LegendStyle,
) -> (u32, u32) {
    let (w, h) = legend_size(entries, style);
    if w == 0 || h == 0 {
        return (w, h);
    }
    let (x0, y0) = top_left;
    if let Some(frame) = style.border {
        fill_rect(img, x0 - 1, y0 - 1, w + 2, h + 2, frame);
    }
    if let Some(fill) = style.background {
        fill_rect(img, x0, y0, w, h, fill);
    }
    let row = row_height(style);
    let swatch_h = ((style.font_size * 0.45).round() as u32).clamp(2, row);
    let pad = i64::from(style.padding);
    for (k, (label, colour)) in entries.iter().enumerate() {
        let top = y0 + pad + k as i64 * i64::from(row + ROW_GAP);
        fill_rect(img, x0 + pad, top + i64::from((row - swatch_h) / 2), style.swatch_width, swatch_h, *colour);
        let at = Point2::new((x0 + 2 * pad + i64::from(style.swatch_width)) as f64, top as f64);
        text(img, label.as_ref(), style.font_size, at, Anchor::TopLeft, style.text_color);
    }
    (w, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_is_as_big_as_it_says_and_holds_swatches_and_labels() {
        let style = LegendStyle::default();
        let entries = [("reference", Rgb([255, 220, 0])), ("MTG", Rgb([40, 200, 60]))];
        let (w, h) = legend_size(&entries, &style);
        let row = row_height(&style);
        assert_eq!(h, 2 * 4 + 2 * row + ROW_GAP);
        assert!(w >= 3 * 4 + 16 + text_size("reference", 12.0).0 as u32 && w < 200, "{w}");
        let mut img = RgbImage::from_pixel(300, 100, Rgb([50, 50, 200]));
        assert_eq!(legend(&mut img, &entries, (10, 20), &style), (w, h));
        // The box and its frame, and nothing beyond.
        assert_eq!(img.get_pixel(10, 20).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(9, 19).0, [120, 120, 120]);
        assert_eq!(img.get_pixel(10 + w, 20 + h).0, [120, 120, 120]);
        assert_eq!(img.get_pixel(11 + w, 21 + h).0, [50, 50, 200]);
        // Each swatch in its row, in order, and dark label ink to its right.
        let count = |c: [u8; 3]| img.pixels().filter(|p| p.0 == c).count();
        assert!(count([255, 220, 0]) >= 16 * 2 && count([40, 200, 60]) >= 16 * 2);
        let swatch_row = |c: [u8; 3]| (20..20 + h).find(|&y| img.get_pixel(10 + 4, y).0 == c).unwrap();
        assert!(swatch_row([255, 220, 0]) < swatch_row([40, 200, 60]));
        let label_ink = (10 + 4 + 16 + 4..10 + w).flat_map(|x| (20..20 + h).map(move |y| (x, y)));
        assert!(label_ink.filter(|&(x, y)| img.get_pixel(x, y).0[0] < 60).count() > 20);
    }

    #[test]
    fn an_empty_legend_draws_nothing_and_a_bare_one_leaves_the_background() {
        let mut img = RgbImage::from_pixel(50, 50, Rgb([1, 2, 3]));
        let none: [(&str, Rgb<u8>); 0] = [];
        assert_eq!(legend(&mut img, &none, (0, 0), &LegendStyle::default()), (0, 0));
        assert!(img.pixels().all(|p| p.0 == [1, 2, 3]));
        let bare = LegendStyle { background: None, border: None, ..LegendStyle::default() };
        legend(&mut img, &[(String::from("a"), Rgb([9, 9, 9]))], (0, 0), &bare);
        assert_eq!(img.get_pixel(0, 0).0, [1, 2, 3]);
        assert!(img.pixels().any(|p| p.0 == [9, 9, 9]));
        // Off the image: clipped, no panic.
        legend(&mut img, &[("far", Rgb([9, 9, 9]))], (-500, 45), &LegendStyle::default());
    }
}
