//! The perception encoder `f_e`: LiDAR range images and velocity history to the condition `c`.

use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::{elu, leaky_relu};

use crate::config::{CONV_KERNELS, CONV_STRIDES, MtgConfig};

/// The LiDAR CNN: four unpadded convolutions and three dense layers.
#[derive(Module, Debug)]
pub struct LidarEncoder {
    /// `C → c1`, kernel 5, stride (1, 2).
    pub conv1: Conv2d,
    /// `c1 → c2`, kernel 5, stride (1, 2).
    pub conv2: Conv2d,
    /// `c2 → c3`, kernel 3, stride (1, 2).
    pub conv3: Conv2d,
    /// `c3 → c4`, kernel 3, stride (2, 2).
    pub conv4: Conv2d,
    /// Flattened features to the first hidden width.
    pub fc1: Linear,
    /// Second hidden layer.
    pub fc2: Linear,
    /// To the LiDAR feature width.
    pub fc3: Linear,
}

impl LidarEncoder {
    /// Builds it with random weights.
    pub fn init(cfg: &MtgConfig, device: &Device) -> Self {
        let c = cfg.conv_channels;
        let conv = |i: usize, c_in: usize, c_out: usize| {
            Conv2dConfig::new([c_in, c_out], [CONV_KERNELS[i]; 2]).with_stride(CONV_STRIDES[i]).init(device)
        };
        let [h1, h2] = cfg.lidar_hidden;
        Self {
            conv1: conv(0, cfg.scans, c[0]),
            conv2: conv(1, c[0], c[1]),
            conv3: conv(2, c[1], c[2]),
            conv4: conv(3, c[2], c[3]),
            fc1: LinearConfig::new(cfg.flattened(), h1).init(device),
            fc2: LinearConfig::new(h1, h2).init(device),
            fc3: LinearConfig::new(h2, cfg.lidar_out).init(device),
        }
    }

    /// `[B, C, rows, columns]` range images (metres) to `[B, lidar_out]` features. Inference
    /// uses [`LidarEncoder::forward_unfolded`]; this direct path is its test oracle.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn forward(&self, image: Tensor<4>) -> Tensor<2> {
        self.after_conv1(self.conv1.forward(image))
    }

    /// The same from the first convolution's patches (see [`unfold_conv1`]): `[B, C·5·5,
    /// h1·w1]`. The first layer is then one matrix product, several times faster on the CPU
    /// than flex's convolution for 3 input channels; gradients still reach `conv1`'s weights.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn forward_unfolded(&self, patches: Tensor<3>, h1: usize, w1: usize) -> Tensor<2> {
        self.after_conv1(conv_as_matmul(&self.conv1, patches, [h1, w1]))
    }

    /// Inference only: like [`LidarEncoder::forward_unfolded`], and the second convolution is
    /// unfolded on the host too (its input is read back, so no gradient would flow through it).
    /// `lap` is called after each stage with its name (the stage profile times the real pass).
    pub fn infer_unfolded(
        &self,
        patches: Tensor<3>,
        h1: usize,
        w1: usize,
        lap: &mut dyn FnMut(&'static str),
    ) -> Tensor<2> {
        let x1 = leaky_relu(conv_as_matmul(&self.conv1, patches, [h1, w1]), 0.2);
        lap("conv1 (unfolded)");
        let [batch, c1, _, _] = x1.dims();
        let device = x1.device();
        let x2 = match x1.clone().into_data().try_into_vec::<f32>() {
            Ok(values) => {
                let (p2, size) = unfold(&values, [batch, c1, h1, w1], CONV_KERNELS[1], CONV_STRIDES[1]);
                let rows = c1 * CONV_KERNELS[1] * CONV_KERNELS[1];
                let p2 = Tensor::<3>::from_data(TensorData::new(p2, [batch, rows, size[0] * size[1]]), &device);
                leaky_relu(conv_as_matmul(&self.conv2, p2, size), 0.2)
            }
            Err(_) => leaky_relu(self.conv2.forward(x1), 0.2),
        };
        lap("conv2 (unfolded)");
        let out = self.after_conv2(x2);
        lap("conv3, conv4, lidar dense");
        out
    }

    fn after_conv1(&self, conv1: Tensor<4>) -> Tensor<2> {
        let x = leaky_relu(conv1, 0.2);
        self.after_conv2(leaky_relu(self.conv2.forward(x), 0.2))
    }

    fn after_conv2(&self, x: Tensor<4>) -> Tensor<2> {
        let x = leaky_relu(self.conv3.forward(x), 0.2);
        let x = elu(self.conv4.forward(x), 1.0);
        // Flatten channel-major, as torch's `nn.Flatten` does on NCHW.
        let x: Tensor<2> = x.flatten(1, 3);
        let x = leaky_relu(self.fc1.forward(x), 0.2);
        let x = leaky_relu(self.fc2.forward(x), 0.2);
        elu(self.fc3.forward(x), 1.0)
    }
}

