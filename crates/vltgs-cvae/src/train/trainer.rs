//! The training loop's state: the network on burn's autodiff flex backend, Adam, the schedule,
//! checkpoints.

use burn::module::Module;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::grad_clipping::GradientClippingConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::Bytes;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::field::DistanceField;
use super::loss::{LossWeights, Matching, WaypointTerms, waypoint_losses_with, xy};
use super::sample::TrainingSample;
use crate::config::MtgConfig;
use crate::model::{Mtg, unfold_conv1};
use crate::{CvaeError, Generator, weights};

/// How to train.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainConfig {
    /// The network.
    pub model: MtgConfig,
    /// Frames per step.
    pub batch_size: usize,
    /// Adam's initial learning rate.
    pub learning_rate: f64,
    /// Adam's weight decay (MTG: 1e-6).
    pub weight_decay: f64,
    /// The learning rate is multiplied by this every [`TrainConfig::lr_decay_every`] epochs.
    pub lr_decay: f64,
    /// Epochs between decays.
    pub lr_decay_every: usize,
    /// Before training, bias the decoder so that each step moves this far straight ahead
    /// (metres; about the ground-truth paths' mean step). Starting from a straight 10 m path
    /// instead of a random ~1 m scribble keeps the traversability term, which any short path near
    /// the robot satisfies, from shrinking the paths before coverage can stretch them.
    pub forward_step_prior_m: Option<f64>,
    /// Scale of the latent noise `ε` in `z = μ + σ ε` during training (1 = the CVAE as
    /// published; inference always uses `z = μ`).
    pub latent_noise: f64,
    /// Epochs at the start that assign ground-truth paths to generated paths by bearing sector
    /// ([`Matching::Sectors`] over the dataset's target bearings, ±90°) before MTG's nearest matching takes over.
    pub sector_epochs: usize,
    /// Clip the gradient's global norm to this (the waypoint terms are weighted up to 1e5).
    pub grad_clip_norm: Option<f64>,
    /// Loss weights.
    pub weights: LossWeights,
    /// Seeds the initial weights, the epoch shuffles and the latent noise.
    pub seed: u64,
}

impl TrainConfig {
    /// The defaults for a network: batch 16, Adam 1e-4 with weight decay 1e-6, x0.95 every 2
    /// epochs (MTG's schedule), gradient norm clipped to 1000, MTG's loss weights.
    pub fn new(model: MtgConfig) -> Self {
        Self {
            model,
            batch_size: 16,
            learning_rate: 1e-4,
            weight_decay: 1e-6,
            lr_decay: 0.95,
            lr_decay_every: 2,
            forward_step_prior_m: Some(0.65),
            latent_noise: 1.0,
            sector_epochs: 0,
            grad_clip_norm: Some(1000.0),
            weights: LossWeights::default(),
            seed: 0,
        }
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), CvaeError> {
        self.model.validate()?;
        let bad = |what: &'static str, expected: &'static str, value: f64| {
            Err(CvaeError::Parameter { what, expected, value })
        };
        if self.batch_size == 0 {
            return bad("batch size", "at least 1", 0.0);
        }
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return bad("learning rate", "finite and > 0", self.learning_rate);
        }
        if !(self.lr_decay > 0.0 && self.lr_decay <= 1.0) {
            return bad("learning-rate decay", "in (0, 1]", self.lr_decay);
        }
        if self.lr_decay_every == 0 {
            return bad("epochs between learning-rate decays", "at least 1", 0.0);
        }
        if !(self.weight_decay >= 0.0 && self.weight_decay.is_finite()) {
            return bad("weight decay", "finite and >= 0", self.weight_decay);
        }
        self.weights.validate()
    }
}

/// The losses of one step (or their mean over an epoch), unweighted, and the weighted total.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LossReport {
    /// Weighted total.
    pub total: f64,
    /// VAE KL (mean over the latent).
    pub vae_kl: f64,
    /// DLow KL (mean over the latent and paths).
    pub dlow_kl: f64,
    /// The waypoint terms (mean over the frames).
    pub waypoints: WaypointTerms,
}

