//! `vltgs train`: trains the MTG generator on `vltgs dataset` frames, or (`--eval`) scores a
//! weight file on held-out frames against two floors.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use vltgs_cvae::train::TrainingSample;
use vltgs_cvae::{Generator, MtgConfig};

use super::dataset;

mod eval;
mod fit;

/// The network sizes `--config` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ConfigName {
    /// The CPU default (2.8 M parameters): what ships.
    Small,
    /// The authors' released sizes (29.8 M parameters).
    Paper,
    /// A test-sized network on a 16 x 64 range image.
    Tiny,
}

impl ConfigName {
    pub(super) fn config(self) -> MtgConfig {
        match self {
            ConfigName::Small => MtgConfig::small(),
            ConfigName::Paper => MtgConfig::paper(),
            ConfigName::Tiny => MtgConfig::tiny(),
        }
    }
}

/// Arguments of `vltgs train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The dataset directory (`vltgs dataset --out`); with `--eval`, the held-out frames.
    #[arg(long, required_unless_present = "convert")]
    pub(super) data: Option<PathBuf>,
    /// Network sizes.
    #[arg(long, value_enum, default_value = "small")]
    pub(super) config: ConfigName,
    /// Epochs to train (in total, counting those of a resumed run).
    #[arg(long, default_value_t = 10)]
    pub(super) epochs: usize,
    /// Where the trained weights go.
    #[arg(long, default_value = "weights.bpk")]
    pub(super) out: PathBuf,
    /// Frames per step.
    #[arg(long, default_value_t = 16)]
    pub(super) batch: usize,
    /// Initial learning rate (Adam; default 1e-4). With `--resume` it replaces the run's
    /// initial rate (the decay schedule continues from the run's epoch).
    #[arg(long)]
    pub(super) lr: Option<f64>,
    /// Learning-rate factor applied every `--lr-decay-every` epochs.
    #[arg(long, default_value_t = 0.95)]
    pub(super) lr_decay: f64,
    /// Epochs between learning-rate decays.
    #[arg(long, default_value_t = 2)]
    pub(super) lr_decay_every: usize,
    /// Weight of the mean traversability term (MTG: 1e5). With `--resume` it replaces the run's.
    #[arg(long)]
    pub(super) traversability_weight: Option<f64>,
    /// Scale of the latent noise during training (default 1, as published; 0 trains on `z = μ`,
    /// as inference runs). With `--resume` it replaces the run's scale.
    #[arg(long)]
    pub(super) latent_noise: Option<f64>,
    /// Epochs at the start that match ground-truth paths to generated paths by bearing sector.
    #[arg(long, default_value_t = 0)]
    pub(super) sector_epochs: usize,
    /// Weight of the max traversability term (MTG: 100). With `--resume` it replaces the run's.
    #[arg(long)]
    pub(super) traversability_max_weight: Option<f64>,
    /// Weight of the contact term on points along the path segments (default 0, off). With
    /// `--resume` it replaces the run's.
    #[arg(long)]
    pub(super) contact_weight: Option<f64>,
    /// Weight of the pull of unmatched paths (those no label chose as its nearest) towards
    /// their nearest label path (default 0, off). With `--resume` it replaces the run's.
    #[arg(long)]
    pub(super) unmatched_weight: Option<f64>,
    /// Weight of the pull of each path towards itself kept clear of the map's obstacles
    /// (default 0, off). With `--resume` it replaces the run's.
    #[arg(long)]
    pub(super) repair_weight: Option<f64>,
    /// Seed of the initial weights, the shuffles and the latent noise.
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// Checkpoint directory, written after every epoch (default: `<out>.ckpt`).
    #[arg(long)]
    pub(super) checkpoint: Option<PathBuf>,
    /// Resume from this checkpoint directory.
    #[arg(long)]
    pub(super) resume: Option<PathBuf>,
    /// Use at most this many frames of the dataset.
    #[arg(long)]
    pub(super) max_samples: Option<usize>,
    /// Leave out the dataset's first N frames (before `--max-samples`): to tune on frames
    /// beyond those a report is measured on.
    #[arg(long, default_value_t = 0)]
    pub(super) skip_samples: usize,
    /// Score `--weights` on `--data` instead of training.
    #[arg(long)]
    pub(super) eval: bool,
    /// The weight file to score (`--eval`); default the embedded weights.
    #[arg(long)]
    pub(super) weights: Option<PathBuf>,
    /// Average-Hausdorff distance under which a ground-truth path counts as covered, metres.
    #[arg(long, default_value_t = 1.0)]
    pub(super) coverage_threshold: f64,
    /// `--eval`: the LiDAR clearance step's push target, metres (default: the live loop's).
    #[arg(long)]
    pub(super) clearance_target: Option<f64>,
    /// `--eval`: the LiDAR clearance step's contact distance, where a path is cut, metres.
    #[arg(long)]
    pub(super) clearance_contact: Option<f64>,
    /// `--eval`: the farthest the clearance step moves a waypoint, metres.
    #[arg(long)]
    pub(super) clearance_max_shift: Option<f64>,
    /// `--eval`: the clearance step's push iterations.
    #[arg(long)]
    pub(super) clearance_iterations: Option<usize>,
    /// `--eval`: the longest detour, as a multiple of the stretch replaced, for which the
    /// clearance step replans a touching path instead of cutting it (0: always cut).
    #[arg(long)]
    pub(super) clearance_max_detour: Option<f64>,
    /// Store the weights written as half floats (half the size; how the embedded weights ship).
    #[arg(long)]
    pub(super) half: bool,
    /// Rewrite `--weights` as `--out` (with `--half`: as half floats) instead of training.
    #[arg(long, conflicts_with = "eval")]
    pub(super) convert: bool,
    /// Print the `--eval` figures as JSON.
    #[arg(long)]
    pub(super) json: bool,
    /// With `--eval`: also score these weights (e.g. an earlier release) in the same table.
    #[arg(long)]
    pub(super) compare: Vec<PathBuf>,
}

/// Runs `vltgs train`.
pub fn run(args: &TrainArgs) -> anyhow::Result<()> {
    if args.convert {
        let from = args.weights.as_ref().ok_or_else(|| anyhow::anyhow!("--convert needs --weights IN"))?;
        let g = Generator::load(from).with_context(|| format!("loading {}", from.display()))?;
        return save(&g, &args.out, args.half);
    }
    if args.eval { eval::run_eval(args) } else { fit::run_train(args) }
}

pub(super) fn save(g: &Generator, out: &Path, half: bool) -> anyhow::Result<()> {
    let bytes = if half { g.to_bytes_half()? } else { g.to_bytes()? };
    std::fs::write(out, bytes).with_context(|| format!("writing {}", out.display()))
}

pub(super) fn load_samples(args: &TrainArgs) -> anyhow::Result<Vec<TrainingSample>> {
    let data = args.data.as_ref().ok_or_else(|| anyhow::anyhow!("--data DIR is required"))?;
    let mut samples = dataset::load(data)?;
    anyhow::ensure!(
        args.skip_samples < samples.len(),
        "--skip-samples {} leaves nothing of the {} frames in {}",
        args.skip_samples,
        samples.len(),
        data.display()
    );
    samples.drain(..args.skip_samples);
    if let Some(m) = args.max_samples {
        samples.truncate(m);
    }
    anyhow::ensure!(!samples.is_empty(), "{} holds no samples", data.display());
    Ok(samples)
}
