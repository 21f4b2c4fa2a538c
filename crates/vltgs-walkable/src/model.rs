//! The public inference API: [`WalkableModel`] (no burn type crosses it).

use std::path::Path;
use std::sync::Mutex;

use burn::module::{ModuleVisitor, Param};
use burn::prelude::*;
use burn::tensor::activation::sigmoid;
use image::RgbImage;

use crate::config::WalkableConfig;
use crate::mask::WalkableMask;
use crate::net::{INPUT_CHANNELS, WalkableNet};
use crate::{WalkableError, weights};

/// The shipped weights ([`WalkableModel::embedded`]); `docs/WALKABLE.md` says how they were
/// trained and how well they do.
const EMBEDDED_WEIGHTS: &[u8] = include_bytes!("../weights/walkable.bpk");

/// burn's flex backend seeds one process-wide generator: held while seeding and drawing.
static SEEDED_INIT: Mutex<()> = Mutex::new(());

struct Materialise;

impl ModuleVisitor for Materialise {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// The walkable-ground model on burn's flex CPU backend: a camera image in, the probability
/// that each pixel shows ground a person walks on (sidewalk, crosswalk) out.
#[derive(Debug)]
pub struct WalkableModel {
    net: WalkableNet,
    config: WalkableConfig,
    device: Device,
}

impl WalkableModel {
    /// A network of `config` with random weights drawn from `seed` (the start of training and
    /// tests; its masks mean nothing).
    pub fn random(config: WalkableConfig, seed: u64) -> Result<Self, WalkableError> {
        config.validate()?;
        let device = Device::flex();
        let net = {
            let _guard = SEEDED_INIT.lock().unwrap_or_else(|e| e.into_inner());
            device.seed(seed);
            let net = WalkableNet::init(&config, &device);
            // burn draws a parameter on its first use: draw them all now, while the seed is ours
            net.visit(&mut Materialise);
            net
        };
        Ok(WalkableModel { net, config, device })
    }

    /// Loads a weight file from memory (written by [`WalkableModel::to_bytes`]).
    pub fn from_bytes(bytes: impl Into<Vec<u8>>) -> Result<Self, WalkableError> {
        let device = Device::flex();
        let (net, config) = weights::from_bytes(bytes.into(), &device)?;
        Ok(WalkableModel { net, config, device })
    }

    /// Loads a weight file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, WalkableError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| WalkableError::Io { path: path.to_path_buf(), source })?;
        Self::from_bytes(bytes)
    }

    /// The trained network shipped inside the crate (`weights/walkable.bpk`, trained on simulated
    /// campus images; nothing is read from disk or the network).
    pub fn embedded() -> Result<Self, WalkableError> {
        Self::from_bytes(EMBEDDED_WEIGHTS)
    }

    /// The self-describing weight file.
    pub fn to_bytes(&self) -> Result<Vec<u8>, WalkableError> {
        weights::to_bytes(&self.net, &self.config, false)
    }

    /// The weight file with half-float tensors (how the embedded weights ship).
    pub fn to_bytes_half(&self) -> Result<Vec<u8>, WalkableError> {
        weights::to_bytes(&self.net, &self.config, true)
    }

    /// Writes the weight file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), WalkableError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_bytes()?).map_err(|source| WalkableError::Io { path: path.to_path_buf(), source })
    }

    /// The network's sizes.
    pub fn config(&self) -> &WalkableConfig {
        &self.config
    }

    /// Trainable parameters.
    pub fn parameter_count(&self) -> usize {
        self.net.num_params()
    }

    /// The walkable probability of every pixel of `image` (any size: it is resized to the
    /// network's input by area averaging).
    pub fn predict(&self, image: &RgbImage) -> Result<WalkableMask, WalkableError> {
        let input = network_input(image, &self.config)?;
        let (w, h) = (self.config.width, self.config.height);
        let x = Tensor::<4>::from_data(TensorData::new(input, [1, INPUT_CHANNELS, h, w]), &self.device);
        let logits = self.net.forward(x);
        let [_, _, oh, ow] = logits.dims();
        let prob: Vec<f32> = sigmoid(logits)
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| WalkableError::Weights(format!("reading the network's output: {e:?}")))?;
        Ok(WalkableMask::new(ow, oh, image.dimensions(), prob))
    }

    #[cfg(feature = "train")]
    pub(crate) fn from_parts(net: WalkableNet, config: WalkableConfig) -> Self {
        WalkableModel { net, config, device: Device::flex() }
    }
}