impl LossReport {
    /// Accumulates `other` with weight `w` (for running means).
    pub fn add_scaled(&mut self, other: &LossReport, w: f64) {
        self.total += w * other.total;
        self.vae_kl += w * other.vae_kl;
        self.dlow_kl += w * other.dlow_kl;
        let (a, b) = (&mut self.waypoints, &other.waypoints);
        a.coverage_mean += w * b.coverage_mean;
        a.coverage_max += w * b.coverage_max;
        a.end_mean += w * b.end_mean;
        a.end_max += w * b.end_max;
        a.traversability_mean += w * b.traversability_mean;
        a.traversability_max += w * b.traversability_max;
        a.diversity += w * b.diversity;
        a.contact += w * b.contact;
        a.unmatched += w * b.unmatched;
        a.repair += w * b.repair;
    }
}

/// Where a run stands, stored in checkpoints.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainState {
    /// The configuration the run was started with.
    pub config: TrainConfig,
    /// Completed epochs.
    pub epoch: usize,
    /// Completed steps.
    pub step: u64,
}

/// A resumable snapshot: network, optimizer moments and schedule position.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// The network (a weight file, loadable by [`Generator::from_bytes`]).
    pub model: Vec<u8>,
    /// Adam's state (burnpack).
    pub optimizer: Vec<u8>,
    /// The schedule position.
    pub state: TrainState,
}

/// A training run in memory.
pub struct Trainer {
    model: Mtg,
    optimizer: ModuleOptimizer,
    state: TrainState,
    device: Device,
}

impl std::fmt::Debug for Trainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer").field("state", &self.state).finish_non_exhaustive()
    }
}

fn optimizer(config: &TrainConfig) -> ModuleOptimizer {
    let mut adam = AdamConfig::new().with_weight_decay(Some(WeightDecayConfig::new(config.weight_decay as f32)));
    if let Some(norm) = config.grad_clip_norm {
        adam = adam.with_grad_clipping(Some(GradientClippingConfig::Norm(norm as f32)));
    }
    adam.init()
}

