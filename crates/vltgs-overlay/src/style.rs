//! How overlays look: colours, widths and label sizes.

use image::Rgb;

use crate::OverlayError;
use crate::error::positive;

/// The look of an overlay. Sizes are pixels of the image the overlay is drawn on; the default
/// suits images about 1024 px wide (see [`OverlayStyle::scaled`] for others).
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayStyle {
    /// Colour of candidate paths, their label rings and leader lines (the paper: red).
    pub candidate_color: Rgb<u8>,
    /// Colour of the selected path (the paper: green).
    pub selected_color: Rgb<u8>,
    /// Per-candidate colours, cycled; empty means every candidate uses `candidate_color`.
    pub palette: Vec<Rgb<u8>>,
    /// Width of a candidate's line, pixels.
    pub line_width: f32,
    /// Width of the selected path's line, pixels.
    pub selected_width: f32,
    /// Width of the dark band around each line that keeps it visible on any ground, pixels (0: none).
    pub outline_width: f32,
    /// Colour of that band.
    pub outline_color: Rgb<u8>,
    /// Size of the label digits, pixels (the font's line height, as `vltgs_core::draw::text` takes it).
    pub font_size: f32,
    /// Fill of the label disc.
    pub label_fill: Rgb<u8>,
    /// Colour of the label digits.
    pub label_text: Rgb<u8>,
    /// Width of the ring in the path's colour around the label disc, pixels.
    pub label_ring: f32,
    /// Space between the digits' ink and the disc's ring, pixels.
    pub label_padding: f32,
    /// Least gap between two label discs, pixels.
    pub label_gap: f32,
    /// Number of the first candidate (the paper numbers from 0).
    pub first_number: usize,
}

impl Default for OverlayStyle {
    /// The paper's style: red candidates numbered from 0 at their ends, the selected one green.
    fn default() -> Self {
        Self {
            candidate_color: Rgb([235, 30, 30]),
            selected_color: Rgb([20, 220, 40]),
            palette: Vec::new(),
            line_width: 5.0,
            selected_width: 7.0,
            outline_width: 1.5,
            outline_color: Rgb([20, 20, 20]),
            font_size: 24.0,
            label_fill: Rgb([255, 255, 255]),
            label_text: Rgb([0, 0, 0]),
            label_ring: 3.0,
            label_padding: 4.0,
            label_gap: 3.0,
            first_number: 0,
        }
    }
}

impl OverlayStyle {
    /// The style with every size multiplied by `factor` (e.g. `width / 1024.0`).
    pub fn scaled(&self, factor: f32) -> Result<Self, OverlayError> {
        positive("style scale factor", f64::from(factor))?;
        Ok(Self {
            line_width: self.line_width * factor,
            selected_width: self.selected_width * factor,
            outline_width: self.outline_width * factor,
            font_size: self.font_size * factor,
            label_ring: self.label_ring * factor,
            label_padding: self.label_padding * factor,
            label_gap: self.label_gap * factor,
            ..self.clone()
        })
    }

    /// The colour of candidate `index` when it is not selected.
    pub fn color_of(&self, index: usize) -> Rgb<u8> {
        if self.palette.is_empty() { self.candidate_color } else { self.palette[index % self.palette.len()] }
    }

    /// Checks that sizes are finite and in range.
    pub fn validate(&self) -> Result<(), OverlayError> {
        positive("line_width", f64::from(self.line_width))?;
        positive("selected_width", f64::from(self.selected_width))?;
        positive("font_size", f64::from(self.font_size))?;
        for (what, v) in [
            ("outline_width", self.outline_width),
            ("label_ring", self.label_ring),
            ("label_padding", self.label_padding),
            ("label_gap", self.label_gap),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(OverlayError::BadParameter { what, expected: "finite and >= 0", value: f64::from(v) });
            }
        }
        Ok(())
    }
}
