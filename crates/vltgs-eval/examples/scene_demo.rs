//! The demo's core without the CLI: each fixture scene through generator, pool, overlay and the
//! offline heuristic selector, scored against the ground truth.
//!
//! `cargo run -p vltgs-eval --example scene_demo -- [OUT_DIR]`

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Result;
use vltgs_cvae::Generator;
use vltgs_eval::demo::{Scene, run_scene, summary_table};
use vltgs_husky::{Perception, Profile};
use vltgs_io::sim::scene::SCENARIOS;
use vltgs_vlm::{Heuristic, PromptTemplate};

fn main() -> Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/scene-demo".into()));
    let scenes = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes"));
    let mut perception =
        Perception::new(Arc::new(Generator::embedded()?), &Profile::husky(), PromptTemplate::default())?;
    let mut results = Vec::new();
    for kind in SCENARIOS {
        let mut scene = Scene::open(scenes.join(format!("{}.mcap", kind.name())))?;
        results.push(run_scene(
            &mut scene,
            &mut perception,
            &Heuristic,
            Duration::from_secs(1),
            &out.join(kind.name()),
        )?);
    }
    println!("{}", summary_table(&results));
    println!("pictures in {}", out.display());
    Ok(())
}