impl Trainer {
    /// A fresh run: the network initialised from `config.seed` exactly as
    /// [`Generator::random`] does.
    pub fn new(config: TrainConfig) -> Result<Self, CvaeError> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let mut init = Generator::random(config.model.clone(), config.seed)?;
        if let (Some(step), true) = (config.forward_step_prior_m, config.model.cumulative) {
            init = init.with_forward_step_prior(step);
        }
        let bytes = init.to_bytes()?;
        let (model, _) = weights::from_bytes(bytes, &device)?;
        Ok(Self { model, optimizer: optimizer(&config), state: TrainState { config, epoch: 0, step: 0 }, device })
    }

    /// Continues a run from a checkpoint.
    pub fn resume(checkpoint: &Checkpoint) -> Result<Self, CvaeError> {
        let config = checkpoint.state.config.clone();
        config.validate()?;
        let device = Device::flex().autodiff();
        let (model, stored) = weights::from_bytes(checkpoint.model.clone(), &device)?;
        if stored != config.model {
            return Err(CvaeError::ConfigMismatch("checkpoint network differs from its training configuration".into()));
        }
        let optimizer = optimizer(&config)
            .from_bytes(Bytes::from_bytes_vec(checkpoint.optimizer.clone()))
            .map_err(|e| CvaeError::Training(format!("restoring the optimizer state: {e}")))?;
        Ok(Self { model, optimizer, state: checkpoint.state.clone(), device })
    }

    /// The run's position and configuration.
    pub fn state(&self) -> &TrainState {
        &self.state
    }

    /// The learning rate of the current epoch.
    pub fn learning_rate(&self) -> f64 {
        let c = &self.state.config;
        c.learning_rate * c.lr_decay.powi((self.state.epoch / c.lr_decay_every) as i32)
    }

    /// The order in which this epoch visits `n` samples (deterministic from the seed and epoch).
    pub fn epoch_order(&self, n: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..n).collect();
        let mut rng =
            ChaCha8Rng::seed_from_u64(self.state.config.seed ^ (self.state.epoch as u64).wrapping_mul(0x9E37_79B9));
        order.shuffle(&mut rng);
        order
    }

    /// Marks the epoch as complete (advances the learning-rate schedule).
    pub fn finish_epoch(&mut self) {
        self.state.epoch += 1;
    }

    /// One optimisation step on a batch; `fields[i]` is [`DistanceField::from_map`] of
    /// `samples[i].map` (precomputed once per dataset).
    pub fn step(&mut self, samples: &[&TrainingSample], fields: &[&DistanceField]) -> Result<LossReport, CvaeError> {
        let cfg = self.state.config.model.clone();
        let weights = self.state.config.weights;
        if samples.is_empty() || samples.len() != fields.len() {
            return Err(CvaeError::BatchMismatch { frames: samples.len(), velocities: fields.len() });
        }
        let b = samples.len();
        let (patches, size, vel) = batch_inputs(&cfg, samples)?;
        let rows = patches.len() / (b * size[0] * size[1]);
        let patches = Tensor::<3>::from_data(TensorData::new(patches, [b, rows, size[0] * size[1]]), &self.device);
        let vel = Tensor::<2>::from_data(TensorData::new(vel, [b, 2 * cfg.velocity_samples]), &self.device);
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.state.config.seed.wrapping_add(0xC0FFEE).wrapping_add(self.state.step.wrapping_mul(0x2545_F491)),
        );
        let scale = self.state.config.latent_noise as f32;
        let noise: Vec<f32> = (0..b * cfg.paths * cfg.latent)
            .map(|_| {
                let e: f32 = StandardNormal.sample(&mut rng);
                scale * e
            })
            .collect();
        let noise = Tensor::<3>::from_data(TensorData::new(noise, [b, cfg.paths, cfg.latent]), &self.device);

        let out = self.model.forward_unfolded(patches, size, vel, Some(noise));
        let (k, n) = (cfg.paths, cfg.waypoints);
        let values: Vec<f32> = out
            .waypoints
            .clone()
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| CvaeError::Training(format!("reading the waypoints: {e:?}")))?;
        if values.iter().any(|v| !v.is_finite()) {
            return Err(CvaeError::Training(format!(
                "non-finite waypoints at step {}: training diverged",
                self.state.step
            )));
        }
        let matching = if self.state.epoch < self.state.config.sector_epochs {
            Matching::Sectors { half_angle: super::dataset::DatasetSpec::default().target_bearing }
        } else {
            Matching::Nearest
        };
        let mut grad = vec![0.0f32; values.len()];
        let mut report = LossReport::default();
        for (i, sample) in samples.iter().enumerate() {
            let frame = &values[i * k * n * 2..(i + 1) * k * n * 2];
            let generated: Vec<Vec<[f64; 2]>> = frame
                .chunks_exact(n * 2)
                .map(|p| p.chunks_exact(2).map(|q| [f64::from(q[0]), f64::from(q[1])]).collect())
                .collect();
            let truth: Vec<Vec<[f64; 2]>> = sample.paths.iter().map(xy).collect();
            let (terms, g) = waypoint_losses_with(&generated, &truth, fields[i], &weights, matching);
            let mut one = LossReport { waypoints: terms, ..LossReport::default() };
            one.total = terms.weighted(&weights);
            report.add_scaled(&one, 1.0 / b as f64);
            for (kk, path) in g.iter().enumerate() {
                for (j, gj) in path.iter().enumerate() {
                    let at = ((i * k + kk) * n + j) * 2;
                    grad[at] = (gj[0] / b as f64) as f32;
                    grad[at + 1] = (gj[1] / b as f64) as f32;
                }
            }
        }
        let grad = Tensor::<4>::from_data(TensorData::new(grad, [b, k, n, 2]), &self.device);
        let surrogate = (out.waypoints * grad).sum();

        let (mu, logvar, a, bb) = (out.mu, out.logvar, out.a, out.b);
        let vae_kl = (logvar.clone().exp() + mu.powi_scalar(2) - logvar - 1.0).mean().mul_scalar(0.5);
        let a2 = a.powi_scalar(2);
        let dlow_kl = (a2.clone() + bb.powi_scalar(2) - a2.clamp_min(1e-8).log() - 1.0).mean().mul_scalar(0.5);
        let loss = surrogate + vae_kl.clone().mul_scalar(weights.vae_kl) + dlow_kl.clone().mul_scalar(weights.dlow_kl);
        report.vae_kl = f64::from(vae_kl.into_scalar::<f32>());
        report.dlow_kl = f64::from(dlow_kl.into_scalar::<f32>());
        report.total += weights.vae_kl * report.vae_kl + weights.dlow_kl * report.dlow_kl;
        if !report.total.is_finite() {
            return Err(CvaeError::Training(format!("non-finite loss at step {}: training diverged", self.state.step)));
        }

        let grads = GradientsParams::from_grads(loss.backward(), &self.model);
        let lr = self.learning_rate();
        let model = self.model.clone();
        self.model = self.optimizer.step(lr, model, grads);
        self.state.step += 1;
        Ok(report)
    }

    /// A snapshot to resume from.
    pub fn checkpoint(&self) -> Result<Checkpoint, CvaeError> {
        let model = weights::to_bytes(&self.model.clone().valid(), &self.state.config.model)?;
        let optimizer = self
            .optimizer
            .into_bytes()
            .map_err(|e| CvaeError::Training(format!("saving the optimizer state: {e}")))?
            .to_vec();
        Ok(Checkpoint { model, optimizer, state: self.state.clone() })
    }

    /// The network as trained so far, as an inference [`Generator`].
    pub fn generator(&self) -> Result<Generator, CvaeError> {
        Generator::from_bytes(weights::to_bytes(&self.model.clone().valid(), &self.state.config.model)?)
    }
}

