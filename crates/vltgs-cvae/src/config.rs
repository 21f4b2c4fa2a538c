//! The network's sizes: [`MtgConfig`].

use burn::config::Config;

use crate::CvaeError;

/// Kernel size and stride (rows, columns) of the four LiDAR convolutions: the released topology,
/// fixed for every configuration.
pub(crate) const CONV_KERNELS: [usize; 4] = [5, 5, 3, 3];
/// Strides (rows, columns) of the four LiDAR convolutions.
pub(crate) const CONV_STRIDES: [[usize; 2]; 4] = [[1, 2], [1, 2], [1, 2], [2, 2]];

/// Every size of the MTG network. The topology is fixed (see the crate docs); these are widths.
///
/// [`MtgConfig::paper`] is the authors' released network (about 29.8 M parameters);
/// [`MtgConfig::small`] is the CPU default of this crate (about 2.8 M).
#[derive(Config, Debug, PartialEq)]
pub struct MtgConfig {
    /// Consecutive LiDAR scans stacked as range-image channels.
    #[config(default = 3)]
    pub scans: usize,
    /// Range-image rows (VLP-16 rings).
    #[config(default = 16)]
    pub rows: usize,
    /// Range-image columns over the horizontal field of view.
    #[config(default = 1824)]
    pub columns: usize,
    /// Output channels of the four (unpadded) convolutions, kernels 5, 5, 3, 3.
    #[config(default = "[8, 16, 32, 32]")]
    pub conv_channels: [usize; 4],
    /// Widths of the two hidden layers after the flattened convolution features.
    #[config(default = "[2048, 1024]")]
    pub lidar_hidden: [usize; 2],
    /// LiDAR feature width.
    #[config(default = 512)]
    pub lidar_out: usize,
    /// Velocity samples `(v, ω)` in the history.
    #[config(default = 10)]
    pub velocity_samples: usize,
    /// Widths of the two hidden layers of the velocity encoder.
    #[config(default = "[64, 128]")]
    pub velocity_hidden: [usize; 2],
    /// Velocity feature width.
    #[config(default = 256)]
    pub velocity_out: usize,
    /// Widths of the three hidden layers of the condition encoder.
    #[config(default = "[1024, 2048, 512]")]
    pub encoder_hidden: [usize; 3],
    /// Width of the encoder's output `h`.
    #[config(default = 512)]
    pub encoder_out: usize,
    /// Latent size (and the attention width).
    #[config(default = 512)]
    pub latent: usize,
    /// Width of the diversity MLP before the `A` and `b` heads.
    #[config(default = 256)]
    pub diversity_hidden: usize,
    /// Number of candidate paths `K`.
    #[config(default = 5)]
    pub paths: usize,
    /// Attention heads over the `K` codes (must divide `latent`).
    #[config(default = 4)]
    pub attention_heads: usize,
    /// Hidden width of the attention's feed-forward block.
    #[config(default = 1024)]
    pub attention_ffn: usize,
    /// Hidden width of the MLP that fuses the attended code with `h`.
    #[config(default = 512)]
    pub fusion_hidden: usize,
    /// Hidden-state width of the GRU decoder.
    #[config(default = 512)]
    pub decoder_hidden: usize,
    /// Widths of the two hidden layers of the per-step displacement MLP.
    #[config(default = "[256, 64]")]
    pub step_hidden: [usize; 2],
    /// Waypoints per path `N`.
    #[config(default = 16)]
    pub waypoints: usize,
    /// `true`: each GRU step emits a displacement (|Δx|, |Δy| ≤ 1 m) and waypoints are their
    /// cumulative sum. `false`: each step emits the waypoint itself, as the authors' released
    /// `RNNDecoder` does (then every coordinate is within ±1, the authors' normalised units).
    #[config(default = true)]
    pub cumulative: bool,
    /// `true`: the network sees `INVERSE_RANGE_SCALE / max(r, 1 m)` instead of the range `r` in
    /// metres (0 where there is no return). Raw ranges run up to 100 m, with "no return" at 0
    /// next to "very near"; inverse range puts near geometry, which decides where a path can
    /// go, at the large values and far returns and misses together near 0. `false` (the
    /// authors' network, and weight files written before the option) feeds metres.
    #[config(default = false)]
    pub inverse_range: bool,
}

/// The numerator of [`MtgConfig::inverse_range`]'s input, metres (1 at 4 m, 4 at 1 m).
pub const INVERSE_RANGE_SCALE: f32 = 4.0;

