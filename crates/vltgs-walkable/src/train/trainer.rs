//! The training loop's state: the network on burn's autodiff flex backend, Adam, checkpoints.

use std::path::Path;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::Bytes;
use burn::tensor::activation::log_sigmoid;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use vltgs_sim::is_walkable_label;

use super::augment::Augment;
use super::dataset::LabelledFrame;
use crate::config::WalkableConfig;
use crate::error::in_range;
use crate::model::network_input;
use crate::net::INPUT_CHANNELS;
use crate::{WalkableError, WalkableModel, weights};

/// How to train.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainConfig {
    /// The network.
    pub model: WalkableConfig,
    /// Frames per step.
    pub batch_size: usize,
    /// Adam's initial learning rate.
    pub learning_rate: f64,
    /// The learning rate is multiplied by this after every epoch.
    pub lr_decay: f64,
    /// Domain randomisation of the training images.
    pub augment: Augment,
    /// Seeds the initial weights, the epoch shuffles and the augmentation.
    pub seed: u64,
}

impl TrainConfig {
    /// Batch 16, Adam 2e-3 decaying x0.85 per epoch, the default augmentation.
    pub fn new(model: WalkableConfig) -> Self {
        TrainConfig { model, batch_size: 16, learning_rate: 2e-3, lr_decay: 0.85, augment: Augment::default(), seed: 0 }
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), WalkableError> {
        self.model.validate()?;
        in_range("batch size", "in [1, 1024]", self.batch_size as f64, 1.0, 1024.0)?;
        in_range("learning rate", "in (0, 1]", self.learning_rate, 1e-12, 1.0)?;
        in_range("learning-rate decay", "in (0, 1]", self.lr_decay, 1e-6, 1.0)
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
    /// The network (a weight file, loadable by [`WalkableModel::from_bytes`]).
    pub model: Vec<u8>,
    /// Adam's state (burnpack).
    pub optimizer: Vec<u8>,
    /// The schedule position.
    pub state: TrainState,
}

impl Checkpoint {
    /// Writes `model.bpk`, `optimizer.bpk` and `state.json` into `dir` (created if missing).
    pub fn save(&self, dir: &Path) -> Result<(), WalkableError> {
        let io = |path: &Path, source| WalkableError::Io { path: path.to_path_buf(), source };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let json = serde_json::to_string_pretty(&self.state).map_err(|e| WalkableError::Config(e.to_string()))?;
        for (name, bytes) in
            [("model.bpk", &self.model[..]), ("optimizer.bpk", &self.optimizer[..]), ("state.json", json.as_bytes())]
        {
            let path = dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
        }
        Ok(())
    }

    /// Reads a checkpoint written by [`Checkpoint::save`].
    pub fn load(dir: &Path) -> Result<Self, WalkableError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|source| WalkableError::Io { path, source })
        };
        let state: TrainState = serde_json::from_slice(&read("state.json")?)
            .map_err(|e| WalkableError::Config(format!("{}: {e}", dir.join("state.json").display())))?;
        Ok(Checkpoint { model: read("model.bpk")?, optimizer: read("optimizer.bpk")?, state })
    }
}

/// A training run in memory.
pub struct Trainer {
    net: crate::net::WalkableNet,
    optimizer: ModuleOptimizer,
    state: TrainState,
    device: Device,
}

impl std::fmt::Debug for Trainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer").field("state", &self.state).finish_non_exhaustive()
    }
}

impl Trainer {
    /// A fresh run from weights drawn from `config.seed`.
    pub fn new(config: TrainConfig) -> Result<Self, WalkableError> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let init = WalkableModel::random(config.model.clone(), config.seed)?;
        let (net, _) = weights::from_bytes(init.to_bytes()?, &device)?;
        Ok(Trainer {
            net,
            optimizer: AdamConfig::new().init(),
            state: TrainState { config, epoch: 0, step: 0 },
            device,
        })
    }

    /// Continues a run from a checkpoint.
    pub fn resume(checkpoint: &Checkpoint) -> Result<Self, WalkableError> {
        let config = checkpoint.state.config.clone();
        config.validate()?;
        let device = Device::flex().autodiff();
        let (net, stored) = weights::from_bytes(checkpoint.model.clone(), &device)?;
        if stored != config.model {
            return Err(WalkableError::Training("the checkpoint's network differs from its configuration".into()));
        }
        let optimizer = AdamConfig::new()
            .init()
            .from_bytes(Bytes::from_bytes_vec(checkpoint.optimizer.clone()))
            .map_err(|e| WalkableError::Training(format!("restoring the optimizer state: {e}")))?;
        Ok(Trainer { net, optimizer, state: checkpoint.state.clone(), device })
    }

    /// The run's position and configuration.
    pub fn state(&self) -> &TrainState {
        &self.state
    }

    /// The learning rate of the current epoch.
    pub fn learning_rate(&self) -> f64 {
        let c = &self.state.config;
        c.learning_rate * c.lr_decay.powi(self.state.epoch as i32)
    }

    /// The order in which this epoch visits `n` frames (deterministic from the seed and epoch).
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

    /// One optimisation step on a batch (augmented afresh from the seed and the step number);
    /// returns the batch's mean binary cross-entropy.
    pub fn step(&mut self, frames: &[&LabelledFrame]) -> Result<f64, WalkableError> {
        if frames.is_empty() {
            return Err(WalkableError::Training("an empty batch".into()));
        }
        let cfg = self.state.config.model.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.state.config.seed.wrapping_add(0xA11CE).wrapping_add(self.state.step.wrapping_mul(0x2545_F491)),
        );
        let (w, h) = (cfg.width, cfg.height);
        let (ow, oh) = cfg.output_size();
        let mut inputs = Vec::with_capacity(frames.len() * INPUT_CHANNELS * w * h);
        let mut targets = Vec::with_capacity(frames.len() * ow * oh);
        for f in frames {
            let (image, mirrored) = self.state.config.augment.apply(&f.image, &mut rng);
            inputs.extend(network_input(&image, &cfg)?);
            targets.extend(cell_targets(f, ow, oh, mirrored));
        }
        let b = frames.len();
        let x = Tensor::<4>::from_data(TensorData::new(inputs, [b, INPUT_CHANNELS, h, w]), &self.device);
        let y = Tensor::<4>::from_data(TensorData::new(targets, [b, 1, oh, ow]), &self.device);
        let z = self.net.forward(x);
        // binary cross-entropy with logits: -(y log σ(z) + (1 - y) log σ(-z))
        let loss = (y.clone() * log_sigmoid(z.clone()) + (y.neg() + 1.0) * log_sigmoid(z.neg())).mean().neg();
        let value = f64::from(loss.clone().into_scalar::<f32>());
        if !value.is_finite() {
            return Err(WalkableError::Training(format!(
                "non-finite loss at step {}: training diverged",
                self.state.step
            )));
        }
        let grads = GradientsParams::from_grads(loss.backward(), &self.net);
        let lr = self.learning_rate();
        let net = self.net.clone();
        self.net = self.optimizer.step(lr, net, grads);
        self.state.step += 1;
        Ok(value)
    }

    /// A snapshot to resume from.
    pub fn checkpoint(&self) -> Result<Checkpoint, WalkableError> {
        let model = weights::to_bytes(&self.net.clone().valid(), &self.state.config.model, false)?;
        let optimizer = self
            .optimizer
            .into_bytes()
            .map_err(|e| WalkableError::Training(format!("saving the optimizer state: {e}")))?
            .to_vec();
        Ok(Checkpoint { model, optimizer, state: self.state.clone() })
    }

    /// The network as trained so far, for inference.
    pub fn model(&self) -> WalkableModel {
        WalkableModel::from_parts(self.net.clone().valid(), self.state.config.model.clone())
    }
}

