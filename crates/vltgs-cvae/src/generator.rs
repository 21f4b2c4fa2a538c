//! The public inference API: no burn type crosses it.

use std::path::Path;
use std::sync::Mutex;

use burn::module::{ModuleVisitor, Param};
use burn::prelude::*;
use vltgs_core::{Path2, PointCloud, Twist2};

use crate::config::MtgConfig;
use crate::model::{Mtg, unfold_conv1};
use crate::{CvaeError, weights};
use vltgs_core::{RangeImage, RangeImageConfig};

/// burn's flex backend seeds one process-wide generator: hold this while seeding and drawing so
/// that two seeded builds on different threads cannot interleave their draws.
/// The shipped weights (see [`Generator::embedded`]).
const EMBEDDED_WEIGHTS: &[u8] = include_bytes!("../weights/mtg-small.bpk");

static SEEDED_INIT: Mutex<()> = Mutex::new(());

/// Reads every float parameter once, which makes burn draw its lazy initial values.
struct Materialise;

impl ModuleVisitor for Materialise {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// What the network sees of the LiDAR: raw scans (projected with the generator's
/// [`RangeImageConfig`]) or a ready range image.
#[derive(Debug, Clone, Copy)]
pub enum LidarInput<'a> {
    /// Consecutive scans, oldest first, exactly [`MtgConfig::scans`] of them.
    Scans(&'a [PointCloud]),
    /// A `scans x rows x columns` range image.
    Image(&'a RangeImage),
}

impl<'a> From<&'a [PointCloud]> for LidarInput<'a> {
    fn from(scans: &'a [PointCloud]) -> Self {
        LidarInput::Scans(scans)
    }
}

impl<'a, const N: usize> From<&'a [PointCloud; N]> for LidarInput<'a> {
    fn from(scans: &'a [PointCloud; N]) -> Self {
        LidarInput::Scans(scans)
    }
}

impl<'a> From<&'a Vec<PointCloud>> for LidarInput<'a> {
    fn from(scans: &'a Vec<PointCloud>) -> Self {
        LidarInput::Scans(scans)
    }
}

impl<'a> From<&'a RangeImage> for LidarInput<'a> {
    fn from(image: &'a RangeImage) -> Self {
        LidarInput::Image(image)
    }
}

/// The MTG trajectory generator on burn's `flex` CPU backend: LiDAR scans and the recent
/// velocities in, `K` candidate paths out (robot frame, REP-103, metres, origin excluded).
/// Inference uses `z_k = μ`, so the same input always gives the same paths.
#[derive(Debug)]
pub struct Generator {
    model: Mtg,
    config: MtgConfig,
    projection: RangeImageConfig,
    device: Device,
}

impl Generator {
    /// A network of `config` with random weights drawn from `seed` (the start of training, tests
    /// and benchmarks; its paths mean nothing).
    pub fn random(config: MtgConfig, seed: u64) -> Result<Self, CvaeError> {
        config.validate()?;
        let device = Device::flex();
        let model = {
            let _guard = SEEDED_INIT.lock().unwrap_or_else(|e| e.into_inner());
            device.seed(seed);
            let model = Mtg::init(&config, &device);
            // burn draws a parameter lazily, on its first use: draw them all now, in module
            // order, while the seed is ours.
            model.visit(&mut Materialise);
            model
        };
        Ok(Self::assemble(model, config, device))
    }

    fn assemble(model: Mtg, config: MtgConfig, device: Device) -> Self {
        let projection = RangeImageConfig { rows: config.rows, columns: config.columns, ..RangeImageConfig::vlp16() };
        Self { model: model.valid(), config, projection, device }
    }

