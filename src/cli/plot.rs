//! The loss-curve figure `vltgs train` writes beside the weights.

use std::path::Path;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use anyhow::Context;
use image::{Rgb, RgbImage};
use vltgs_cvae::train::LossReport;

const PANEL: (u32, u32) = (420, 260);
const MARGIN: f32 = 48.0;

struct Series {
    name: &'static str,
    colour: [u8; 3],
    values: Vec<f64>,
}

/// Four panels over the epochs: the weighted total (log10), coverage and end distances (m), the
/// traversability penalty (log10) and the two KL terms.
pub fn loss_curves(history: &[(usize, LossReport)], out: &Path) -> anyhow::Result<()> {
    let font = FontRef::try_from_slice(vltgs_overlay::FONT_BYTES).context("loading the embedded font")?;
    let col = |f: fn(&LossReport) -> f64| history.iter().map(|(_, r)| f(r)).collect::<Vec<f64>>();
    let log = |v: Vec<f64>| v.into_iter().map(|x| x.max(1e-12).log10()).collect::<Vec<f64>>();
    let panels = [
        (
            "weighted total loss (log10)",
            vec![Series { name: "total", colour: [20, 20, 20], values: log(col(|r| r.total)) }],
        ),
        (
            "coverage (m)",
            vec![
                Series {
                    name: "avg Hausdorff, mean",
                    colour: [31, 119, 180],
                    values: col(|r| r.waypoints.coverage_mean),
                },
                Series { name: "max", colour: [174, 199, 232], values: col(|r| r.waypoints.coverage_max) },
                Series { name: "end point, mean", colour: [255, 127, 14], values: col(|r| r.waypoints.end_mean) },
            ],
        ),
        (
            "traversability penalty (log10)",
            vec![
                Series { name: "mean", colour: [44, 160, 44], values: log(col(|r| r.waypoints.traversability_mean)) },
                Series { name: "max", colour: [152, 223, 138], values: log(col(|r| r.waypoints.traversability_max)) },
            ],
        ),
        (
            "KL and diversity",
            vec![
                Series { name: "VAE KL", colour: [214, 39, 40], values: col(|r| r.vae_kl) },
                Series { name: "DLow KL", colour: [148, 103, 189], values: col(|r| r.dlow_kl) },
                Series { name: "diversity", colour: [140, 86, 75], values: col(|r| r.waypoints.diversity) },
            ],
        ),
    ];
    let mut img = RgbImage::from_pixel(PANEL.0 * 2, PANEL.1 * 2, Rgb([255, 255, 255]));
    let epochs: Vec<f64> = history.iter().map(|(e, _)| *e as f64).collect();
    for (i, (title, series)) in panels.iter().enumerate() {
        let (ox, oy) = ((i as u32 % 2) * PANEL.0, (i as u32 / 2) * PANEL.1);
        draw_panel(&mut img, &font, (ox as f32, oy as f32), title, &epochs, series);
    }
    img.save(out).with_context(|| format!("writing {}", out.display()))
}

fn draw_panel(img: &mut RgbImage, font: &FontRef<'_>, (ox, oy): (f32, f32), title: &str, x: &[f64], series: &[Series]) {
    let black = Rgb([0, 0, 0]);
    let (w, h) = (PANEL.0 as f32, PANEL.1 as f32);
    let (x0, x1, y0, y1) = (ox + MARGIN, ox + w - 12.0, oy + h - 30.0, oy + 28.0);
    draw_text_mut(img, black, (ox + MARGIN) as i32, (oy + 6.0) as i32, PxScale::from(15.0), font, title);
    draw_line_segment_mut(img, (x0, y0), (x1, y0), black);
    draw_line_segment_mut(img, (x0, y0), (x0, y1), black);
    let all: Vec<f64> = series.iter().flat_map(|s| s.values.iter().copied()).filter(|v| v.is_finite()).collect();
    if x.is_empty() || all.is_empty() {
        return;
    }
    let (lo, hi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (lo, hi) = if hi - lo < 1e-9 { (lo - 0.5, hi + 0.5) } else { (lo, hi) };
    let (xmin, xmax) = (x[0], x[x.len() - 1].max(x[0] + 1.0));
    let px = |e: f64| x0 + ((e - xmin) / (xmax - xmin)) as f32 * (x1 - x0);
    let py = |v: f64| y0 - ((v - lo) / (hi - lo)) as f32 * (y0 - y1);
    let small = PxScale::from(12.0);
    draw_text_mut(img, black, (ox + 2.0) as i32, (y1 - 6.0) as i32, small, font, &format!("{hi:.3}"));
    draw_text_mut(img, black, (ox + 2.0) as i32, (y0 - 8.0) as i32, small, font, &format!("{lo:.3}"));
    draw_text_mut(img, black, x0 as i32, (y0 + 6.0) as i32, small, font, &format!("epoch {xmin:.0}"));
    draw_text_mut(img, black, (x1 - 40.0) as i32, (y0 + 6.0) as i32, small, font, &format!("{xmax:.0}"));
    for (k, s) in series.iter().enumerate() {
        let c = Rgb(s.colour);
        for i in 1..s.values.len().min(x.len()) {
            let (a, b) = (s.values[i - 1], s.values[i]);
            if a.is_finite() && b.is_finite() {
                for d in [-0.5f32, 0.0, 0.5] {
                    draw_line_segment_mut(img, (px(x[i - 1]), py(a) + d), (px(x[i]), py(b) + d), c);
                }
            }
        }
        if s.values.len() == 1 {
            let (cx, cy) = (px(x[0]), py(s.values[0]));
            draw_line_segment_mut(img, (cx - 3.0, cy), (cx + 3.0, cy), c);
        }
        let ly = y1 + 4.0 + 14.0 * k as f32;
        draw_line_segment_mut(img, (x1 - 150.0, ly + 6.0), (x1 - 132.0, ly + 6.0), c);
        draw_text_mut(img, c, (x1 - 128.0) as i32, ly as i32, small, font, s.name);
    }
}

/// A 1-px line (DDA), clipped to the image.
fn draw_line_segment_mut(img: &mut RgbImage, (ax, ay): (f32, f32), (bx, by): (f32, f32), c: Rgb<u8>) {
    let steps = (bx - ax).abs().max((by - ay).abs()).ceil().max(1.0) as usize;
    for i in 0..=steps {
        let t = i as f32 / steps as f32;
        let (x, y) = ((ax + (bx - ax) * t).round(), (ay + (by - ay) * t).round());
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}

/// Anti-aliased text with its top-left corner at `(x, y)`.
fn draw_text_mut(img: &mut RgbImage, c: Rgb<u8>, x: i32, y: i32, scale: PxScale, font: &FontRef<'_>, text: &str) {
    let scaled = font.as_scaled(scale);
    let mut caret = x as f32;
    let baseline = y as f32 + scaled.ascent();
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        let glyph = id.with_scale_and_position(scale, ab_glyph::point(caret, baseline));
        caret += scaled.h_advance(id);
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                let (px, py) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
                if px >= 0 && py >= 0 && (px as u32) < img.width() && (py as u32) < img.height() {
                    let p = img.get_pixel_mut(px as u32, py as u32);
                    for k in 0..3 {
                        p.0[k] = (f32::from(p.0[k]) * (1.0 - cov) + f32::from(c.0[k]) * cov) as u8;
                    }
                }
            });
        }
    }
}