/// The network's input for one image, `[4, H, W]` row-major: R, G, B resized by area averaging,
/// scaled so that the image's mean brightness is the same for every exposure, standardised;
/// then the row's height in the image, -1 at the top to 1 at the bottom.
pub(crate) fn network_input(image: &RgbImage, config: &WalkableConfig) -> Result<Vec<f32>, WalkableError> {
    let (iw, ih) = image.dimensions();
    if iw == 0 || ih == 0 {
        return Err(WalkableError::Image { what: "camera image".into(), reason: "it has no pixel".into() });
    }
    let (w, h) = (config.width, config.height);
    let rgb = area_resize(image, w, h);
    let mean = rgb.iter().map(|p| 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]).sum::<f32>() / (w * h) as f32;
    // a black frame stays black rather than dividing by zero
    let gain = if mean > 1.0 { 0.45 / mean } else { 1.0 / 255.0 };
    let mut out = vec![0.0f32; INPUT_CHANNELS * w * h];
    for (i, p) in rgb.iter().enumerate() {
        for c in 0..3 {
            out[c * w * h + i] = ((p[c] * gain).min(1.5) - 0.45) / 0.25;
        }
        let row = i / w;
        out[3 * w * h + i] = (row as f32 + 0.5) / h as f32 * 2.0 - 1.0;
    }
    Ok(out)
}

/// Resizes by averaging each output pixel's block of input pixels (every input pixel whose
/// centre falls inside it; the nearest one when a block holds none, when enlarging).
pub(crate) fn area_resize(image: &RgbImage, w: usize, h: usize) -> Vec<[f32; 3]> {
    let (iw, ih) = (image.width() as usize, image.height() as usize);
    let mut sum = vec![[0.0f32; 3]; w * h];
    let mut count = vec![0u32; w * h];
    let raw = image.as_raw();
    for y in 0..ih {
        let oy = ((y * h) / ih).min(h - 1);
        for x in 0..iw {
            let ox = ((x * w) / iw).min(w - 1);
            let k = oy * w + ox;
            let p = &raw[(y * iw + x) * 3..(y * iw + x) * 3 + 3];
            sum[k][0] += f32::from(p[0]);
            sum[k][1] += f32::from(p[1]);
            sum[k][2] += f32::from(p[2]);
            count[k] += 1;
        }
    }
    (0..w * h)
        .map(|k| {
            if count[k] > 0 {
                let n = count[k] as f32;
                [sum[k][0] / n, sum[k][1] / n, sum[k][2] / n]
            } else {
                let (ox, oy) = (k % w, k / w);
                let p = image.get_pixel(((ox * iw) / w).min(iw - 1) as u32, ((oy * ih) / h).min(ih - 1) as u32);
                [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_resize_averages_blocks() {
        let img = RgbImage::from_fn(4, 2, |x, _| image::Rgb([if x < 2 { 0 } else { 200 }, 10, 20]));
        let out = area_resize(&img, 2, 1);
        assert_eq!(out, vec![[0.0, 10.0, 20.0], [200.0, 10.0, 20.0]]);
        let up = area_resize(&img, 8, 4);
        assert_eq!(up.len(), 32);
        assert_eq!(up[7], [200.0, 10.0, 20.0]);
    }

    #[test]
    fn input_ignores_exposure_and_refuses_empty_images() {
        let cfg = WalkableConfig::default();
        let dark = RgbImage::from_fn(64, 36, |x, y| image::Rgb([(x * 2) as u8, (y * 3) as u8, 40]));
        let bright = RgbImage::from_fn(64, 36, |x, y| image::Rgb([(x * 4) as u8, (y * 6) as u8, 80]));
        let (a, b) = (network_input(&dark, &cfg).unwrap(), network_input(&bright, &cfg).unwrap());
        let worst = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
        assert!(worst < 0.1, "exposure changed the input by {worst}");
        assert!(network_input(&RgbImage::new(0, 0), &cfg).is_err());
        let black = network_input(&RgbImage::new(8, 8), &cfg).unwrap();
        assert!(black.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn a_random_network_round_trips_through_its_weight_file() {
        let model = WalkableModel::random(WalkableConfig::default(), 3).unwrap();
        let img = RgbImage::from_fn(160, 90, |x, y| image::Rgb([x as u8, y as u8, 90]));
        let a = model.predict(&img).unwrap();
        let back = WalkableModel::from_bytes(model.to_bytes().unwrap()).unwrap();
        let b = back.predict(&img).unwrap();
        assert_eq!(a.grid_size(), (64, 36));
        assert_eq!(a.image_size(), (160, 90));
        assert!(a.values().iter().zip(b.values()).all(|(p, q)| (p - q).abs() < 1e-5));
        assert!(WalkableModel::from_bytes(vec![1, 2, 3]).is_err());
        assert!(WalkableModel::random(WalkableConfig { width: 30, ..WalkableConfig::default() }, 0).is_err());
    }
}
