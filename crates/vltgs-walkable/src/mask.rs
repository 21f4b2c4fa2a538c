//! [`WalkableMask`]: the model's walkable probability over an image.

use image::{GrayImage, Luma};

/// Walkable probability on a grid that covers a camera image of `image_size` (each cell a
/// block of the image); read at any image pixel with [`WalkableMask::at`].
#[derive(Debug, Clone, PartialEq)]
pub struct WalkableMask {
    width: usize,
    height: usize,
    image_size: (u32, u32),
    prob: Vec<f32>,
}

impl WalkableMask {
    /// A mask of `width` x `height` cells over an image of `image_size` pixels; `prob` row by row,
    /// each value clamped to [0, 1] (NaN counts as 0).
    pub(crate) fn new(width: usize, height: usize, image_size: (u32, u32), prob: Vec<f32>) -> Self {
        let prob = prob.into_iter().map(|p| if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) }).collect();
        WalkableMask { width, height, image_size, prob }
    }

    /// Cells across and down.
    pub fn grid_size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The size of the image it covers, pixels.
    pub fn image_size(&self) -> (u32, u32) {
        self.image_size
    }

    /// The probabilities, row by row.
    pub fn values(&self) -> &[f32] {
        &self.prob
    }

    /// Walkable probability at image pixel `(u, v)` (pixel centres at integers, the workspace's
    /// camera convention), bilinear between cells; `None` outside the image.
    pub fn at(&self, u: f64, v: f64) -> Option<f64> {
        let (iw, ih) = (f64::from(self.image_size.0), f64::from(self.image_size.1));
        if !(u.is_finite() && v.is_finite()) || u < -0.5 || v < -0.5 || u > iw - 0.5 || v > ih - 0.5 {
            return None;
        }
        // image pixel centre u sits at cell coordinate (u + 0.5) * w / iw - 0.5
        let x = ((u + 0.5) * self.width as f64 / iw - 0.5).clamp(0.0, (self.width - 1) as f64);
        let y = ((v + 0.5) * self.height as f64 / ih - 0.5).clamp(0.0, (self.height - 1) as f64);
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = (x - x0 as f64, y - y0 as f64);
        let p = |xx: usize, yy: usize| f64::from(self.prob[yy * self.width + xx]);
        let top = p(x0, y0) * (1.0 - fx) + p(x1, y0) * fx;
        let bottom = p(x0, y1) * (1.0 - fx) + p(x1, y1) * fx;
        Some(top * (1.0 - fy) + bottom * fy)
    }

    /// The share of the image's pixels with a walkable probability of at least 0.5.
    pub fn walkable_share(&self) -> f64 {
        let (w, h) = self.image_size;
        let mut n = 0usize;
        for v in 0..h {
            for u in 0..w {
                if self.at(f64::from(u), f64::from(v)).is_some_and(|p| p >= 0.5) {
                    n += 1;
                }
            }
        }
        n as f64 / (f64::from(w) * f64::from(h)).max(1.0)
    }

    /// The probability as an 8-bit grey image of the covered image's size (255 = walkable).
    pub fn to_grey(&self) -> GrayImage {
        let (w, h) = self.image_size;
        GrayImage::from_fn(w, h, |u, v| {
            let p = self.at(f64::from(u), f64::from(v)).unwrap_or(0.0);
            Luma([(p * 255.0).round().clamp(0.0, 255.0) as u8])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_reads_cells_and_refuses_outside() {
        let m = WalkableMask::new(2, 1, (4, 2), vec![0.0, 1.0]);
        assert_eq!(m.at(-1.0, 0.0), None);
        assert_eq!(m.at(0.0, 9.0), None);
        assert!((m.at(0.0, 0.0).unwrap() - 0.0).abs() < 1e-9);
        assert!((m.at(3.0, 1.0).unwrap() - 1.0).abs() < 1e-9);
        // between the two cell centres (image x 0.5 and 2.5 -> cells 0 and 1)
        assert!((m.at(1.5, 0.0).unwrap() - 0.5).abs() < 1e-9);
        assert!((m.walkable_share() - 0.5).abs() < 1e-9);
        let g = m.to_grey();
        assert_eq!(g.dimensions(), (4, 2));
        assert_eq!(g.get_pixel(0, 0)[0], 0);
        assert_eq!(g.get_pixel(3, 1)[0], 255);
    }

    #[test]
    fn nan_and_out_of_range_probabilities_are_clamped() {
        let m = WalkableMask::new(1, 1, (1, 1), vec![f32::NAN]);
        assert_eq!(m.values(), &[0.0]);
        let m = WalkableMask::new(1, 1, (1, 1), vec![3.0]);
        assert_eq!(m.values(), &[1.0]);
    }
}
