//! `vltgs dataset`: training frames for the MTG generator from the simulator.

mod scenes;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use vltgs_cvae::train::{TrainingSample, decode_shard, encode_shard};

pub use scenes::{DatasetSpec, TRAIN_SEED_BASE, VALIDATION_SEED_BASE, scene_samples};

/// Which split: the scene seeds of the two never overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Split {
    /// Scene seeds from 1,000,000.
    Train,
    /// Scene seeds from 2,000,000.
    Val,
}

/// Arguments of `vltgs dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// Samples to write (frames; each has up to four ground-truth paths).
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
}

const SHARD_SAMPLES: usize = 256;

/// Runs `vltgs dataset`.
pub fn run(args: &DatasetArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.samples > 0, "--samples must be at least 1");
    anyhow::ensure!(args.poses_per_scene > 0, "--poses-per-scene must be at least 1");
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let spec = DatasetSpec { poses_per_scene: args.poses_per_scene, ..DatasetSpec::default() };
    let base = match args.split {
        Split::Train => TRAIN_SEED_BASE,
        Split::Val => VALIDATION_SEED_BASE,
    };
    let bar = ProgressBar::new(args.samples as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} samples  {per_sec}  ETA {eta}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let started = std::time::Instant::now();
    // Scenes run in parallel in waves; a wave is large enough to keep both cores busy and small
    // enough not to overshoot the sample count by much.
    let per_scene = args.poses_per_scene;
    let mut pending: Vec<TrainingSample> = Vec::new();
    let mut written = 0usize;
    let mut shards = 0usize;
    let mut next_seed = base;
    let mut scenes = 0usize;
    let failures = Mutex::new(Vec::<String>::new());
    while written + pending.len() < args.samples {
        let missing = args.samples - written - pending.len();
        let wave = (missing.div_ceil(per_scene) + 1).clamp(2, 16) as u64;
        let seeds: Vec<u64> = (next_seed..next_seed + wave).collect();
        next_seed += wave;
        let results: Vec<Vec<TrainingSample>> = seeds
            .par_iter()
            .map(|&seed| match scene_samples(seed, &spec) {
                Ok(s) => {
                    bar.inc(s.len() as u64);
                    s
                }
                Err(e) => {
                    failures.lock().unwrap_or_else(|e| e.into_inner()).push(format!("scene {seed}: {e:#}"));
                    Vec::new()
                }
            })
            .collect();
        scenes += seeds.len();
        for s in results {
            pending.extend(s);
        }
        pending.truncate(args.samples - written);
        while pending.len() >= SHARD_SAMPLES || (written + pending.len() == args.samples && !pending.is_empty()) {
            let take = pending.len().min(SHARD_SAMPLES);
            let chunk: Vec<TrainingSample> = pending.drain(..take).collect();
            write_shard(&args.out, shards, &chunk)?;
            shards += 1;
            written += chunk.len();
        }
        let failed = failures.lock().unwrap_or_else(|e| e.into_inner()).len();
        anyhow::ensure!(failed <= scenes / 10 + 2, "too many scenes failed: {:?}", failures.lock().map(|f| f.clone()));
        bar.set_message(format!("{scenes} scenes"));
    }
    bar.finish();
    let meta = serde_json::json!({
        "format": "vltgs dataset shards (vltgs_cvae::train::encode_shard)",
        "split": format!("{:?}", args.split).to_lowercase(),
        "samples": written,
        "shards": shards,
        "scene_seeds": [base, next_seed - 1],
        "scenes": scenes,
        "poses_per_scene": per_scene,
        "map": { "resolution": spec.map.resolution, "x": [spec.map.x_min, spec.map.x_max], "y": [spec.map.y_min, spec.map.y_max] },
        "targets_per_pose": spec.targets_per_pose,
        "target_distance_m": [spec.target_distance_m.0, spec.target_distance_m.1],
        "target_bearing_deg": spec.target_bearing.to_degrees(),
        "failed_scenes": failures.into_inner().unwrap_or_default(),
        "wall_time_s": started.elapsed().as_secs_f64(),
    });
    std::fs::write(args.out.join("meta.json"), serde_json::to_string_pretty(&meta)?)?;
    println!(
        "wrote {written} samples from {scenes} scenes in {shards} shards to {} ({:.0} s)",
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
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading the dataset directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "bin"))
        .collect();
    files.sort();
    anyhow::ensure!(
        !files.is_empty(),
        "{} holds no dataset shards (shard-*.bin); run `vltgs dataset` first",
        dir.display()
    );
    let shards: Vec<anyhow::Result<Vec<TrainingSample>>> = files
        .par_iter()
        .map(|f| {
            let bytes = std::fs::read(f).with_context(|| format!("reading {}", f.display()))?;
            decode_shard(&bytes).with_context(|| format!("decoding {}", f.display()))
        })
        .collect();
    let mut out = Vec::new();
    for s in shards {
        out.extend(s?);
    }
    Ok(out)
}
