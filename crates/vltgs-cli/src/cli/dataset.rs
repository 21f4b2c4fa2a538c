//! `vltgs dataset`: training frames for the MTG generator from the simulator. The recipe is
//! [`vltgs_cvae::train::dataset`]; this command picks the split and size and writes the shards.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use vltgs_cvae::train::dataset::{DatasetSpec, Split as SeedSplit, generate_split};
use vltgs_cvae::train::{TrainingSample, encode_shard, read_dataset_dir};

/// Which split: the scene seeds of the two never overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Split {
    /// Scene seeds from 1,000,000.
    Train,
    /// Scene seeds from 2,000,000.
    Val,
}

impl From<Split> for SeedSplit {
    fn from(s: Split) -> Self {
        match s {
            Split::Train => SeedSplit::Train,
            Split::Val => SeedSplit::Validation,
        }
    }
}

/// Arguments of `vltgs dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// Samples to write (frames; each has up to five ground-truth paths).
    #[arg(long)]
    samples: usize,
    /// Output directory (created; shards `shard-NNNNN.bin` and `meta.json`).
    #[arg(long)]
    out: PathBuf,
    /// Which split's scene seeds to use.
    #[arg(long, value_enum, default_value = "train")]
    split: Split,
    /// Robot poses drawn per scene.
    #[arg(long, default_value_t = 12)]
    poses_per_scene: usize,
    /// The first weights' recipe: open scenes, no clutter, the default LiDAR mount, targets
    /// within ±75° (for comparisons).
    #[arg(long)]
    open_scenes: bool,
}

const SHARD_SAMPLES: usize = 256;

/// Runs `vltgs dataset`.
pub fn run(args: &DatasetArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.samples > 0, "--samples must be at least 1");
    anyhow::ensure!(args.poses_per_scene > 0, "--poses-per-scene must be at least 1");
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let base = if args.open_scenes { DatasetSpec::open_scenes() } else { DatasetSpec::default() };
    let spec = DatasetSpec { poses_per_scene: args.poses_per_scene, ..base };
    let bar = ProgressBar::new(args.samples as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} samples  {per_sec}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let started = std::time::Instant::now();
    let mut pending: Vec<TrainingSample> = Vec::new();
    let mut shards = 0usize;
    let mut write_error = None;
    let report = generate_split(
        args.split.into(),
        args.samples,
        &spec,
        |batch| {
            pending.extend(batch);
            while pending.len() >= SHARD_SAMPLES {
                let chunk: Vec<TrainingSample> = pending.drain(..SHARD_SAMPLES).collect();
                if let Err(e) = write_shard(&args.out, shards, &chunk) {
                    write_error.get_or_insert(e);
                }
                shards += 1;
            }
            Ok(())
        },
        &|n| bar.set_position(n.min(args.samples) as u64),
    )?;
    if let Some(e) = write_error {
        return Err(e);
    }
    if !pending.is_empty() {
        write_shard(&args.out, shards, &pending)?;
        shards += 1;
    }
    bar.finish();
    let meta = serde_json::json!({
        "format": "vltgs dataset shards (vltgs_cvae::train::encode_shard)",
        "recipe": "vltgs_cvae::train::dataset",
        "split": SeedSplit::from(args.split).name(),
        "open_scenes": args.open_scenes,
        "samples": report.samples,
        "paths": report.paths,
        "shards": shards,
        "scene_seeds": [report.first_seed, report.last_seed],
        "scenes": report.scenes,
        "poses_per_scene": spec.poses_per_scene,
        "map": { "resolution": spec.map.resolution, "x": [spec.map.x_min, spec.map.x_max], "y": [spec.map.y_min, spec.map.y_max] },
        "targets_per_pose": spec.targets_per_pose,
        "target_distance_m": [spec.target_distance_m.0, spec.target_distance_m.1],
        "target_bearing_deg": spec.target_bearing.to_degrees(),
        "clutter_share": spec.clutter_share,
        "random_mount": spec.mount.is_some(),
        "failed_scenes": report.failed,
        "wall_time_s": started.elapsed().as_secs_f64(),
    });
    std::fs::write(args.out.join("meta.json"), serde_json::to_string_pretty(&meta)?)?;
    println!(
        "wrote {} samples ({} paths) from {} scenes in {shards} shards to {} ({:.0} s)",
        report.samples,
        report.paths,
        report.scenes,
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn write_shard(dir: &Path, index: usize, samples: &[TrainingSample]) -> anyhow::Result<()> {
    let path = dir.join(format!("shard-{index:05}.bin"));
    std::fs::write(&path, encode_shard(samples)?).with_context(|| format!("writing {}", path.display()))
}

/// Every sample of a dataset directory, in shard order.
pub fn load(dir: &Path) -> anyhow::Result<Vec<TrainingSample>> {
    Ok(read_dataset_dir(dir)?)
}
