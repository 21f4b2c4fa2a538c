//! Domain randomisation for the camera images: what differs between the simulator's renderer
//! and a real camera (white balance, exposure, contrast, response curve, sensor noise, focus,
//! compression), drawn afresh for every frame in every epoch.

use image::codecs::jpeg::JpegEncoder;
use image::{ImageReader, Rgb, RgbImage};
use rand::Rng;

/// How strongly each effect is drawn.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Augment {
    /// Per-channel gain (white balance) within 1 ± this.
    pub channel_gain: f32,
    /// Overall exposure factor in [1/this, this].
    pub exposure: f32,
    /// Contrast about mid-grey within 1 ± this.
    pub contrast: f32,
    /// Gamma within [1/this, this].
    pub gamma: f32,
    /// Share of frames whose colours are mixed by a random matrix near the identity (±0.15 off
    /// the diagonal): other grass, pavement and paint colours than the renderer's.
    pub colour_mix: f64,
    /// Gaussian noise with a standard deviation up to this, 8-bit levels.
    pub noise: f32,
    /// Share of frames blurred by a 3x3 box.
    pub blur: f64,
    /// Share of frames compressed as JPEG, quality 25-95.
    pub jpeg: f64,
    /// Share of frames mirrored left-right (the label too).
    pub mirror: f64,
}

impl Default for Augment {
    fn default() -> Self {
        Augment {
            channel_gain: 0.15,
            exposure: 1.6,
            contrast: 0.3,
            gamma: 1.3,
            colour_mix: 0.4,
            noise: 8.0,
            blur: 0.3,
            jpeg: 0.5,
            mirror: 0.5,
        }
    }
}

impl Augment {
    /// No effect at all (evaluation).
    pub fn none() -> Self {
        Augment {
            channel_gain: 0.0,
            exposure: 1.0,
            contrast: 0.0,
            gamma: 1.0,
            colour_mix: 0.0,
            noise: 0.0,
            blur: 0.0,
            jpeg: 0.0,
            mirror: 0.0,
        }
    }

    /// The augmented image and whether it was mirrored (mirror the label with it).
    pub fn apply(&self, image: &RgbImage, rng: &mut impl Rng) -> (RgbImage, bool) {
        let sym = |rng: &mut dyn rand::RngCore, a: f32| if a > 0.0 { rng.random_range(-a..=a) } else { 0.0 };
        let gain: [f32; 3] = std::array::from_fn(|_| 1.0 + sym(rng, self.channel_gain));
        let log_e = self.exposure.max(1.0).ln();
        let exposure = if log_e > 0.0 { rng.random_range(-log_e..=log_e).exp() } else { 1.0 };
        let contrast = 1.0 + sym(rng, self.contrast);
        let log_g = self.gamma.max(1.0).ln();
        let gamma = if log_g > 0.0 { rng.random_range(-log_g..=log_g).exp() } else { 1.0 };
        let mut mix = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        if self.colour_mix > 0.0 && rng.random_bool(self.colour_mix) {
            for (i, row) in mix.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v += if i == j { rng.random_range(-0.1..=0.1) } else { rng.random_range(-0.15..=0.15) };
                }
            }
        }
        let sigma = if self.noise > 0.0 { rng.random_range(0.0..=self.noise) } else { 0.0 };
        let mut out = RgbImage::new(image.width(), image.height());
        for (src, dst) in image.pixels().zip(out.pixels_mut()) {
            let c = [f32::from(src[0]), f32::from(src[1]), f32::from(src[2])];
            let mut px = [0u8; 3];
            for k in 0..3 {
                let mixed = mix[k][0] * c[0] + mix[k][1] * c[1] + mix[k][2] * c[2];
                let mut v = (mixed * gain[k] * exposure / 255.0).clamp(0.0, 1.0).powf(gamma);
                v = (v - 0.5) * contrast + 0.5;
                let n = if sigma > 0.0 { gaussian(rng) * sigma } else { 0.0 };
                px[k] = (v * 255.0 + n).round().clamp(0.0, 255.0) as u8;
            }
            *dst = Rgb(px);
        }
        if self.blur > 0.0 && rng.random_bool(self.blur) {
            out = box_blur(&out);
        }
        if self.jpeg > 0.0 && rng.random_bool(self.jpeg) {
            let quality = rng.random_range(25..=95u8);
            out = jpeg_round_trip(&out, quality).unwrap_or(out);
        }
        let mirrored = self.mirror > 0.0 && rng.random_bool(self.mirror);
        if mirrored {
            image::imageops::flip_horizontal_in_place(&mut out);
        }
        (out, mirrored)
    }
}

/// A standard normal draw (Box-Muller).
fn gaussian(rng: &mut impl Rng) -> f32 {
    let u1: f32 = rng.random_range(f32::EPSILON..1.0);
    let u2: f32 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

fn box_blur(image: &RgbImage) -> RgbImage {
    let (w, h) = image.dimensions();
    RgbImage::from_fn(w, h, |x, y| {
        let mut s = [0u32; 3];
        let mut n = 0;
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let (xx, yy) = (i64::from(x) + dx, i64::from(y) + dy);
                if xx >= 0 && yy >= 0 && xx < i64::from(w) && yy < i64::from(h) {
                    let p = image.get_pixel(xx as u32, yy as u32);
                    for k in 0..3 {
                        s[k] += u32::from(p[k]);
                    }
                    n += 1;
                }
            }
        }
        Rgb(std::array::from_fn(|k| (s[k] / n) as u8))
    })
}

fn jpeg_round_trip(image: &RgbImage, quality: u8) -> Option<RgbImage> {
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, quality).encode_image(image).ok()?;
    let decoded = ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format().ok()?.decode().ok()?;
    Some(decoded.to_rgb8())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn none_changes_nothing_and_default_changes_something() {
        let img = RgbImage::from_fn(32, 18, |x, y| Rgb([(x * 7) as u8, (y * 11) as u8, 99]));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let (same, mirrored) = Augment::none().apply(&img, &mut rng);
        assert!(!mirrored);
        assert_eq!(same, img);
        let (other, _) = Augment::default().apply(&img, &mut rng);
        assert_eq!(other.dimensions(), img.dimensions());
        assert_ne!(other, img);
    }
}
