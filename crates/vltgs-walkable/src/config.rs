//! [`WalkableConfig`]: the network's input size and widths, stored in every weight file.

use serde::{Deserialize, Serialize};

use crate::WalkableError;
use crate::error::in_range;

/// The network: input size (the camera image is resized to it) and channel widths. The output
/// is a walkable logit per cell of a grid half the input's size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkableConfig {
    /// Input width, pixels (a multiple of 4).
    pub width: usize,
    /// Input height, pixels (a multiple of 4).
    pub height: usize,
    /// Channels of the half-resolution stage (also the decoder's width).
    pub fine: usize,
    /// Channels of the quarter-resolution context stage.
    pub coarse: usize,
    /// Dilations of the context convolutions at quarter resolution, one 3x3 layer each.
    pub dilations: Vec<usize>,
}

impl Default for WalkableConfig {
    /// 128x72 input (the camera's 16:9 at a fifth of the simulator's 640x360), 16 and 32
    /// channels, context dilations 1, 2, 4, 8 (the last sees most of the image).
    fn default() -> Self {
        WalkableConfig { width: 128, height: 72, fine: 16, coarse: 32, dilations: vec![1, 2, 4, 8] }
    }
}

impl WalkableConfig {
    /// The output grid, `(width, height)`: half the input's.
    pub fn output_size(&self) -> (usize, usize) {
        (self.width / 2, self.height / 2)
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), WalkableError> {
        for (what, v) in [("input width (px)", self.width), ("input height (px)", self.height)] {
            in_range(what, "a multiple of 4 in [16, 1024]", v as f64, 16.0, 1024.0)?;
            if v % 4 != 0 {
                return Err(WalkableError::Parameter {
                    what,
                    expected: "a multiple of 4 in [16, 1024]",
                    value: v as f64,
                });
            }
        }
        in_range("fine channels", "in [1, 256]", self.fine as f64, 1.0, 256.0)?;
        in_range("coarse channels", "in [1, 256]", self.coarse as f64, 1.0, 256.0)?;
        in_range("context layers", "in [1, 8]", self.dilations.len() as f64, 1.0, 8.0)?;
        for d in &self.dilations {
            in_range("dilation", "in [1, 32]", *d as f64, 1.0, 32.0)?;
        }
        Ok(())
    }

    /// Reads a configuration from JSON (the weight file's metadata).
    pub fn from_json(json: &str) -> Result<Self, WalkableError> {
        let c: WalkableConfig = serde_json::from_str(json).map_err(|e| WalkableError::Config(e.to_string()))?;
        c.validate()?;
        Ok(c)
    }
}
