//! The MTG network as burn modules. Nothing here leaves the crate: the public API is
//! [`crate::Generator`]. A trainer in this crate uses [`Mtg::forward`] with noise and the returned
//! `μ`, `log σ²`, `a`, `b` for its KL and diversity terms.

mod decoder;
mod latent;
mod perception;

use burn::prelude::*;

pub use decoder::Decoder;
pub use latent::{CodeAttention, ConditionEncoder, DiversityHeads, Fusion};
pub use perception::{LidarEncoder, VelocityEncoder, unfold_conv1};

use crate::config::MtgConfig;

/// The full MTG generator.
#[derive(Module, Debug)]
pub struct Mtg {
    /// LiDAR CNN.
    pub lidar: LidarEncoder,
    /// Velocity MLP.
    pub velocity: VelocityEncoder,
    /// Condition encoder (`h`, `μ`, `log σ²`).
    pub encoder: ConditionEncoder,
    /// `a`, `b` heads.
    pub diversity: DiversityHeads,
    /// Attention over the `K` codes.
    pub attention: CodeAttention,
    /// `[o_k ; h] → h'_k`.
    pub fusion: Fusion,
    /// GRU decoder.
    pub decoder: Decoder,
}

/// Everything one forward pass gives. Inference reads only `waypoints`; the rest is for the
/// trainer's KL and diversity terms.
#[allow(dead_code)]
#[derive(Debug, Clone)]
pub struct MtgOutput {
    /// `[B, K, N, 2]` waypoints, robot frame, metres, origin excluded.
    pub waypoints: Tensor<4>,
    /// `[B, latent]`.
    pub mu: Tensor<2>,
    /// `[B, latent]`.
    pub logvar: Tensor<2>,
    /// `[B, K, latent]` diagonal scales of the diversity transform.
    pub a: Tensor<3>,
    /// `[B, K, latent]` offsets of the diversity transform.
    pub b: Tensor<3>,
}

impl Mtg {
    /// Builds the network with random weights (burn's default initialisers, like torch's).
    /// The configuration must be valid ([`MtgConfig::validate`]).
    pub fn init(cfg: &MtgConfig, device: &Device) -> Self {
        Self {
            lidar: LidarEncoder::init(cfg, device),
            velocity: VelocityEncoder::init(cfg, device),
            encoder: ConditionEncoder::init(cfg, device),
            diversity: DiversityHeads::init(cfg, device),
            attention: CodeAttention::init(cfg, device),
            fusion: Fusion::init(cfg, device),
            decoder: Decoder::init(cfg, device),
        }
    }

