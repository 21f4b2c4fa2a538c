//! Training the walkable-ground model on the simulator's camera images (feature `train`).
//!
//! - [`dataset`]: the recipe: scene seeds of the training split only, robot poses on walkable
//!   ground, the camera's height and pitch drawn per frame, the image and its per-pixel class
//!   labels rendered from the same rays ([`vltgs_sim::Camera::render_labels`]).
//! - [`augment`]: domain randomisation a real camera needs, drawn afresh every epoch: colour and
//!   white balance, exposure, contrast and gamma, noise, blur, JPEG quality, mirror.
//! - [`Trainer`]: Adam on burn's autodiff flex backend, binary cross-entropy on the walkable
//!   share of each output cell, checkpoints and resume.
//! - [`evaluate`]: walkable IoU and accuracy on held-out scenes, beside a constant mask.

pub mod augment;
pub mod dataset;
mod eval;
mod figure;
mod run;
mod trainer;

pub use eval::{Evaluation, constant_mask_evaluation, evaluate};
pub use figure::held_out_figure;
pub use run::{RunReport, RunSpec, run};
pub use trainer::{Checkpoint, TrainConfig, TrainState, Trainer};