/// A convolution as one batched product with its patches `[B, C_in·k·k, h·w]` → `[B, C_out, h, w]`.
fn conv_as_matmul(conv: &Conv2d, patches: Tensor<3>, [h, w]: [usize; 2]) -> Tensor<4> {
    let [batch, _, _] = patches.dims();
    let [c_out, c_in, kh, kw] = conv.weight.dims();
    let weight = conv.weight.val().reshape([1, c_out, c_in * kh * kw]).repeat_dim(0, batch);
    let mut x = weight.matmul(patches);
    if let Some(bias) = &conv.bias {
        x = x + bias.val().reshape([1, c_out, 1]);
    }
    x.reshape([batch, c_out, h, w])
}

/// The velocity MLP over the flattened `(v, ω)` history.
#[derive(Module, Debug)]
pub struct VelocityEncoder {
    /// `2·samples → v1`.
    pub fc1: Linear,
    /// `v1 → v2`.
    pub fc2: Linear,
    /// `v2 → velocity_out`.
    pub fc3: Linear,
}

impl VelocityEncoder {
    /// Builds it with random weights.
    pub fn init(cfg: &MtgConfig, device: &Device) -> Self {
        let [v1, v2] = cfg.velocity_hidden;
        Self {
            fc1: LinearConfig::new(2 * cfg.velocity_samples, v1).init(device),
            fc2: LinearConfig::new(v1, v2).init(device),
            fc3: LinearConfig::new(v2, cfg.velocity_out).init(device),
        }
    }

    /// `[B, 2·samples]` (v in m/s, ω in rad/s, interleaved) to `[B, velocity_out]`.
    pub fn forward(&self, velocity: Tensor<2>) -> Tensor<2> {
        let x = elu(self.fc1.forward(velocity), 1.0);
        let x = elu(self.fc2.forward(x), 1.0);
        leaky_relu(self.fc3.forward(x), 0.2)
    }
}

/// The patches of the first convolution (kernel 5, stride (1, 2), no padding) of
/// `[B, C, rows, columns]` values, laid out `[B, C·5·5, h1·w1]` with the patch index in torch's
/// weight order (channel, kernel row, kernel column). Returns the values and `(h1, w1)`.
pub fn unfold_conv1(
    data: &[f32],
    batch: usize,
    channels: usize,
    rows: usize,
    columns: usize,
) -> (Vec<f32>, [usize; 2]) {
    unfold(data, [batch, channels, rows, columns], CONV_KERNELS[0], CONV_STRIDES[0])
}

/// Unpadded im2col of `[B, C, rows, columns]` values for a square `k` kernel.
fn unfold(
    data: &[f32],
    [batch, channels, rows, columns]: [usize; 4],
    k: usize,
    [sy, sx]: [usize; 2],
) -> (Vec<f32>, [usize; 2]) {
    let (h1, w1) = ((rows - k) / sy + 1, (columns - k) / sx + 1);
    let plane = h1 * w1;
    let mut out = vec![0.0f32; batch * channels * k * k * plane];
    for b in 0..batch {
        for c in 0..channels {
            let src = &data[(b * channels + c) * rows * columns..][..rows * columns];
            for ky in 0..k {
                for kx in 0..k {
                    let row = ((b * channels + c) * k + ky) * k + kx;
                    let dst = &mut out[row * plane..(row + 1) * plane];
                    for oy in 0..h1 {
                        let line = &src[(oy * sy + ky) * columns..][..columns];
                        let d = &mut dst[oy * w1..(oy + 1) * w1];
                        for (v, x) in d.iter_mut().zip(line[kx..].iter().step_by(sx)) {
                            *v = *x;
                        }
                    }
                }
            }
        }
    }
    (out, [h1, w1])
}
