//! A picture of held-out frames for people: each row the camera image, its walkable labels and
//! the model's mask (white = walkable).

use image::{GrayImage, Luma, Rgb, RgbImage};
use vltgs_sim::is_walkable_label;

use super::dataset::LabelledFrame;
use crate::{WalkableError, WalkableModel};

/// Rows of `[image | walkable labels | predicted probability]` for `frames` (all of one size).
pub fn held_out_figure(model: &WalkableModel, frames: &[LabelledFrame]) -> Result<RgbImage, WalkableError> {
    let Some(first) = frames.first() else {
        return Err(WalkableError::Training("no frame to draw".into()));
    };
    let (w, h) = first.image.dimensions();
    let gap = 4;
    let mut out = RgbImage::from_pixel(3 * w + 2 * gap, frames.len() as u32 * (h + gap), Rgb([255, 255, 255]));
    for (r, f) in frames.iter().enumerate() {
        if f.image.dimensions() != (w, h) {
            return Err(WalkableError::Image {
                what: format!("frame of scene {}", f.source.seed),
                reason: format!("{:?}, the first is {w}x{h}", f.image.dimensions()),
            });
        }
        let y0 = r as u32 * (h + gap);
        let labels = GrayImage::from_fn(w, h, |x, y| {
            Luma([if is_walkable_label(f.labels.get_pixel(x, y)[0]) { 255 } else { 0 }])
        });
        let mask = model.predict(&f.image)?.to_grey();
        for y in 0..h {
            for x in 0..w {
                out.put_pixel(x, y0 + y, *f.image.get_pixel(x, y));
                let l = labels.get_pixel(x, y)[0];
                out.put_pixel(w + gap + x, y0 + y, Rgb([l, l, l]));
                let m = mask.get_pixel(x, y)[0];
                out.put_pixel(2 * (w + gap) + x, y0 + y, Rgb([m, m, m]));
            }
        }
    }
    Ok(out)
}