impl MtgConfig {
    /// Reads a configuration from JSON (a weight file's metadata, a reference fixture); fields
    /// added after a file was written take the value that reproduces how it was trained
    /// (`inverse_range: false`: files from before the option fed metres).
    pub fn from_json(json: &str) -> Result<Self, CvaeError> {
        let bad = |e: serde_json::Error| CvaeError::Config(format!("configuration JSON: {e}"));
        let mut value: serde_json::Value = serde_json::from_str(json).map_err(bad)?;
        if let Some(obj) = value.as_object_mut() {
            obj.entry("inverse_range").or_insert(serde_json::Value::Bool(false));
        }
        serde_json::from_value(value).map_err(bad)
    }

    /// The range image as the network sees it (see [`MtgConfig::inverse_range`]).
    pub fn network_input<'a>(&self, ranges: &'a [f32]) -> std::borrow::Cow<'a, [f32]> {
        if !self.inverse_range {
            return std::borrow::Cow::Borrowed(ranges);
        }
        std::borrow::Cow::Owned(
            ranges
                .iter()
                .map(|&r| if r > 0.0 && r.is_finite() { INVERSE_RANGE_SCALE / r.max(1.0) } else { 0.0 })
                .collect(),
        )
    }
}

impl MtgConfig {
    /// The authors' released sizes (about 29.8 M parameters).
    pub fn paper() -> Self {
        Self::new()
    }

    /// The CPU default: the same topology with narrower layers, about 2.8 M parameters.
    ///
    /// Where the width went: 58 % of the paper network is the `7168 → 2048` layer behind the
    /// flattened convolutions, and at batch 1 a dense layer costs one read of its weights, so
    /// inference time follows the parameter count. The small network keeps the full 16 x 1824
    /// input and all four convolutions with their kernels and strides (the geometry the paths
    /// react to), narrows the last two convolutions to 16 and 8 channels (flattened features
    /// 1792) and every dense block 2-8x: LiDAR 1792 → 256 → 256 → 256, velocities 20 → 32 → 64 →
    /// 128, encoder 384 → 512 → 256 → 256 → 256, latent 256 (4 heads of 64), diversity MLP 64,
    /// attention FFN 256, fusion 512 → 256 → 256, GRU hidden 256, step MLP 256 → 128 → 32 → 2.
    pub fn small() -> Self {
        Self::new()
            .with_conv_channels([8, 16, 16, 8])
            .with_lidar_hidden([256, 256])
            .with_lidar_out(256)
            .with_velocity_hidden([32, 64])
            .with_velocity_out(128)
            .with_encoder_hidden([512, 256, 256])
            .with_encoder_out(256)
            .with_latent(256)
            .with_diversity_hidden(64)
            .with_attention_ffn(256)
            .with_fusion_hidden(256)
            .with_decoder_hidden(256)
            .with_step_hidden([128, 32])
            .with_inverse_range(true)
    }

    /// A very small network for tests and examples (well under 0.1 M parameters), on a 16 x 64
    /// range image.
    pub fn tiny() -> Self {
        Self::new()
            .with_columns(64)
            .with_conv_channels([4, 4, 4, 4])
            .with_lidar_hidden([32, 32])
            .with_lidar_out(32)
            .with_velocity_hidden([16, 16])
            .with_velocity_out(16)
            .with_encoder_hidden([32, 32, 32])
            .with_encoder_out(32)
            .with_latent(32)
            .with_diversity_hidden(16)
            .with_attention_ffn(32)
            .with_fusion_hidden(32)
            .with_decoder_hidden(32)
            .with_step_hidden([16, 8])
    }

    /// Height and width of the last convolution's output, or `None` when the image is too small
    /// for the four unpadded convolutions.
    pub fn conv_output(&self) -> Option<[usize; 2]> {
        let (mut h, mut w) = (self.rows, self.columns);
        for (k, s) in CONV_KERNELS.iter().zip(CONV_STRIDES) {
            if h < *k || w < *k {
                return None;
            }
            h = (h - k) / s[0] + 1;
            w = (w - k) / s[1] + 1;
        }
        Some([h, w])
    }

    /// Width of the flattened convolution features (7168 for the paper's 16 x 1824 input).
    pub fn flattened(&self) -> usize {
        self.conv_output().map_or(0, |[h, w]| h * w * self.conv_channels[3])
    }

    /// Width of the condition `c = [lidar ; velocity]`.
    pub fn condition(&self) -> usize {
        self.lidar_out + self.velocity_out
    }