    /// The condition `c = [lidar ; velocity]`, `[B, condition]`.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn condition(&self, lidar: Tensor<4>, velocity: Tensor<2>) -> Tensor<2> {
        Tensor::cat(vec![self.lidar.forward(lidar), self.velocity.forward(velocity)], 1)
    }

    /// One forward pass. `lidar: [B, C, rows, columns]` (metres), `velocity: [B, 2·samples]`.
    /// `noise: [B, K, latent]` standard-normal draws give `z_k = μ + σ ⊙ ε_k` (training); `None`
    /// gives `z_k = μ` (inference, deterministic).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn forward(&self, lidar: Tensor<4>, velocity: Tensor<2>, noise: Option<Tensor<3>>) -> MtgOutput {
        self.forward_condition(self.condition(lidar, velocity), noise)
    }

    /// [`Mtg::forward`] from the first convolution's patches ([`unfold_conv1`]): the faster
    /// path that keeps every gradient (for the trainer).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn forward_unfolded(
        &self,
        patches: Tensor<3>,
        conv1_size: [usize; 2],
        velocity: Tensor<2>,
        noise: Option<Tensor<3>>,
    ) -> MtgOutput {
        let lidar = self.lidar.forward_unfolded(patches, conv1_size[0], conv1_size[1]);
        let c = Tensor::cat(vec![lidar, self.velocity.forward(velocity)], 1);
        self.forward_condition(c, noise)
    }

    /// Inference waypoints `[B, K, N, 2]` (`z_k = μ`) from the first convolution's patches, with
    /// the second convolution unfolded on the host as well: the fastest CPU path, no gradients.
    /// `lap` is called after each stage with its name: the stage profile (feature `bench`) times
    /// this same pass rather than a copy of it.
    pub fn infer_unfolded(
        &self,
        patches: Tensor<3>,
        conv1_size: [usize; 2],
        velocity: Tensor<2>,
        lap: &mut dyn FnMut(&'static str),
    ) -> Tensor<4> {
        let lidar = self.lidar.infer_unfolded(patches, conv1_size[0], conv1_size[1], lap);
        let c = Tensor::cat(vec![lidar, self.velocity.forward(velocity)], 1);
        lap("velocity");
        self.forward_condition_staged(c, None, lap).waypoints
    }

    fn forward_condition(&self, c: Tensor<2>, noise: Option<Tensor<3>>) -> MtgOutput {
        self.forward_condition_staged(c, noise, &mut |_| {})
    }

    fn forward_condition_staged(
        &self,
        c: Tensor<2>,
        noise: Option<Tensor<3>>,
        lap: &mut dyn FnMut(&'static str),
    ) -> MtgOutput {
        let (h, mu, logvar) = self.encoder.forward(c);
        lap("encoder");
        let [batch, latent] = mu.dims();
        let paths = self.diversity.paths;
        let per_path = |t: Tensor<2>| t.unsqueeze_dim::<3>(1).repeat_dim(1, paths);
        let z = match noise {
            Some(eps) => per_path(mu.clone()) + eps * per_path(logvar.clone().mul_scalar(0.5).exp()),
            None => per_path(mu.clone()),
        };
        let (a, b) = self.diversity.forward(h.clone());
        let codes = a.clone() * z + b.clone();
        lap("diversity");
        let attended = self.attention.forward(codes.clone());
        lap("attention");
        let context = self.fusion.forward(attended, h);
        lap("fusion");
        let width = context.dims()[2];
        let n = self.decoder.waypoints;
        let waypoints = self
            .decoder
            .forward(context.reshape([batch * paths, width]), codes.reshape([batch * paths, latent]))
            .reshape([batch, paths, n, 2]);
        lap("decoder");
        MtgOutput { waypoints, mu, logvar, a, b }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_pass_shapes_and_zero_noise_is_the_mean() {
        let cfg = MtgConfig::tiny();
        let device = Device::flex();
        let model = Mtg::init(&cfg, &device);
        let lidar = Tensor::<4>::ones([2, 3, 16, 64], &device).mul_scalar(4.0);
        let vel = Tensor::<2>::ones([2, 20], &device).mul_scalar(0.5);
        let plain = model.forward(lidar.clone(), vel.clone(), None);
        assert_eq!(plain.waypoints.dims(), [2, 5, 16, 2]);
        assert_eq!(plain.mu.dims(), [2, 32]);
        assert_eq!(plain.logvar.dims(), [2, 32]);
        assert_eq!(plain.a.dims(), [2, 5, 32]);
        assert_eq!(plain.b.dims(), [2, 5, 32]);
        let zero = model.forward(lidar.clone(), vel.clone(), Some(Tensor::zeros([2, 5, 32], &device)));
        let diff = (zero.waypoints - plain.waypoints.clone()).abs().max().into_scalar::<f32>();
        assert!(diff < 1e-6, "{diff}");
        let noisy = model.forward(lidar.clone(), vel.clone(), Some(Tensor::ones([2, 5, 32], &device)));
        let diff = (noisy.waypoints - plain.waypoints).abs().max().into_scalar::<f32>();
        assert!(diff > 1e-6, "noise must move the paths");

        // The unfolded first layer is the same convolution.
        let values: Vec<f32> = (0..2 * 3 * 16 * 64).map(|i| ((i * 7919) % 113) as f32 * 0.25).collect();
        let image = Tensor::<4>::from_data(TensorData::new(values.clone(), [2, 3, 16, 64]), &device);
        let (patches, size) = unfold_conv1(&values, 2, 3, 16, 64);
        assert_eq!(size, [12, 30]);
        let patches = Tensor::<3>::from_data(TensorData::new(patches, [2, 75, 360]), &device);
        let direct = model.forward(image, vel.clone(), None).waypoints;
        let unfolded = model.forward_unfolded(patches.clone(), size, vel.clone(), None).waypoints;
        let diff = (direct.clone() - unfolded).abs().max().into_scalar::<f32>();
        assert!(diff < 1e-5, "{diff}");
        let inferred = model.infer_unfolded(patches, size, vel, &mut |_| {});
        let diff = (direct - inferred).abs().max().into_scalar::<f32>();
        assert!(diff < 1e-5, "{diff}");
    }
}
