//! Trains the walkable-ground model as the shipped weights were trained (docs/WALKABLE.md):
//! `cargo run --release -p vltgs-walkable --features train --example train_walkable -- OUT [SCENES] [EPOCHS]`.
//! Resumes from `OUT/ckpt` when it is there. `vltgs walkable-train` does the same.

use vltgs_walkable::WalkableConfig;
use vltgs_walkable::train::dataset::DatasetSpec;
use vltgs_walkable::train::{RunSpec, TrainConfig, run};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: train_walkable OUT [SCENES] [EPOCHS]")?;
    let scenes: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(800);
    let epochs: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(10);
    let spec = RunSpec {
        train: DatasetSpec { scenes, ..DatasetSpec::default() },
        validation: DatasetSpec { scenes: (scenes / 8).max(5), poses_per_scene: 4, ..DatasetSpec::default() },
        config: TrainConfig::new(WalkableConfig::default()),
        epochs,
        checkpoint_every: 50,
        out_dir: out.into(),
        resume: true,
    };
    let report = run(&spec, &mut |line| println!("{line}"))?;
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