/// The first convolution's patches, their `(h, w)`, and the velocity rows of a batch.
type BatchInputs = (Vec<f32>, [usize; 2], Vec<f32>);

/// Patches of the first convolution and the velocity rows of a batch.
fn batch_inputs(cfg: &MtgConfig, samples: &[&TrainingSample]) -> Result<BatchInputs, CvaeError> {
    let mut pixels = Vec::with_capacity(samples.len() * cfg.scans * cfg.rows * cfg.columns);
    let mut vel = Vec::with_capacity(samples.len() * 2 * cfg.velocity_samples);
    for (i, s) in samples.iter().enumerate() {
        let img = &s.image;
        if (img.channels(), img.rows(), img.columns()) != (cfg.scans, cfg.rows, cfg.columns) {
            return Err(CvaeError::Dataset(format!(
                "sample {i} ({} seed {}) has a {}x{}x{} range image, the network takes {}x{}x{}",
                s.source.scenario,
                s.source.seed,
                img.channels(),
                img.rows(),
                img.columns(),
                cfg.scans,
                cfg.rows,
                cfg.columns
            )));
        }
        if s.velocities.len() != cfg.velocity_samples {
            return Err(CvaeError::Dataset(format!(
                "sample {i} has {} velocity samples, the network takes {}",
                s.velocities.len(),
                cfg.velocity_samples
            )));
        }
        if let Some(p) = s.paths.iter().find(|p| p.len() != cfg.waypoints) {
            return Err(CvaeError::Dataset(format!(
                "sample {i} has a ground-truth path of {} waypoints, the network makes {}",
                p.len(),
                cfg.waypoints
            )));
        }
        pixels.extend_from_slice(img.data());
        for t in &s.velocities {
            vel.extend([t.v as f32, t.omega as f32]);
        }
    }
    let (patches, size) = unfold_conv1(&cfg.network_input(&pixels), samples.len(), cfg.scans, cfg.rows, cfg.columns);
    Ok((patches, size, vel))
}
