//! `vltgs walkable`: the walkable-ground model's mask of any image; `vltgs walkable-train`: the
//! recipe of the shipped weights.

use std::path::PathBuf;

use anyhow::{Context, Result};
use vltgs_walkable::WalkableModel;
use vltgs_walkable::train::dataset::DatasetSpec;
use vltgs_walkable::train::{RunSpec, TrainConfig};

/// Arguments of `vltgs walkable`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Writes the predicted probability that each pixel shows ground a person walks on (sidewalk,\n\
crosswalk) as an 8-bit grey PNG of the input's size (255 = walkable) and prints the share of\n\
pixels at 0.5 or more. The model was trained on simulated campus images only: docs/WALKABLE.md\n\
shows where it holds on real frames and where it does not.")]
pub struct WalkableArgs {
    /// The camera image (PNG or JPEG).
    #[arg(long)]
    image: PathBuf,
    /// Where the mask goes (PNG).
    #[arg(long)]
    out: PathBuf,
    /// A weight file of `vltgs walkable-train` (default: the shipped weights).
    #[arg(long)]
    weights: Option<PathBuf>,
}

/// Runs `vltgs walkable`.
pub fn run(args: &WalkableArgs) -> Result<()> {
    let model = match &args.weights {
        Some(w) => WalkableModel::load(w).with_context(|| format!("weights {}", w.display()))?,
        None => WalkableModel::embedded().context("cannot load the shipped walkable-ground weights")?,
    };
    let image = image::open(&args.image).with_context(|| format!("cannot read image {}", args.image.display()))?;
    let mask = model.predict(&image.to_rgb8()).with_context(|| format!("image {}", args.image.display()))?;
    mask.to_grey().save(&args.out).with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("{}: {:.1} % walkable -> {}", args.image.display(), 100.0 * mask.walkable_share(), args.out.display());
    Ok(())
}

/// Arguments of `vltgs walkable-train`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Renders simulated camera images with per-pixel class labels from the training seed range\n\
(scenes above the benchmarks' seeds), trains with domain randomisation, and writes\n\
OUT/walkable.bpk (half floats, what ships as crates/vltgs-walkable/weights/walkable.bpk),\n\
OUT/losses.csv and a checkpoint OUT/ckpt/ after every epoch and every 50 steps; run it again\n\
with the same OUT to resume. Prints the held-out walkable IoU beside the constant mask's.")]
pub struct WalkableTrainArgs {
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Training scenes (8 frames each).
    #[arg(long, default_value_t = 800)]
    scenes: usize,
    /// Held-out scenes (4 frames each).
    #[arg(long, default_value_t = 100)]
    val_scenes: usize,
    /// Epochs in all (a resumed run goes on to this many).
    #[arg(long, default_value_t = 10)]
    epochs: usize,
    /// Start afresh even when OUT holds a checkpoint.
    #[arg(long)]
    fresh: bool,
}

/// Runs `vltgs walkable-train`.
pub fn train(args: &WalkableTrainArgs) -> Result<()> {
    let spec = RunSpec {
        train: DatasetSpec { scenes: args.scenes, ..DatasetSpec::default() },
        validation: DatasetSpec { scenes: args.val_scenes, poses_per_scene: 4, ..DatasetSpec::default() },
        config: TrainConfig::new(vltgs_walkable::WalkableConfig::default()),
        epochs: args.epochs,
        checkpoint_every: 50,
        out_dir: args.out.clone(),
        resume: !args.fresh,
    };
    let report = vltgs_walkable::train::run(&spec, &mut |line| println!("{line}"))?;
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