/// The walkable share of each output cell (`ow` x `oh` over the label image), mirrored
/// left-right when the image was.
pub(crate) fn cell_targets(frame: &LabelledFrame, ow: usize, oh: usize, mirrored: bool) -> Vec<f32> {
    let (lw, lh) = (frame.labels.width() as usize, frame.labels.height() as usize);
    let mut sum = vec![0.0f32; ow * oh];
    let mut count = vec![0.0f32; ow * oh];
    for (i, &l) in frame.labels.as_raw().iter().enumerate() {
        let (x, y) = (i % lw, i / lw);
        let x = if mirrored { lw - 1 - x } else { x };
        let k = ((y * oh) / lh).min(oh - 1) * ow + ((x * ow) / lw).min(ow - 1);
        sum[k] += f32::from(u8::from(is_walkable_label(l)));
        count[k] += 1.0;
    }
    sum.iter().zip(&count).map(|(s, n)| if *n > 0.0 { s / n } else { 0.0 }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::dataset::FrameSource;
    use image::{GrayImage, Luma, Rgb, RgbImage};
    use vltgs_core::Pose2;
    use vltgs_sim::{SKY_LABEL, ScenarioKind};

    /// Grey pavement below a blue sky: the lower half walkable.
    fn frame(seed: u64) -> LabelledFrame {
        let image = RgbImage::from_fn(64, 36, |x, y| {
            if y < 18 { Rgb([90, 140, 220]) } else { Rgb([150 + (x % 7) as u8, 150, 145 + (seed % 5) as u8]) }
        });
        let labels = GrayImage::from_fn(64, 36, |_, y| Luma([if y < 18 { SKY_LABEL } else { 1 }]));
        LabelledFrame {
            image,
            labels,
            source: FrameSource { scenario: ScenarioKind::Campus, seed, pose: Pose2::IDENTITY },
        }
    }

    #[test]
    fn cell_targets_are_walkable_shares_and_mirror() {
        let f = frame(0);
        let t = cell_targets(&f, 4, 2, false);
        assert_eq!(t, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
        assert_eq!(cell_targets(&f, 4, 2, true), t, "symmetric labels mirror to themselves");
    }

    #[test]
    fn a_checkpoint_resumes_the_same_run() {
        let frames = [frame(1), frame(2)];
        let batch: Vec<&LabelledFrame> = frames.iter().collect();
        let mut config =
            TrainConfig::new(WalkableConfig { width: 32, height: 16, fine: 4, coarse: 4, dilations: vec![1] });
        config.batch_size = 2;
        let mut a = Trainer::new(config.clone()).unwrap();
        let first = a.step(&batch).unwrap();
        assert!(first.is_finite() && first > 0.0);
        let saved = a.checkpoint().unwrap();
        let dir = std::env::temp_dir().join(format!("vltgs-walkable-ckpt-{}", std::process::id()));
        saved.save(&dir).unwrap();
        let mut b = Trainer::resume(&Checkpoint::load(&dir).unwrap()).unwrap();
        assert_eq!(b.state(), a.state());
        // the same next step from the original and from the resumed run
        let (la, lb) = (a.step(&batch).unwrap(), b.step(&batch).unwrap());
        assert!((la - lb).abs() < 1e-5, "{la} vs {lb}");
        let img = &frames[0].image;
        let (ma, mb) = (a.model().predict(img).unwrap(), b.model().predict(img).unwrap());
        assert!(ma.values().iter().zip(mb.values()).all(|(p, q)| (p - q).abs() < 1e-4));
        // a bad checkpoint directory is named
        let missing = dir.join("absent");
        assert!(Checkpoint::load(&missing).unwrap_err().to_string().contains("absent"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