    /// Checks that the sizes build a network.
    pub fn validate(&self) -> Result<(), CvaeError> {
        let named = [
            ("scans", self.scans),
            ("paths", self.paths),
            ("waypoints", self.waypoints),
            ("velocity_samples", self.velocity_samples),
            ("latent", self.latent),
            ("attention_heads", self.attention_heads),
        ];
        for (name, v) in named {
            if v == 0 {
                return Err(CvaeError::Config(format!("{name} must be at least 1")));
            }
        }
        let scalars = [
            self.lidar_out,
            self.velocity_out,
            self.encoder_out,
            self.diversity_hidden,
            self.attention_ffn,
            self.fusion_hidden,
            self.decoder_hidden,
        ];
        let mut widths = self
            .conv_channels
            .iter()
            .chain(&self.lidar_hidden)
            .chain(&self.velocity_hidden)
            .chain(&self.encoder_hidden)
            .chain(&self.step_hidden)
            .chain(&scalars);
        if widths.any(|w| *w == 0) {
            return Err(CvaeError::Config("every layer width must be at least 1".into()));
        }
        if !self.latent.is_multiple_of(self.attention_heads) {
            return Err(CvaeError::Config(format!(
                "attention_heads ({}) must divide latent ({})",
                self.attention_heads, self.latent
            )));
        }
        if self.conv_output().is_none() {
            return Err(CvaeError::Config(format!(
                "a {} x {} range image is too small for the four unpadded convolutions",
                self.rows, self.columns
            )));
        }
        Ok(())
    }

    /// The number of trainable parameters, from the sizes alone (no network is built).
    pub fn parameter_count(&self) -> usize {
        let lin = |i: usize, o: usize| i * o + o;
        let norm = |d: usize| 2 * d;
        let mut n = 0;
        let mut c_in = self.scans;
        for (k, c) in CONV_KERNELS.iter().zip(self.conv_channels) {
            n += c_in * c * k * k + c;
            c_in = c;
        }
        let [l1, l2] = self.lidar_hidden;
        n += lin(self.flattened(), l1) + lin(l1, l2) + lin(l2, self.lidar_out);
        let [v1, v2] = self.velocity_hidden;
        n += lin(2 * self.velocity_samples, v1) + lin(v1, v2) + lin(v2, self.velocity_out);
        let [e1, e2, e3] = self.encoder_hidden;
        n += lin(self.condition(), e1) + lin(e1, e2) + lin(e2, e3) + lin(e3, self.encoder_out);
        n += 2 * lin(self.encoder_out, self.latent);
        let d = self.diversity_hidden;
        n += lin(self.encoder_out, d) + lin(d, d) + 2 * lin(d, self.latent * self.paths);
        let z = self.latent;
        n += 4 * lin(z, z) + norm(z) + lin(z, self.attention_ffn) + lin(self.attention_ffn, z);
        n += norm(z) + lin(z, z);
        n += lin(z + self.encoder_out, self.fusion_hidden) + lin(self.fusion_hidden, self.encoder_out);
        let h = self.decoder_hidden;
        n += 2 * 3 * h + 3 * h * (self.encoder_out + z) + 3 * h * h;
        n += lin(z, h) + lin(h, h);
        let [s1, s2] = self.step_hidden;
        n += lin(h, s1) + lin(s1, s2) + lin(s2, 2);
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_sizes_follow_the_released_network() {
        let cfg = MtgConfig::paper();
        cfg.validate().unwrap();
        assert_eq!(cfg.conv_output(), Some([2, 112]));
        assert_eq!(cfg.flattened(), 7168);
        assert_eq!(cfg.condition(), 768);
        let n = cfg.parameter_count();
        assert!((29_700_000..29_900_000).contains(&n), "{n}");
    }

    #[test]
    fn small_is_the_same_topology_under_3m() {
        let cfg = MtgConfig::small();
        cfg.validate().unwrap();
        assert_eq!(cfg.flattened(), 1792);
        assert!(cfg.parameter_count() <= 3_000_000, "{}", cfg.parameter_count());
        MtgConfig::tiny().validate().unwrap();
    }

    #[test]
    fn bad_sizes_are_typed_errors() {
        assert!(MtgConfig::new().with_attention_heads(3).validate().is_err());
        assert!(MtgConfig::new().with_columns(20).validate().is_err());
        assert!(MtgConfig::new().with_paths(0).validate().is_err());
        assert!(MtgConfig::new().with_lidar_out(0).validate().is_err());
    }

    #[test]
    fn config_round_trips_through_json() {
        let cfg = MtgConfig::small().with_cumulative(false);
        let json = serde_json::to_string(&cfg).unwrap();
        let back: MtgConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, cfg);
    }
}
