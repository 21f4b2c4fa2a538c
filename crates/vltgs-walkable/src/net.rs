//! The network: a small fully convolutional encoder-decoder on burn's flex backend.
//!
//! ```text
//! [B, 4, H, W]  (RGB standardised, plus the row's height in the image)
//!   e1: 3x3 stride 2 → fine @ H/2        ─────────────┐ skip
//!   e2: 3x3 stride 2 → coarse @ H/4                    │
//!   context: 3x3 dilated (1, 2, 4, 8), residual         │
//!   ×2 bilinear → concat ◄─────────────────────────────┘
//!   d1: 1x1 → fine, d2: 3x3 → fine, head: 1x1 → 1 logit @ H/2
//! ```
//! The dilated context lets a pixel of grass far ahead be told from a pavement of the same
//! colour by where the kerb, the sky and the buildings are; the skip keeps edges sharp.

use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;
use burn::tensor::module::interpolate;
use burn::tensor::ops::{InterpolateMode, InterpolateOptions};

use crate::config::WalkableConfig;

/// Input channels: R, G, B and the row coordinate.
pub(crate) const INPUT_CHANNELS: usize = 4;

/// The walkable-ground network.
#[derive(Module, Debug)]
pub(crate) struct WalkableNet {
    e1: Conv2d,
    e2: Conv2d,
    context: Vec<Conv2d>,
    d1: Conv2d,
    d2: Conv2d,
    head: Conv2d,
}

fn conv(c_in: usize, c_out: usize, k: usize, stride: usize, dilation: usize, device: &Device) -> Conv2d {
    let pad = dilation * (k / 2);
    Conv2dConfig::new([c_in, c_out], [k, k])
        .with_stride([stride, stride])
        .with_dilation([dilation, dilation])
        .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
        .init(device)
}

impl WalkableNet {
    pub fn init(cfg: &WalkableConfig, device: &Device) -> Self {
        let (f, c) = (cfg.fine, cfg.coarse);
        WalkableNet {
            e1: conv(INPUT_CHANNELS, f, 3, 2, 1, device),
            e2: conv(f, c, 3, 2, 1, device),
            context: cfg.dilations.iter().map(|&d| conv(c, c, 3, 1, d, device)).collect(),
            d1: conv(f + c, f, 1, 1, 1, device),
            d2: conv(f, f, 3, 1, 1, device),
            head: conv(f, 1, 1, 1, 1, device),
        }
    }

    /// `[B, 4, H, W]` to walkable logits `[B, 1, H/2, W/2]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let x1 = relu(self.e1.forward(x));
        let mut x2 = relu(self.e2.forward(x1.clone()));
        for layer in &self.context {
            x2 = x2.clone() + relu(layer.forward(x2));
        }
        let [_, _, h, w] = x1.dims();
        let up = interpolate(
            x2,
            InterpolateOptions::new(InterpolateMode::Bilinear).with_align_corners(false).with_output_size([h, w]),
        );
        let y = relu(self.d1.forward(Tensor::cat(vec![up, x1], 1)));
        let y = relu(self.d2.forward(y));
        self.head.forward(y)
    }
}
