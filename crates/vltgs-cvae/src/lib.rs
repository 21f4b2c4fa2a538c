//! The MTG trajectory generator of VL-TGS: a conditional VAE that turns three consecutive LiDAR
//! scans and the last ten velocities into `K = 5` candidate paths, in [burn] on its pure-Rust
//! `flex` CPU backend. No burn type appears in the public API.
//!
//! ```
//! use vltgs_core::{LidarPoint, PointCloud, Twist2};
//! use vltgs_cvae::{Generator, MtgConfig};
//!
//! // A tiny random network (a real one comes from `Generator::load`).
//! let generator = Generator::random(MtgConfig::tiny(), 7)?;
//! // Three scans of a wall 6 m ahead, ring 0..15, over the front 200°.
//! let scan: PointCloud = (0..16u16)
//!     .flat_map(|ring| (-40..=40).map(move |i| (ring, i as f32 * 0.02)))
//!     .map(|(ring, a)| LidarPoint { ring: Some(ring), ..LidarPoint::xyz(6.0, 6.0 * a.tan(), 0.0) })
//!     .collect();
//! let scans = [scan.clone(), scan.clone(), scan];
//! let velocities = [Twist2::new(0.8, 0.0); 10]; // m/s, rad/s, oldest first
//! let paths = generator.generate(&scans, &velocities)?;
//! assert_eq!(paths.len(), 5); // K candidate paths
//! assert!(paths.iter().all(|p| p.len() == 16)); // N waypoints, robot frame, metres
//! # Ok::<(), vltgs_cvae::CvaeError>(())
//! ```
//!
//! # The network (the authors' released MTG, `DiversityDiagAE` with attention)
//! - LiDAR: a [`RangeImage`] of `C = 3` scans, 16 rows (rings) x 1824 columns over the front
//!   200°, ranges in metres (0 = no return, > 100 m dropped); the network sees them as metres or,
//!   with [`MtgConfig::inverse_range`] (the shipped weights), as `4 / max(r, 1 m)`. Four unpadded convolutions
//!   (kernels 5, 5, 3, 3, strides (1,2), (1,2), (1,2), (2,2)), flatten, three dense layers.
//! - Velocities: the last 10 `(v, ω)` flattened, an MLP. Condition `c = [lidar ; velocity]`.
//! - Encoder: `c → h`, `μ(h)`, `log σ²(h)`. Diversity heads `ẑ_k = a_k ⊙ z_k + b_k` with
//!   `z_k = μ` at inference. Self-attention over the `K` codes, fused with `h` into `h'_k`.
//! - Decoder: a GRU cell fed `[h'_k ; ẑ_k]` at each of `N = 16` steps from `h₀ = MLP(ẑ_k)`;
//!   each step's tanh MLP gives a displacement of at most 1 m per axis, waypoints are their
//!   cumulative sum ([`MtgConfig::cumulative`]; the released code emits waypoints directly).
//!
//! [`MtgConfig::paper`] is the released sizes (29.79 M parameters); [`MtgConfig::small`], the
//! default for CPUs, is the same topology at 2.8 M (the docs of `small` say why those widths).
//!
//! # Other LiDARs
//! The network's rows are a VLP-16's 16 rings (-15° ... +15°, 2° apart). A VLP-16 cloud keeps
//! row = ring number ([`RowSource::Ring`], the default, bit for bit what the shipped weights
//! were trained on). Another sensor's cloud (HDL-64E as in KITTI, HDL-32E as in nuScenes,
//! VLP-32C, Ouster) is resampled by elevation ([`RowSource::Elevation`]): ring numbers are
//! ignored, the elevation is taken in the LiDAR frame with the mount's rotation undone
//! ([`RangeImageConfig::mount_rpy`]), a point fills the nearest VLP-16 row when it is within
//! [`RangeImageConfig::elevation_window`] (±1°) of that row's beam, and is dropped otherwise.
//! It is an approximation: a denser LiDAR's beams near a VLP-16 elevation fill that row (the
//! nearest return per cell wins), rows no beam reaches stay empty, elevations beyond ±16° are
//! discarded, and the mount height is not corrected (KITTI's HDL-64E at 1.73 m sees the ground
//! at other ranges than a VLP-16 at 0.7-1.0 m). Measured on a KITTI frame: `vltgs-husky`'s
//! README.
//!
//! # Weights
//! [`Generator::save`] / [`Generator::to_bytes`] write a burnpack whose metadata holds the
//! configuration and a format version ([`FORMAT_VERSION`]); [`Generator::load`] builds the
//! network the file describes and [`Generator::from_bytes_for`] refuses a file made for another
//! configuration. [`Generator::from_pytorch`] imports the authors' `state_dict` through
//! burn-store with the name table [`PYTORCH_NAME_MAP`]. [`Generator::embedded`] loads the shipped
//! `small` weights, trained on this workspace's simulator (`docs/TRAINING.md`: cluttered scenes,
//! random LiDAR mounts, compared with constant baselines on held-out scenes).
//!
//! # Features
//! - `parallel` (default): multi-threaded flex kernels (rayon).
//! - `pytorch` (default): PyTorch checkpoint import.
//! - `train`: the training loop, the dataset recipe (`train::dataset`, on `vltgs-sim`) and the
//!   validation figures.
//!
//! [burn]: https://burn.dev

mod config;
mod error;
mod generator;
pub(crate) mod model;
mod range_image;
#[cfg(feature = "train")]
pub mod train;
mod weights;

pub use config::MtgConfig;
pub use error::CvaeError;
pub use generator::{Generator, LidarInput};
pub use range_image::{RangeImage, RangeImageConfig, RowSource};
pub use weights::{FORMAT_VERSION, PYTORCH_NAME_MAP};