    /// Loads a weight file written by [`Generator::save`] / [`Generator::to_bytes`]. The network's
    /// configuration comes from the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, CvaeError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| CvaeError::Io { path: path.to_path_buf(), source })?;
        Self::from_bytes(bytes)
    }

    /// Loads a weight file from memory.
    pub fn from_bytes(bytes: impl Into<Vec<u8>>) -> Result<Self, CvaeError> {
        let device = Device::flex();
        let (model, config) = weights::from_bytes(bytes.into(), &device)?;
        Ok(Self::assemble(model, config, device))
    }

    /// The trained `small` network shipped inside the crate (`weights/mtg-small.bpk`, trained on
    /// simulated campus data; `docs/TRAINING.md` says how, and how well it does). Nothing is read
    /// from disk or the network.
    pub fn embedded() -> Result<Self, CvaeError> {
        Self::from_bytes(EMBEDDED_WEIGHTS)
    }

    /// Loads a weight file and checks that it was made for `expected`.
    pub fn from_bytes_for(bytes: impl Into<Vec<u8>>, expected: &MtgConfig) -> Result<Self, CvaeError> {
        let generator = Self::from_bytes(bytes)?;
        if generator.config != *expected {
            return Err(CvaeError::ConfigMismatch(format!(
                "file holds {}, expected {}",
                serde_json::to_string(&generator.config).unwrap_or_default(),
                serde_json::to_string(expected).unwrap_or_default()
            )));
        }
        Ok(generator)
    }

    /// Imports the authors' PyTorch checkpoint (see [`crate::PYTORCH_NAME_MAP`]) into a network of
    /// `config`; `top_level_key` names the dict entry holding the `state_dict`, if any (the
    /// authors' trainer stores it under `"model"`).
    #[cfg(feature = "pytorch")]
    pub fn from_pytorch(
        path: impl AsRef<Path>,
        config: MtgConfig,
        top_level_key: Option<&str>,
    ) -> Result<Self, CvaeError> {
        let device = Device::flex();
        let model = weights::from_pytorch(path.as_ref(), top_level_key, &config, &device)?;
        Ok(Self::assemble(model, config, device))
    }

    /// Sets the decoder's last bias so that, before training, each step moves `step_m` metres
    /// straight ahead (cumulative networks; the trainer's prior, see `train::TrainConfig`).
    #[cfg(feature = "train")]
    pub(crate) fn with_forward_step_prior(mut self, step_m: f64) -> Self {
        let b = (step_m.clamp(-0.95, 0.95)).atanh() as f32;
        let bias = Tensor::<1>::from_data(TensorData::new(vec![b, 0.0], [2]), &self.device);
        let lin = &mut self.model.decoder.step3;
        lin.bias = Some(burn::module::Param::from_tensor(bias));
        self
    }

    /// The self-describing weight file (burnpack with the configuration and format version).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CvaeError> {
        weights::to_bytes(&self.model, &self.config)
    }

    /// The weight file with the tensors stored as half floats: half the size, read back as
    /// `f32` by [`Generator::from_bytes`] (how the embedded weights ship).
    pub fn to_bytes_half(&self) -> Result<Vec<u8>, CvaeError> {
        weights::to_bytes_with(&self.model, &self.config, true)
    }

    /// Writes the weight file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), CvaeError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_bytes()?).map_err(|source| CvaeError::Io { path: path.to_path_buf(), source })
    }

    /// The network's sizes.
    pub fn config(&self) -> &MtgConfig {
        &self.config
    }

    /// Trainable parameters of the loaded network.
    pub fn parameter_count(&self) -> usize {
        self.model.num_params()
    }

    /// How scans are projected (rows and columns follow the network).
    pub fn range_image_config(&self) -> &RangeImageConfig {
        &self.projection
    }

    /// Changes the projection's field of view, range limit or elevations; rows and columns must
    /// stay the network's.
    pub fn with_range_image_config(mut self, projection: RangeImageConfig) -> Result<Self, CvaeError> {
        projection.validate()?;
        for (what, expected, got) in
            [("rows", self.config.rows, projection.rows), ("columns", self.config.columns, projection.columns)]
        {
            if expected != got {
                return Err(CvaeError::RangeImageShape { what, expected, got });
            }
        }
        self.projection = projection;
        Ok(self)
    }

    /// Projects exactly [`MtgConfig::scans`] consecutive scans (oldest first) into the network's
    /// range image.
    pub fn range_image(&self, scans: &[PointCloud]) -> Result<RangeImage, CvaeError> {
        if scans.len() != self.config.scans {
            return Err(CvaeError::ScanCount { expected: self.config.scans, got: scans.len() });
        }
        Ok(RangeImage::from_scans(scans, &self.projection)?)
    }

    /// The `K` candidate paths for one frame. `velocities` are the last
    /// [`MtgConfig::velocity_samples`] measured twists, oldest first.
    pub fn generate<'a>(
        &self,
        lidar: impl Into<LidarInput<'a>>,
        velocities: &[Twist2],
    ) -> Result<Vec<Path2>, CvaeError> {
        let owned;
        let image = match lidar.into() {
            LidarInput::Scans(scans) => {
                owned = self.range_image(scans)?;
                &owned
            }
            LidarInput::Image(image) => image,
        };
        let mut paths = self.generate_batch(std::slice::from_ref(image), &[velocities])?;
        Ok(paths.pop().unwrap_or_default())
    }

    /// The `K` paths of each of several frames in one pass (frame `i` = `images[i]` with
    /// `velocities[i]`).
    pub fn generate_batch(
        &self,
        images: &[RangeImage],
        velocities: &[&[Twist2]],
    ) -> Result<Vec<Vec<Path2>>, CvaeError> {
        if images.len() != velocities.len() || images.is_empty() {
            return Err(CvaeError::BatchMismatch { frames: images.len(), velocities: velocities.len() });
        }
        let cfg = &self.config;
        let mut pixels = Vec::with_capacity(images.len() * images[0].data().len());
        for image in images {
            self.check_image(image)?;
            pixels.extend_from_slice(image.data());
        }
        let mut vel = Vec::with_capacity(images.len() * 2 * cfg.velocity_samples);
        for history in velocities {
            vel.extend(self.velocity_row(history)?);
        }
        let b = images.len();
        let (patches, size) = unfold_conv1(&cfg.network_input(&pixels), b, cfg.scans, cfg.rows, cfg.columns);
        let rows = patches.len() / (b * size[0] * size[1]);
        let patches = Tensor::<3>::from_data(TensorData::new(patches, [b, rows, size[0] * size[1]]), &self.device);
        let vel = Tensor::<2>::from_data(TensorData::new(vel, [b, 2 * cfg.velocity_samples]), &self.device);
        let out = self.model.infer_unfolded(patches, size, vel, &mut |_| {});
        let xy: Vec<f32> = out
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| CvaeError::Weights(format!("reading the network output: {e:?}")))?;
        let (k, n) = (cfg.paths, cfg.waypoints);
        let mut frames = Vec::with_capacity(b);
        for frame in xy.chunks_exact(k * n * 2) {
            let mut paths = Vec::with_capacity(k);
            for (path, coords) in frame.chunks_exact(n * 2).enumerate() {
                let pts: Vec<(f64, f64)> = coords.chunks_exact(2).map(|p| (f64::from(p[0]), f64::from(p[1]))).collect();
                if let Some(step) = pts.iter().position(|(x, y)| !(x.is_finite() && y.is_finite())) {
                    return Err(CvaeError::NonFiniteOutput { path, step });
                }
                paths.push(Path2::from_xy(&pts).map_err(|_| CvaeError::NonFiniteOutput { path, step: 0 })?);
            }
            frames.push(paths);
        }
        Ok(frames)
    }

    fn check_image(&self, image: &RangeImage) -> Result<(), CvaeError> {
        let cfg = &self.config;
        for (what, expected, got) in [
            ("channels", cfg.scans, image.channels()),
            ("rows", cfg.rows, image.rows()),
            ("columns", cfg.columns, image.columns()),
        ] {
            if expected != got {
                if what == "channels" {
                    return Err(CvaeError::ScanCount { expected, got });
                }
                return Err(CvaeError::RangeImageShape { what, expected, got });
            }
        }
        Ok(())
    }

    fn velocity_row(&self, history: &[Twist2]) -> Result<Vec<f32>, CvaeError> {
        let expected = self.config.velocity_samples;
        if history.len() != expected {
            return Err(CvaeError::VelocityCount { expected, got: history.len() });
        }
        let mut row = Vec::with_capacity(2 * expected);
        for (index, t) in history.iter().enumerate() {
            if !t.is_finite() {
                return Err(CvaeError::NonFiniteVelocity { index, v: t.v, omega: t.omega });
            }
            row.extend([t.v as f32, t.omega as f32]);
        }
        Ok(row)
    }

    /// The decoder alone on `batch` fixed inputs (context and code of ones, scaled), for the
    /// benchmark: `[batch, N, 2]` values flattened.
    #[cfg(feature = "bench")]
    pub fn bench_decoder(&self, batch: usize) -> Vec<f32> {
        let cfg = &self.config;
        let context = Tensor::<2>::ones([batch, cfg.encoder_out], &self.device).mul_scalar(0.1);
        let code = Tensor::<2>::ones([batch, cfg.latent], &self.device).mul_scalar(0.1);
        self.model.decoder.forward(context, code).into_data().try_into_vec::<f32>().unwrap_or_default()
    }

    /// Wall time of each stage of one frame's inference, milliseconds, in order (for
    /// `examples/profile_stages`): the pass [`Generator::generate`] runs, timed between stages.
    /// The backend runs eagerly on the CPU, so each stage's time is its own; the last stage
    /// includes reading the waypoints back.
    #[cfg(feature = "bench")]
    pub fn profile_stages(
        &self,
        image: &RangeImage,
        velocities: &[Twist2],
    ) -> Result<Vec<(&'static str, f64)>, CvaeError> {
        let cfg = &self.config;
        let mut out = Vec::new();
        let mut t = std::time::Instant::now();
        let vel = self.velocity_row(velocities)?;
        let (patches, size) = unfold_conv1(&cfg.network_input(image.data()), 1, cfg.scans, cfg.rows, cfg.columns);
        let rows = patches.len() / (size[0] * size[1]);
        let patches = Tensor::<3>::from_data(TensorData::new(patches, [1, rows, size[0] * size[1]]), &self.device);
        let vel = Tensor::<2>::from_data(TensorData::new(vel, [1, 2 * cfg.velocity_samples]), &self.device);
        let mut lap = |name: &'static str| {
            out.push((name, t.elapsed().as_secs_f64() * 1e3));
            t = std::time::Instant::now();
        };
        lap("unfold and upload");
        let waypoints = self.model.infer_unfolded(patches, size, vel, &mut lap);
        let _ = waypoints.into_data();
        lap("read back");
        Ok(out)
    }
}
