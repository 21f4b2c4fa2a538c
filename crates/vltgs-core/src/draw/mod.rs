//! The one drawing module of vltgs (feature `draw`): every picture the workspace makes (the numbered overlays a
//! VLM chooses from, the simulator's top-down maps, the benchmark figures, the training plots)
//! is drawn with these primitives, so they look alike and each primitive exists once.
//!
//! ```
//! use image::{Rgb, RgbImage};
//! use nalgebra::Point2;
//! use vltgs_core::draw::{Anchor, LegendStyle, Stroke, disc, legend, polyline, text};
//!
//! let mut img = RgbImage::from_pixel(200, 100, Rgb([255, 255, 255]));
//! let red = Rgb([230, 20, 20]);
//! polyline(&mut img, &[Point2::new(10.0, 90.0), Point2::new(100.0, 40.0), Point2::new(190.0, 60.0)], &Stroke::solid(red, 3.0));
//! disc(&mut img, Point2::new(100.0, 40.0), 6.0, Rgb([0, 0, 0]));
//! text(&mut img, "goal", 14.0, Point2::new(150.0, 20.0), Anchor::Centre, Rgb([0, 0, 0]));
//! let (w, h) = legend(&mut img, &[("path", red)], (2, 2), &LegendStyle::default());
//! assert!(w > 0 && h > 0);
//! ```
//!
//! - [`polyline`] with a [`Stroke`]: a line of any width with an optional outline band, round
//!   joins and caps, drawn from the exact distance to the polyline, so a path that folds back
//!   over itself never blends twice and the edge is a one-pixel linear ramp.
//! - [`disc`], [`ringed_disc`], [`fill_polygon`]: anti-aliased filled shapes; [`fill_rect`]:
//!   an opaque axis-aligned rectangle (swatches, bars, markers).
//! - [`text`] in the embedded font ([`FONT_BYTES`], DejaVu Sans Bold), placed by its line box
//!   ([`Anchor::TopLeft`]) or centred on its ink ([`Anchor::Centre`]); [`text_size`] and
//!   [`ink_size`] measure it.
//! - [`legend`]: a box of colour swatches and labels; [`legend_size`] says how big it will be.
//! - [`caption`]: a dark bar across the top of an image with a line of white text.
//!
//! Coordinates are pixels with the centre of the top-left pixel at `(0, 0)` (OpenCV), x to the
//! right, y down. Everything is clipped to the image: shapes partly or wholly outside draw what
//! falls inside, and nothing panics. Colours blend over what is there by coverage; there is no
//! alpha channel. Nothing here does I/O.
//!
//! The font is DejaVu Sans Bold, embedded; its licence is in `crates/vltgs-core/assets/DejaVu-LICENSE.txt`.

// `!(x > 0.0)` is how this module rejects NaN along with the out-of-range values; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod legend;
mod shape;
mod stroke;
mod text;

pub use legend::{LegendStyle, legend, legend_size};
pub use shape::{blend, disc, fill_polygon, fill_rect, ringed_disc};
pub use stroke::{Stroke, polyline};
pub use text::{Anchor, FONT_BYTES, caption, font, ink_size, text, text_size};
